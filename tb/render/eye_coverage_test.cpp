#define BOOST_TEST_MODULE render_eye_coverage
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/source_dir.h"
#include "render/database.h"
#include "render/eye_coverage.h"
#include "render/eye_rays.h"
#include "render/kernel.h"
#include "render_test_util.h"

// The eye coverage (render/eye_coverage.h) may only cull an eye ray whose walk would test
// no grid primitive.  Checked ray by ray against the walk itself, on SPD scenes and on
// hard cases: huge and tiny coordinates, a plate seen edge-on (rays grazing along cell
// faces), an eye inside the grid box, every sample layout, float and double.

using namespace transray;

namespace {

// Eye rays only (no effects: nothing is spawned), counted one by one.
template <class R>
struct CountSink {
  static constexpr bool all_local = true;
  static constexpr bool immediate = true;
  accel::Mailbox* mailbox;
  bool local(std::int32_t) const { return true; }
  void forward(const render::RayMessage<R>&) {}
  void spawn(const render::RayMessage<R>&) {}
  void contribute(std::uint32_t, const rt::Vec3<R>&) {}
};

struct Checked {
  std::uint64_t rays = 0, testing = 0, culled = 0;
};

// For every (slot, sample): a ray that tests a grid primitive must be in a marked slot.
template <class R>
Checked check_conservative(const scene::Scene& sc, render::RenderSettings s) {
  if (s.scene_path.empty()) s.scene_path = "test.nff";
  render::resolve(s, sc);
  const render::Database<R> db = render::preprocess<R>(sc, render::preprocess_options(s));
  const render::FilmLayout layout = render::film_layout(s);
  const render::CameraFrame cam = render::CameraFrame::from_scene(sc.camera, layout.width, layout.height);
  const render::EyeCoverage cover = render::EyeCoverage::build(db.grid, cam, layout);
  const render::KernelParams params = render::kernel_params(s);  // no coverage: the full walk
  accel::Mailbox mb(db.prim_count);
  CountSink<R> sink{&mb};
  Checked c;
  const std::uint32_t samples = layout.corners ? 1u : static_cast<std::uint32_t>(layout.spp);
  for (std::uint32_t slot = 0; slot < layout.slot_count(); ++slot)
    for (std::uint32_t k = 0; k < samples; ++k) {
      render::RayMessage<R> m = render::eye_ray<R>(cam, layout, slot, k, s.seed);
      render::RayStats st;
      render::launch<R, render::Effects<false, false, false, false>>(db, params, m, sink, st);
      ++c.rays;
      // intersection_tests is summed by finalise(); the kernel counts per kind.
      const bool tested = st.sphere_tests + st.triangle_tests + st.cone_tests > st.global_tests;
      c.testing += tested;
      c.culled += !cover.may_hit(slot);
      if (tested && !cover.may_hit(slot)) {
        BOOST_ERROR("slot " << slot << " sample " << k << " tests a grid primitive but is not covered");
        return c;
      }
    }
  return c;
}

scene::Scene spd(const std::string& name) { return scene::read_nff_file(tb::spd_dir() + "/" + name + ".nff"); }

// Sparse random small triangles in a cube of side `size` at `centre`, seen from `eye`.
scene::Scene sparse_triangles(double size, double centre, const std::string& eye, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5), v(-0.03, 0.03);
  std::ostringstream o;
  o.precision(17);
  o << "v\nfrom " << eye << "\nat " << centre << " " << centre << " " << centre
    << "\nup 0 0 1\nangle 40\nhither 0.01\nresolution 48 48\nb 0 0 0\nl 0 0 " << centre + 4 * size
    << "\nf 1 1 1 1 0 1 0 1\n";
  for (int i = 0; i < n; ++i) {
    const double cx = centre + size * u(rng), cy = centre + size * u(rng), cz = centre + size * u(rng);
    o << "p 3\n";
    for (int k = 0; k < 3; ++k)
      o << cx + size * v(rng) << " " << cy + size * v(rng) << " " << cz + size * v(rng) << "\n";
  }
  return scene::read_nff_string(o.str(), "sparse.nff");
}

std::string eye_at(double centre, double d) {
  std::ostringstream o;
  o.precision(17);
  o << centre + d << " " << centre - 0.7 * d << " " << centre + 0.4 * d;
  return o.str();
}

