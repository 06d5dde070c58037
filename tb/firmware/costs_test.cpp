#define BOOST_TEST_MODULE firmware_costs
#include <boost/test/unit_test.hpp>

#include "common/source_dir.h"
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
