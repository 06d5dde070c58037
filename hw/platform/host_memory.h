#pragma once
// What a run costs the host in memory, for the stats JSON (Linux /proc and getrusage;
// 0 where they cannot be read).
#include <cstdint>

namespace transray::hw::platform {

// Proportional set size now (/proc/self/smaps_rollup, "Pss"): each page counted once,
// however many of the process's mappings share it.  The restricted databases map shared
// page images once per worker (accel/paged_vector.h), so this, not the resident set, is
// what they cost.
std::uint64_t proportional_set_bytes();

// Peak resident set size (getrusage): counts a shared page once per mapping of it.
std::uint64_t peak_resident_bytes();

}  // namespace transray::hw::platform
