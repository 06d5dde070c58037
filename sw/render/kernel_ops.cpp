#include "render/kernel_ops.h"

#include <array>

#include "rt/kernel_costs.h"

namespace transray::render {

namespace cost {
using rt::Op;
using rt::cost::make;
constexpr rt::OpCounts dda_setup = make({{Op::fp_div, 3}, {Op::fp_cmp, 6}, {Op::branch, 6},
    {Op::int_alu, 15}, {Op::int_mul, 3}, {Op::local_load, 6}, {Op::local_store, 16}});
constexpr rt::OpCounts dda_enter = make({{Op::fp_add, 9}, {Op::fp_mul, 9}, {Op::fp_cmp, 21},
    {Op::branch, 21}, {Op::int_alu, 24}, {Op::int_mul, 2}, {Op::db_load, 12},
    {Op::local_load, 9}, {Op::local_store, 8}});
constexpr rt::OpCounts dda_cell = make({{Op::fp_add, 1}, {Op::fp_mul, 1}, {Op::fp_cmp, 5},
    {Op::branch, 6}, {Op::int_alu, 8}, {Op::db_load, 3}, {Op::local_load, 6},
    {Op::local_store, 2}});
constexpr rt::OpCounts mailbox_check = make({{Op::int_alu, 2}, {Op::branch, 1}, {Op::db_load, 1},
    {Op::local_load, 1}, {Op::local_store, 1}});
constexpr rt::OpCounts shade_hit = make({{Op::fp_add, 12}, {Op::fp_mul, 9}, {Op::fp_cmp, 4},
    {Op::branch, 8}, {Op::int_alu, 6}, {Op::db_load, 6}, {Op::local_load, 8},
    {Op::local_store, 6}});
constexpr rt::OpCounts shade_light = make({{Op::fp_add, 8}, {Op::fp_mul, 15}, {Op::fp_div, 1},
    {Op::fp_sqrt, 1}, {Op::fp_cmp, 3}, {Op::branch, 4}, {Op::int_alu, 2}, {Op::db_load, 6},
    {Op::local_load, 12}, {Op::local_store, 12}});
constexpr rt::OpCounts shade_highlight = make({{Op::fp_add, 8}, {Op::fp_mul, 12}, {Op::fp_div, 2},
    {Op::fp_cmp, 2}, {Op::branch, 2}, {Op::local_load, 4}});
// Eye coverage (eye_coverage.h): the slot's bit, one load, shift, mask and branch.
constexpr rt::OpCounts coverage_check = make({{Op::int_alu, 4}, {Op::db_load, 1}, {Op::branch, 1}});
// Shadow cache (shadow_cache.h): the light's entry loaded and compared with "empty"; a
// blocker found by the walk stored.  The test itself is priced as any test.
constexpr rt::OpCounts shadow_cache_lookup = make({{Op::int_alu, 2}, {Op::branch, 1}, {Op::local_load, 1}});
constexpr rt::OpCounts shadow_cache_store = make({{Op::int_alu, 1}, {Op::local_store, 1}});
constexpr rt::OpCounts contribution = make({{Op::fp_mul, 3}, {Op::fp_cmp, 3}, {Op::branch, 3},
    {Op::int_alu, 9}, {Op::local_load, 3}, {Op::local_store, 3}});
}  // namespace cost

namespace {
namespace k = rt::cost;
// The terms of kernel_ops: a cost vector each, times a count from the statistics
// (kernel_ops' m[], in this order).  A cost vector has a few non-zero entries of eleven,
// and the firmware prices every kernel step (several a ray), so only the non-zero
// products are formed (21 vector multiply-adds were 3 150 instructions a call, 2 % of a
// machine run; now 1 280).  Integer arithmetic, so the sums are the same in any order.
constexpr rt::OpCounts term_cost[] = {
    cost::dda_setup,                            // launched + processed
    cost::dda_enter,                            // launched
    cost::coverage_check,                       // coverage checks
    k::prepare_ray,                             // prepared
    cost::dda_cell,                             // cells visited
    cost::mailbox_check,                        // cell items looked at
    k::sphere_hit, k::sphere_miss,              // sphere hits, misses
    k::triangle_hit, k::triangle_miss,          // triangle hits, misses
    k::cone_hit, k::cone_miss,                  // cone hits, misses
    k::sphere_hit_point + k::sphere_normal,     // shaded spheres
    k::triangle_hit_point + k::triangle_normal, // shaded triangles
    k::cone_normal,                             // shaded cones
    cost::shade_hit,                            // shaded hits
    cost::shade_light,                          // light samples
    cost::shade_highlight,                      // highlights
    k::offset_unit,                             // hits that spawn
    k::offset_origin_unit,                      // spawned rays
    cost::contribution,                         // contributions
    cost::shadow_cache_lookup,                  // shadow cache look-ups
    cost::shadow_cache_store,                   // shadow cache stores
};
constexpr std::size_t term_count = sizeof(term_cost) / sizeof(term_cost[0]);

struct product {
  std::uint8_t term, op;
  std::uint64_t cost;
};
constexpr std::size_t product_count() {
  std::size_t n = 0;
  for (const auto& c : term_cost)
    for (auto v : c.n) n += v != 0;
  return n;
}
constexpr std::array<product, product_count()> products() {
  std::array<product, product_count()> p{};
  std::size_t n = 0;
  for (std::size_t t = 0; t < term_count; ++t)
    for (std::size_t i = 0; i < rt::op_count; ++i)
      if (term_cost[t].n[i] != 0)
        p[n++] = {static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(i), term_cost[t].n[i]};
  return p;
}
constexpr auto nonzero = products();
}  // namespace

rt::OpCounts kernel_ops(const RayStats& s) {
  // Eye rays culled by the coverage never set up a DDA: they cost their look-up only.
  const std::uint64_t launched = s.total_rays() - s.eye_culled;
  const std::uint64_t m[] = {
      launched + s.processed,  // dda_begin runs dda_setup too
      launched,
      s.coverage_checks,
      s.prepared,
      s.cells_visited,
      s.intersection_tests - s.global_tests + s.mailbox_skips,
      s.sphere_hits, s.sphere_tests - s.sphere_hits,
      s.triangle_hits, s.triangle_tests - s.triangle_hits,
      s.cone_hits, s.cone_tests - s.cone_hits,
      s.shaded[0], s.shaded[1], s.shaded[2],
      s.shaded[0] + s.shaded[1] + s.shaded[2],
      s.light_samples,
      s.highlights,
      s.spawn_normals,  // once per hit that spawns (kernel.h shade)
      s.shadow + s.reflected + s.refracted,
      s.contributions,
      s.shadow_cache_lookups,
      s.shadow_cache_stores,
  };
  static_assert(sizeof(m) / sizeof(m[0]) == term_count, "a count for every term");
  rt::OpCounts o{};
  for (const product& p : nonzero) o.n[p.op] += p.cost * m[p.term];
  return o;
}

}  // namespace transray::render
