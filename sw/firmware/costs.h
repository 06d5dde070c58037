#pragma once
// CPU cost of kernel work, charged to the worker after each kernel step: the render
// kernel's own operation count of what it did (render::kernel_ops over the step's
// RayStats difference: the same table the native renderer reports as `ops`, so the
// machine charges exactly the work the frame's op counts describe), plus generating the
// step's eye rays from the camera (the native renderer takes them from a table and does
// not count them).
#include "render/kernel_ops.h"
#include "render/stats.h"
#include "rt/kernel_costs.h"

namespace transray::fw {

namespace cost {
using rt::Op;
// Eye ray: camera direction in double, normalise, convert.
inline constexpr rt::OpCounts eye = rt::cost::make({{Op::fp_add, 10}, {Op::fp_mul, 12},
    {Op::fp_div, 3}, {Op::fp_sqrt, 1}, {Op::int_alu, 8}, {Op::local_store, 12}});
}  // namespace cost

// Ops for the work described by `d` (after - before over one step) and `eye_rays` eye
// rays generated for it.
inline rt::OpCounts step_ops(render::RayStats d, std::uint64_t eye_rays) {
  d.intersection_tests = d.sphere_tests + d.triangle_tests + d.cone_tests;  // as finalise()
  return render::kernel_ops(d) + cost::eye * eye_rays;
}

}  // namespace transray::fw