template <class R>
void check_layouts(const scene::Scene& sc, Checked& total) {
  for (int layout = 0; layout < 3; ++layout) {
    render::RenderSettings s = tb::small_settings(40, 32);
    if (layout == 1) {
      s.spp = 3;
      s.spp_given = true;
      s.seed = 11;
    }
    if (layout == 2) s.spd = true;  // corner rays (512x512 by the procedure: keep it small)
    if (layout == 2) {
      s.width = s.height = 0;
      s.resolution_given = false;
    }
    const Checked c = check_conservative<R>(sc, s);
    total.rays += c.rays;
    total.testing += c.testing;
    total.culled += c.culled;
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(culls_only_rays_that_test_nothing_on_spd_scenes) {
  for (const char* name : {"tetra-s2", "balls-s1", "mount-s3", "teapot-s2"}) {
    BOOST_TEST_CONTEXT(name) {
      const scene::Scene sc = spd(name);
      for (int p = 0; p < 2; ++p) {
        render::RenderSettings s = tb::small_settings(96, 96, p ? render::Precision::double_ : render::Precision::single_);
        const Checked c = p ? check_conservative<double>(sc, s) : check_conservative<float>(sc, s);
        BOOST_TEST(c.testing > 0u);
        BOOST_TEST(c.testing + c.culled <= c.rays);
      }
    }
  }
  // It must also cull: tetra leaves most of its box empty.
  const Checked t = check_conservative<float>(spd("tetra-s2"), tb::small_settings(96, 96));
  BOOST_TEST(t.culled > t.rays / 10);
}

BOOST_AUTO_TEST_CASE(huge_tiny_and_grazing_cases_in_both_precisions) {
  Checked total;
  for (double scale : {1e-4, 1.0, 3e5}) {
    for (double centre : {0.0, 50.0 * scale, 1e4 * scale}) {
      BOOST_TEST_CONTEXT("scale " << scale << " centre " << centre) {
        const scene::Scene sc = sparse_triangles(scale, centre, eye_at(centre, 2.5 * scale), 60, 5);
        check_layouts<float>(sc, total);
        check_layouts<double>(sc, total);
      }
    }
  }
  // A plate of triangles in the plane z = 0, the eye in that plane: the eye rays of the
  // middle row graze it along cell faces.
  std::ostringstream o;
  o << "v\nfrom 3 0.25 0\nat 0 0.25 0\nup 0 0 1\nangle 50\nhither 0.01\nresolution 48 48\n"
       "b 0 0 0\nl 0 0 5\nf 1 1 1 1 0 1 0 1\n";
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      o << "p 3\n" << i * 0.125 - 0.5 << " " << j * 0.125 - 0.5 << " 0\n" << i * 0.125 - 0.4 << " "
        << j * 0.125 - 0.5 << " 0\n" << i * 0.125 - 0.5 << " " << j * 0.125 - 0.4 << " 0\n";
  o << "s 0 0 0.6 0.05\n";  // gives the box height
  const scene::Scene plate = scene::read_nff_string(o.str(), "plate.nff");
  check_layouts<float>(plate, total);
  check_layouts<double>(plate, total);
  BOOST_TEST(total.testing > 0u);
  BOOST_TEST(total.culled > 0u);
}

BOOST_AUTO_TEST_CASE(eye_inside_the_grid_box_turns_coverage_off) {
  const scene::Scene sc = sparse_triangles(1.0, 0.0, "0.01 0.02 0.03", 80, 9);
  render::RenderSettings s = tb::small_settings(32, 32);
  s.scene_path = "inside.nff";
  render::resolve(s, sc);
  const render::Database<float> db = render::preprocess<float>(sc, render::preprocess_options(s));
  const render::FilmLayout layout = render::film_layout(s);
  const render::CameraFrame cam = render::CameraFrame::from_scene(sc.camera, 32, 32);
  const render::EyeCoverage cover = render::EyeCoverage::build(db.grid, cam, layout);
  BOOST_TEST(cover.all());
  BOOST_TEST(cover.marked_count() == layout.slot_count());
  BOOST_TEST(cover.modelled_bytes() == 0u);
  check_conservative<float>(sc, s);
}

BOOST_AUTO_TEST_CASE(same_image_counts_and_tests_with_and_without_coverage) {
  for (const char* name : {"tetra-s2", "balls-s1", "mount-s3"}) {
    BOOST_TEST_CONTEXT(name) {
      const scene::Scene sc = spd(name);
      render::RenderSettings on = tb::small_settings(80, 64);
      render::RenderSettings off = on;
      off.eye_coverage = false;
      const render::RenderResult a = tb::render_scene(sc, on), b = tb::render_scene(sc, off);
      BOOST_TEST((a.film.slots() == b.film.slots()));
      const render::RayStats& x = a.report.stats;
      const render::RayStats& y = b.report.stats;
      BOOST_TEST(x.total_rays() == y.total_rays());
      BOOST_TEST(x.eye_hits == y.eye_hits);
      BOOST_TEST(x.shadow_blocked == y.shadow_blocked);
      BOOST_TEST(x.reflected_hits == y.reflected_hits);
      BOOST_TEST(x.refracted_hits == y.refracted_hits);
      BOOST_TEST(x.intersection_tests == y.intersection_tests);
      BOOST_TEST(x.mailbox_skips == y.mailbox_skips);
      BOOST_TEST(x.contributions == y.contributions);
      BOOST_TEST(x.coverage_checks == x.eye);
      BOOST_TEST(y.coverage_checks == 0u);
      BOOST_TEST(x.eye_culled > 0u);
      BOOST_TEST(x.cells_visited < y.cells_visited);  // the culled rays' empty walks went
    }
  }
}
