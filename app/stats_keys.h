#pragma once
// What the commands that read statistics documents (sweep, compare) know of their keys.
#include <string>

namespace transray::app {

// A dotted key whose value is measured on the host (its times, memory, the build), so
// it differs between two runs of the same frame: host_seconds, setup_seconds,
// trace_seconds, host_memory.*, build.*, ...  Everything else the model computes.
bool host_measured(const std::string& key);

}  // namespace transray::app
