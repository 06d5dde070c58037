#pragma once
// CPU cost of kernel work, charged to the worker after each ray step.  The render kernel
// counts what it did (RayStats); when it also tallies its own OpCounts (RayStats::ops)
// those are charged as they are, otherwise the firmware prices the counted events with
// the rt kernel cost table (rt/kernel_costs.h): every primitive test at its miss path,
// each cell step of the DDA, each hit's shading and each ray's set-up.
#include "render/stats.h"
#include "rt/kernel_costs.h"

namespace transray::fw {

namespace cost {
using rt::Op;
// One DDA step: argmin of three, compare with t_max, step, one plane load, a multiply-add.
inline constexpr rt::OpCounts dda_step = rt::cost::make({{Op::fp_cmp, 3}, {Op::fp_add, 1},
    {Op::fp_mul, 1}, {Op::int_alu, 6}, {Op::branch, 4}, {Op::db_load, 1}, {Op::local_load, 4},
    {Op::local_store, 2}});
// Cell list walk and mailbox check per candidate primitive.
inline constexpr rt::OpCounts mailbox = rt::cost::make({{Op::int_alu, 4}, {Op::branch, 2},
    {Op::db_load, 2}});
// Ray set-up at a process() call: DDA set-up (three reciprocals) and prepare_ray.
inline constexpr rt::OpCounts ray_setup = rt::cost::prepare_ray + rt::cost::make({{Op::fp_div, 3},
    {Op::fp_cmp, 6}, {Op::branch, 6}, {Op::int_alu, 12}, {Op::local_store, 12}});
// Shading a hit: hit point, normal, mirror direction, material look-up.
inline constexpr rt::OpCounts shade = rt::cost::make({{Op::fp_add, 20}, {Op::fp_mul, 24},
    {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::fp_cmp, 4}, {Op::branch, 8}, {Op::int_alu, 10},
    {Op::db_load, 16}, {Op::local_load, 12}, {Op::local_store, 12}});
// Spawning one ray (shadow/reflected/refracted): direction, offset origin, grid entry.
inline constexpr rt::OpCounts spawn = rt::cost::box_hit + rt::cost::make({{Op::fp_add, 12},
    {Op::fp_mul, 14}, {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::int_alu, 10}, {Op::branch, 6},
    {Op::local_store, 20}});
// Eye coverage look-up (render/eye_coverage.h): the slot's bit.
inline constexpr rt::OpCounts coverage_check = rt::cost::make({{Op::int_alu, 4}, {Op::db_load, 1},
    {Op::branch, 1}});
// Eye ray: camera direction in double, normalise, convert.
inline constexpr rt::OpCounts eye = rt::cost::make({{Op::fp_add, 10}, {Op::fp_mul, 12},
    {Op::fp_div, 3}, {Op::fp_sqrt, 1}, {Op::int_alu, 8}, {Op::local_store, 12}});
}  // namespace cost

// after - before, field by field (RayStats only has +=).
inline render::RayStats stats_diff(const render::RayStats& a, const render::RayStats& b) {
  render::RayStats d;
  d.eye = a.eye - b.eye; d.eye_hits = a.eye_hits - b.eye_hits;
  d.shadow = a.shadow - b.shadow; d.shadow_blocked = a.shadow_blocked - b.shadow_blocked;
  d.reflected = a.reflected - b.reflected; d.reflected_hits = a.reflected_hits - b.reflected_hits;
  d.refracted = a.refracted - b.refracted; d.refracted_hits = a.refracted_hits - b.refracted_hits;
  d.total_internal_reflections = a.total_internal_reflections - b.total_internal_reflections;
  d.intersection_tests = a.intersection_tests - b.intersection_tests;
  d.sphere_tests = a.sphere_tests - b.sphere_tests; d.triangle_tests = a.triangle_tests - b.triangle_tests;
  d.cone_tests = a.cone_tests - b.cone_tests; d.cells_visited = a.cells_visited - b.cells_visited;
  d.subregion_entries = a.subregion_entries - b.subregion_entries;
  d.contributions = a.contributions - b.contributions;
  d.coverage_checks = a.coverage_checks - b.coverage_checks;
  d.eye_culled = a.eye_culled - b.eye_culled;
  for (std::size_t i = 0; i < rt::op_count; ++i) d.ops.n[i] = a.ops.n[i] - b.ops.n[i];
  return d;
}

// Ops for the work described by `d` (a RayStats difference over one step).
inline rt::OpCounts kernel_ops(const render::RayStats& d, std::uint64_t process_calls,
                               std::uint64_t eye_rays) {
  bool counted = false;
  for (auto v : d.ops.n) counted = counted || v != 0;
  if (counted) return d.ops;
  rt::OpCounts o{};
  o += cost::ray_setup * process_calls;
  o += cost::dda_step * d.cells_visited;
  o += cost::mailbox * (d.sphere_tests + d.triangle_tests + d.cone_tests);
  o += rt::cost::sphere_miss * d.sphere_tests;
  o += rt::cost::triangle_miss * d.triangle_tests;
  o += rt::cost::cone_miss * d.cone_tests;
  o += cost::shade * (d.eye_hits + d.reflected_hits + d.refracted_hits);
  const std::uint64_t spawned = d.shadow + d.reflected + d.refracted;
  o += cost::spawn * spawned;
  o += cost::eye * eye_rays;
  o += cost::coverage_check * d.coverage_checks;
  return o;
}

}  // namespace transray::fw
