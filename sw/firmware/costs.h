#pragma once
// CPU cost of firmware work.  Kernel work is charged to the worker after each kernel
// step: the render kernel's own operation count of what it did (render::kernel_ops over
// the step's RayStats difference: the same table the native renderer reports as `ops`,
// so the machine charges exactly the work the frame's op counts describe), plus
// generating the step's eye rays from the camera (the native renderer takes them from a
// table and does not count them).  Resolving and moving pixels is priced here too.
#include "render/kernel_ops.h"
#include "render/stats.h"
#include "rt/kernel_costs.h"

namespace transray::fw {

namespace cost {
using rt::Op;
// Eye ray: camera direction in double, normalise, convert.
inline constexpr rt::OpCounts eye = rt::cost::make({{Op::fp_add, 10}, {Op::fp_mul, 12},
    {Op::fp_div, 3}, {Op::fp_sqrt, 1}, {Op::int_alu, 8}, {Op::local_store, 12}});

// Resolving one pixel from its slots' fixed-point sums (the display with sums replies,
// the pixel's owner with pixel replies): sum its slots (double-length integers on a
// 32-bit transputer: two adds per channel and slot), then per channel a divide, two
// compares for the clamp, a multiply and a rounding add, and a byte store.
inline rt::OpCounts resolve_pixel(int slots_per_pixel) {
  rt::OpCounts o;
  o[Op::int_alu] = 6 * static_cast<std::uint64_t>(slots_per_pixel - 1) + 6;
  o[Op::fp_div] = 3;
  o[Op::fp_cmp] = 6;
  o[Op::fp_mul] = 3;
  o[Op::fp_add] = 3;
  o[Op::branch] = 6;
  o[Op::local_store] = 3;
  return o;
}
// Packing a resolved pixel for the display link (PixelValue: three shifts of its number),
// and on the display, unpacking it and storing its three colour bytes.
inline constexpr rt::OpCounts pack_pixel = rt::cost::make({{Op::int_alu, 3}, {Op::local_store, 6}});
inline constexpr rt::OpCounts store_pixel = rt::cost::make({{Op::int_alu, 5}, {Op::branch, 2}, {Op::local_store, 3}});
// The LBU master's nearest-partner search (lbu.pairing=nearest), per candidate looked at:
// its load word and grid position loaded, the disparity test (a multiply and a compare),
// the hop count (two subtracts, two absolute values, on a torus two minima, an add) and
// the compare with the best so far.
inline constexpr rt::OpCounts lbu_candidate = rt::cost::make({{Op::int_alu, 12}, {Op::branch, 4}, {Op::local_load, 3}});
// A master's sweep, per worker, beside the bus read itself (which the control bus
// charges): the load word stored and tested (distributed: complete?; farm: chunks done
// against assigned), the loop.
inline constexpr rt::OpCounts master_poll = rt::cost::make({{Op::int_alu, 5}, {Op::branch, 2}, {Op::local_load, 2}, {Op::local_store, 1}});
// The LBU or switched master's sweep, per worker: its partner and transfer counts checked
// (pairs whose transfers are over) and, if free, its number appended to the list to sort
// (LBU) or its request looked at (switched).
inline constexpr rt::OpCounts lbu_scan = rt::cost::make({{Op::int_alu, 6}, {Op::branch, 3}, {Op::local_load, 3}, {Op::local_store, 1}});
// One compare of that list's sort by load (a merge sort): two load words loaded and their
// queued counts masked out, compared, and the winner moved.
inline constexpr rt::OpCounts lbu_compare = rt::cost::make({{Op::int_alu, 5}, {Op::branch, 1}, {Op::local_load, 2}, {Op::local_store, 1}});
}  // namespace cost

// Ops for the work described by `d` (after - before over one step) and `eye_rays` eye
// rays generated for it.
inline rt::OpCounts step_ops(render::RayStats d, std::uint64_t eye_rays) {
  d.intersection_tests = d.sphere_tests + d.triangle_tests + d.cone_tests;  // as finalise()
  return render::kernel_ops(d) + cost::eye * eye_rays;
}

}  // namespace transray::fw
