#pragma once
// What a frame asked of the processor, as operation counts: the rt kernels' static costs
// (rt/kernel_costs.h) times how often the ray statistics say each ran, plus this
// module's own hand-counted pieces (DDA steps, mailbox, shading, film).  The firmware
// prices the same counts with the T800 cycle table; they are exact functions of the
// integer statistics, so native and simulated runs report the same numbers.
#include "render/stats.h"
#include "rt/op_counts.h"

namespace transray::render {

namespace cost {
// dda_setup (3 reciprocals, signs, strides), once per process() call.
extern const rt::OpCounts dda_setup;
// dda_begin beyond dda_setup: slab test of the grid box and locating the first cell.
extern const rt::OpCounts dda_enter;
// One cell: the exit test (argmin of three t_next, compare) and the step to the next.
extern const rt::OpCounts dda_cell;
// One cell item: read the index, mailbox stamp compare and store.
extern const rt::OpCounts mailbox_check;
// Shading a hit, per hit (material, facing, mirror direction), per light considered
// (L, N.L, normalisation, diffuse), per Phong term (dot, pow as exp/log ~ 2 div + mul).
extern const rt::OpCounts shade_hit;
extern const rt::OpCounts shade_light;
extern const rt::OpCounts shade_highlight;
// A contribution converted to fixed point and added (3 channels).
extern const rt::OpCounts contribution;
// An eye ray looked up in the eye coverage (eye_coverage.h).
extern const rt::OpCounts coverage_check;
// A shadow ray's look-up in the shadow cache, and a blocker stored (shadow_cache.h).  The
// cached primitive's test is priced as any test, with a mailbox check (its mark).
extern const rt::OpCounts shadow_cache_lookup;
extern const rt::OpCounts shadow_cache_store;
}  // namespace cost

rt::OpCounts kernel_ops(const RayStats& s);

// Sets the derived fields (intersection_tests, ops) after all counters are summed.
inline void finalise(RayStats& s) {
  s.intersection_tests = s.sphere_tests + s.triangle_tests + s.cone_tests;
  s.ops = kernel_ops(s);
}

}  // namespace transray::render
