#pragma once
// The shadow cache (the classic "last blocker" per light): a shadow ray first
// tests the primitive that last blocked a shadow ray towards the same light here, and is
// blocked at once if that one blocks it too.  It is the seed's "caching intermediate
// results between neighbouring rays": a cache per processor, so its hit ratio is a
// measure of how much locality a strategy leaves each processor (the seed argues that
// the processor farm loses it).
//
// Why the image cannot change: a shadow ray's answer is "does any primitive of the grid
// meet the segment to the light" (kernel.h: any hit, t < 1), and a primitive's test is a
// pure function of the primitive and the ray.  A cached primitive that blocks is a
// primitive the walk would also have found (the grid lists it in the cell of its hit);
// one that does not block is marked in the mailbox, so the walk does not test it again
// in the first sub-region.  Only the work changes: the tests, the cells walked and, on
// the machine, the messages a shadow ray would have needed to reach its blocker.
//
// What the counts then depend on: the order each cache saw its rays in.  With the cache
// on, the tests and walk counters of a run depend on the threads (native) and on the
// machine's schedule; the image and every ray count (rays.*) do not.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace transray::render {

// Where a shadow ray looks (--shadow-cache): nowhere; in the cache of every processor that
// walks it (`on`: on the machine, each worker on its way to the light); or only in the
// first one's (`origin`: the worker whose sub-region it starts in, which is where it was
// spawned unless that is a sub-region it does not hold).  Natively a ray has one walk, so
// `on` and `origin` are the same there.  Blockers are stored wherever the walk finds them.
enum class ShadowCacheUse : std::uint8_t { off, on, origin };
const char* shadow_cache_use_name(ShadowCacheUse u);  // "off" / "on" / "origin"

class ShadowCache {
 public:
  static constexpr std::uint32_t empty = 0xffffffffu;
  // Lights beyond this index (a 15-bit number in the ray message) are not cached.
  static constexpr std::uint16_t uncached_light = 0x7fffu;

  explicit ShadowCache(std::size_t lights = 0)
      : blocker_(std::min<std::size_t>(lights, uncached_light), empty) {}

  // The primitive that last blocked a shadow ray towards `light`, or `empty`.
  std::uint32_t blocker(std::uint16_t light) const {
    return light < blocker_.size() ? blocker_[light] : empty;
  }
  // Remembers `prim` for `light` (one store, whether or not it was there already).
  void remember(std::uint16_t light, std::uint32_t prim) {
    if (light < blocker_.size()) blocker_[light] = prim;
  }
  // Forgets everything: a worker that lets go of part of its database (the LBU's
  // eviction) may no longer hold what the cache names.
  void clear() { std::fill(blocker_.begin(), blocker_.end(), empty); }

 private:
  std::vector<std::uint32_t> blocker_;
};

}  // namespace transray::render
