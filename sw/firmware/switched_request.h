#pragma once
// network = switched (ray_switch.h): which of its waiting destinations a worker asks the
// master to connect it to: the one whose queue filled first, or the one holding the most
// frames (ties to the one that filled first).  A header of its own because the machine's
// configuration (hw/platform/config.h) names it.
#include <cstdint>

namespace transray::fw {

enum class SwitchedRequest : std::uint8_t { oldest, fullest };
inline const char* to_string(SwitchedRequest r) { return r == SwitchedRequest::fullest ? "fullest" : "oldest"; }

}  // namespace transray::fw
