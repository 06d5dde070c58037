#pragma once
// Who holds a stalled frame (machine.cpp's stall check; docs/machine.md "Command line").
// No SystemC: tested on its own (tb/platform/stall_suspects_test.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include "t800/process_time.h"

namespace transray::hw::platform {

// A stall's suspects: the unfinished high-priority processes that took at least half of
// their CPU between `then` (at `then_ps`) and now.  A high process that never blocks for
// long (a poll period shorter than one round of its own loop) keeps the low processes of
// its CPU from ever running: the frame stops, and this names who holds it.  Processes are
// matched by name (the k-th of a name then with the k-th now), not by position: one
// spawned since `then` shifts the others' places, and counts from 0 itself.
std::vector<std::string> busy_high_processes(const std::vector<t800::ProcessTime>& then, std::uint64_t then_ps,
                                             const std::vector<t800::ProcessTime>& now, std::uint64_t now_ps);

}  // namespace transray::hw::platform
