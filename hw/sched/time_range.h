#pragma once
// The range of simulated time, one definition for every layer that checks a duration.
// SystemC counts whole picoseconds in 64 bits: 2^64 ps, about 1.8e7 s in all.  A
// configured duration (a quantum, a poll period, a delay in bit times, a timeline bin) is
// held to max_duration_seconds, so that any time plus a duration stays in range too;
// converting more than the range is undefined, and a delay past it wrapped silently.
namespace transray::hw::sched {

inline constexpr double time_range_seconds = 1.8e7;      // just under 2^64 ps
inline constexpr double max_duration_seconds = 1e6;      // 1e18 ps
inline constexpr double max_duration_ps = max_duration_seconds * 1e12;

}  // namespace transray::hw::sched
