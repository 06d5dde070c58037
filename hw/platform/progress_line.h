#pragma once
// The line of the machine's progress bar (render --arch on a terminal, or --progress on):
//   [#########                     ]   12.345 ms simulated, 1234/16384 pixels, host 0:42, about 8:10 left
// The host time is the simulation's (set-up excluded).  The time left assumes pixels keep
// finishing at the rate they have so far; it is shown once a hundredth of the pixels and
// two seconds of host time are in (before that the rate says little), and not at the end.
// Plain C++, no SystemC (tb/platform/progress_line_test.cpp).
#include <cstdint>
#include <string>

namespace transray::hw::platform {

std::string progress_line(std::uint64_t finished, std::uint64_t pixels, double simulated_seconds, double host_seconds);

// Seconds as M:SS, or H:MM:SS from an hour on (rounded down to the second).
std::string clock_text(double seconds);

}  // namespace transray::hw::platform
