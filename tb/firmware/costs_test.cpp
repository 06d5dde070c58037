#define BOOST_TEST_MODULE firmware_costs
#include <boost/test/unit_test.hpp>

#include <random>

#include "common/source_dir.h"
#include "rt/kernel_costs.h"
#include "firmware/costs.h"
#include "render/native_renderer.h"
#include "scene/nff_reader.h"

// The firmware charges each kernel step render::kernel_ops of the step's RayStats
// difference (firmware/costs.h), so the steps of a frame add up to exactly the frame's
// op count: the difference must carry every counter kernel_ops reads.

using namespace transray;

namespace {
render::RayStats frame_stats(const char* scene, int res) {
  const std::string path = tb::spd_dir() + "/" + scene;
  const scene::Scene sc = scene::read_nff_file(path);
  render::RenderSettings s;
  s.scene_path = path;
  s.width = s.height = res;
  s.resolution_given = true;
  render::resolve(s, sc);
  render::RayStats st = render::render_native(sc, s).report.stats;
  st.intersection_tests = 0;  // as a processor's running counters hold them (finalise sets it)
  st.ops = {};
  return st;
}
}  // namespace

BOOST_AUTO_TEST_CASE(steps_add_up_to_the_frame_op_count) {
  // Two snapshots of running counters: "before" a smaller frame's, "after" the sum.
  for (const char* scene : {"mount-s3.nff", "rings-s2.nff", "balls-s1.nff"}) {
    BOOST_TEST_CONTEXT(scene) {
      const render::RayStats small = frame_stats(scene, 8), big = frame_stats(scene, 12);
      render::RayStats after = small;
      after += big;
      render::RayStats total = after;
      render::finalise(total);
      const rt::OpCounts steps = fw::step_ops(small, 0) + fw::step_ops(after - small, 0);
      BOOST_TEST((steps == total.ops));
      // Eye rays generated on the worker are charged on top.
      BOOST_TEST((fw::step_ops(small, 3) == fw::step_ops(small, 0) + fw::cost::eye * 3));
    }
  }
}

// kernel_ops forms only the non-zero products of its cost table; its definition is the
// sum of each cost vector times the count of what it prices, which this spells out.
BOOST_AUTO_TEST_CASE(kernel_ops_is_each_cost_times_its_count) {
  namespace c = render::cost;
  namespace k = rt::cost;
  std::mt19937_64 rng(1989);
  for (int trial = 0; trial < 200; ++trial) {
    auto draw = [&] { return rng() % (trial < 100 ? 1000 : 1'000'000'007ull); };
    render::RayStats s;
    s.eye = draw(); s.shadow = draw(); s.reflected = draw(); s.refracted = draw();
    s.eye_culled = s.eye / 3;
    s.sphere_tests = draw(); s.triangle_tests = draw(); s.cone_tests = draw();
    s.sphere_hits = s.sphere_tests / 2; s.triangle_hits = s.triangle_tests / 5;
    s.cone_hits = s.cone_tests / 7;
    s.intersection_tests = s.sphere_tests + s.triangle_tests + s.cone_tests;
    s.global_tests = s.intersection_tests / 11;
    s.mailbox_skips = draw(); s.highlights = draw(); s.processed = draw(); s.prepared = draw();
    s.light_samples = draw(); s.cells_visited = draw(); s.contributions = draw();
    s.spawn_normals = draw(); s.coverage_checks = draw();
    s.shadow_cache_lookups = draw(); s.shadow_cache_stores = draw();
    for (auto& x : s.shaded) x = draw();
    const std::uint64_t launched = s.total_rays() - s.eye_culled;
    rt::OpCounts want = c::dda_setup * (launched + s.processed) + c::dda_enter * launched +
                        c::coverage_check * s.coverage_checks + k::prepare_ray * s.prepared +
                        c::dda_cell * s.cells_visited +
                        c::mailbox_check * (s.intersection_tests - s.global_tests + s.mailbox_skips);
    want += k::sphere_hit * s.sphere_hits + k::sphere_miss * (s.sphere_tests - s.sphere_hits);
    want += k::triangle_hit * s.triangle_hits + k::triangle_miss * (s.triangle_tests - s.triangle_hits);
    want += k::cone_hit * s.cone_hits + k::cone_miss * (s.cone_tests - s.cone_hits);
    want += (k::sphere_hit_point + k::sphere_normal) * s.shaded[0];
    want += (k::triangle_hit_point + k::triangle_normal) * s.shaded[1];
    want += k::cone_normal * s.shaded[2];
    want += c::shade_hit * (s.shaded[0] + s.shaded[1] + s.shaded[2]);
    want += c::shade_light * s.light_samples + c::shade_highlight * s.highlights;
    want += k::offset_unit * s.spawn_normals;
    want += k::offset_origin_unit * (s.shadow + s.reflected + s.refracted);
    want += c::contribution * s.contributions;
    want += c::shadow_cache_lookup * s.shadow_cache_lookups + c::shadow_cache_store * s.shadow_cache_stores;
    BOOST_TEST((render::kernel_ops(s) == want), "trial " << trial);
  }
}
