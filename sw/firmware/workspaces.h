#pragma once
// The workspace every firmware process declares when it is spawned (runtime.h,
// word_bytes): its descriptor and the scalar locals an occam version of it would keep
// in its workspace.  Buffers, queues and the database are vector space (allocated in
// external memory or held in the worker's shared state), not workspace.
//
// These are estimates (docs/t800.md 8): the firmware is C++, so there is no compiler
// to read the sizes from.  Each counts the words the process's loop keeps live across
// a channel operation, plus a few for the calls it makes.  They matter only once the
// workspaces of one processor no longer fit in its on-chip RAM (t800.onchip_bytes):
// then, in spawn order, the rest go to external memory and their locals cost
// external-memory cycles.
#include <cstddef>

#include "render/shadow_cache.h"
#include "runtime/runtime.h"

namespace transray::fw::workspace {

constexpr std::size_t of_words(std::size_t locals) {
  return runtime::descriptor_bytes + locals * runtime::word_bytes;
}

// A link input or output process: the frame header (4 words), buffer number, byte
// count, loop and channel pointers.
constexpr std::size_t link_port = of_words(12);
// A worker's mux or a router's switch: one ALT guard word per port and channel (up to
// 5 ports, 3 channels each), the decoded header, the chosen output and credit counts.
constexpr std::size_t mux = of_words(32);
// Control (register poll), LBU, display server, farm collector, display pollers and
// the display switch's configurer: a loop over a few words of state.
constexpr std::size_t control = of_words(16);
constexpr std::size_t lbu = of_words(24);
constexpr std::size_t small_server = of_words(12);

// The compute (or farm) process: 32 integer words (slot, depth, kind, cell indices and
// steps, primitive index, loop counters, call frames) and 48 reals in flight while a
// ray is traced: the ray (origin, direction, weight, t range: 11), its prepared form
// (6), the cell walk (6), the hit (9), shading (9) and temporaries (7).  A real is one
// word single-length and two double-length.
template <class R>
constexpr std::size_t compute = of_words(32) + 48 * sizeof(R);

// With a shadow cache (--shadow-cache on|origin, render/shadow_cache.h) the compute
// process keeps it in its workspace too: a word (the blocker's number) a light.
template <class R>
constexpr std::size_t compute_with(render::ShadowCacheUse cache, std::size_t lights) {
  return compute<R> + (cache == render::ShadowCacheUse::off ? 0 : lights * runtime::word_bytes);
}

}  // namespace transray::fw::workspace
