#include "render/kernel_ops.h"

#include "rt/kernel_costs.h"

namespace transray::render {

namespace cost {
using rt::Op;
using rt::cost::make;
const rt::OpCounts dda_setup = make({{Op::fp_div, 3}, {Op::fp_cmp, 6}, {Op::branch, 6},
    {Op::int_alu, 15}, {Op::int_mul, 3}, {Op::local_load, 6}, {Op::local_store, 16}});
const rt::OpCounts dda_enter = make({{Op::fp_add, 9}, {Op::fp_mul, 9}, {Op::fp_cmp, 21},
    {Op::branch, 21}, {Op::int_alu, 24}, {Op::int_mul, 2}, {Op::db_load, 12},
    {Op::local_load, 9}, {Op::local_store, 8}});
const rt::OpCounts dda_cell = make({{Op::fp_add, 1}, {Op::fp_mul, 1}, {Op::fp_cmp, 5},
    {Op::branch, 6}, {Op::int_alu, 8}, {Op::db_load, 3}, {Op::local_load, 6},
    {Op::local_store, 2}});
const rt::OpCounts mailbox_check = make({{Op::int_alu, 2}, {Op::branch, 1}, {Op::db_load, 1},
    {Op::local_load, 1}, {Op::local_store, 1}});
const rt::OpCounts shade_hit = make({{Op::fp_add, 12}, {Op::fp_mul, 9}, {Op::fp_cmp, 4},
    {Op::branch, 8}, {Op::int_alu, 6}, {Op::db_load, 6}, {Op::local_load, 8},
    {Op::local_store, 6}});
const rt::OpCounts shade_light = make({{Op::fp_add, 8}, {Op::fp_mul, 15}, {Op::fp_div, 1},
    {Op::fp_sqrt, 1}, {Op::fp_cmp, 3}, {Op::branch, 4}, {Op::int_alu, 2}, {Op::db_load, 6},
    {Op::local_load, 12}, {Op::local_store, 12}});
const rt::OpCounts shade_highlight = make({{Op::fp_add, 8}, {Op::fp_mul, 12}, {Op::fp_div, 2},
    {Op::fp_cmp, 2}, {Op::branch, 2}, {Op::local_load, 4}});
// Eye coverage (eye_coverage.h): the slot's bit, one load, shift, mask and branch.
const rt::OpCounts coverage_check = make({{Op::int_alu, 4}, {Op::db_load, 1}, {Op::branch, 1}});
const rt::OpCounts contribution = make({{Op::fp_mul, 3}, {Op::fp_cmp, 3}, {Op::branch, 3},
    {Op::int_alu, 9}, {Op::local_load, 3}, {Op::local_store, 3}});
}  // namespace cost

rt::OpCounts kernel_ops(const RayStats& s) {
  namespace k = rt::cost;
  rt::OpCounts o{};
  // Eye rays culled by the coverage never set up a DDA: they cost their look-up only.
  const std::uint64_t launched = s.total_rays() - s.eye_culled;
  o += cost::dda_setup * (launched + s.processed);  // dda_begin runs dda_setup too
  o += cost::dda_enter * launched;
  o += cost::coverage_check * s.coverage_checks;
  o += k::prepare_ray * s.prepared;
  o += cost::dda_cell * s.cells_visited;
  o += cost::mailbox_check * (s.intersection_tests - s.global_tests + s.mailbox_skips);
  o += k::sphere_hit * s.sphere_hits + k::sphere_miss * (s.sphere_tests - s.sphere_hits);
  o += k::triangle_hit * s.triangle_hits + k::triangle_miss * (s.triangle_tests - s.triangle_hits);
  o += k::cone_hit * s.cone_hits + k::cone_miss * (s.cone_tests - s.cone_hits);
  o += (k::sphere_hit_point + k::sphere_normal) * s.shaded[0];
  o += (k::triangle_hit_point + k::triangle_normal) * s.shaded[1];
  o += k::cone_normal * s.shaded[2];
  o += cost::shade_hit * (s.shaded[0] + s.shaded[1] + s.shaded[2]);
  o += cost::shade_light * s.light_samples;
  o += cost::shade_highlight * s.highlights;
  o += k::offset_unit * s.spawn_normals;  // once per hit that spawns (kernel.h shade)
  o += k::offset_origin_unit * (s.shadow + s.reflected + s.refracted);
  o += cost::contribution * s.contributions;
  return o;
}

}  // namespace transray::render
