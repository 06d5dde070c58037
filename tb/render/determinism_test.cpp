#define BOOST_TEST_MODULE render_determinism
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <random>

#include "common/source_dir.h"
#include "render/film.h"
#include "render_test_util.h"

using namespace transray;
using render::Precision;

namespace {
scene::Scene spd(const std::string& name) { return scene::read_nff_file(tb::spd_dir() + "/" + name + ".nff"); }

void same(const render::RenderResult& a, const render::RenderResult& b) {
  BOOST_TEST((a.film.slots() == b.film.slots()));
  BOOST_TEST((a.report.stats == b.report.stats));
  BOOST_TEST(a.film.resolve_rgb8() == b.film.resolve_rgb8());
}
}  // namespace

BOOST_AUTO_TEST_CASE(fixed_point_sum_is_order_independent) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> c(5000);
  for (auto& v : c) v = u(rng) * std::pow(10.0, -static_cast<int>(u(rng) * 8));
  render::Film a(render::FilmLayout{1, 1, 1, false}), b(render::FilmLayout{1, 1, 1, false});
  for (double v : c) a.add(0, v, v * 0.5, v * 0.25);
  std::shuffle(c.begin(), c.end(), rng);
  for (double v : c) b.add(0, v, v * 0.5, v * 0.25);
  BOOST_TEST((a.slot(0) == b.slot(0)));
  BOOST_TEST(render::to_fixed(std::nan("")) == 0);
  BOOST_TEST(render::to_fixed(-1.0) == 0);
  BOOST_TEST(render::to_fixed(1.0) == (std::int64_t{1} << 32));
}

BOOST_AUTO_TEST_CASE(same_image_twice_and_for_any_thread_count) {
  for (const char* name : {"balls-s2", "mount-s3", "rings-s2", "tree-s6"}) {
    for (Precision p : {Precision::single_, Precision::double_}) {
      BOOST_TEST_CONTEXT(name << " " << render::precision_name(p)) {
        const scene::Scene sc = spd(name);
        auto s = tb::small_settings(40, 40, p);
        auto a = tb::render_scene(sc, s);
        auto b = tb::render_scene(sc, s);
        same(a, b);
        s.threads = 2;
        auto c = tb::render_scene(sc, s);
        same(a, c);
        s.threads = 3;
        s.spp = 3;
        s.spp_given = true;
        auto d = tb::render_scene(sc, s);
        s.threads = 1;
        auto e = tb::render_scene(sc, s);
        same(d, e);
        BOOST_TEST(d.report.supersampling);
        BOOST_TEST(d.report.stats.eye == 40u * 40u * 3u);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(seed_changes_jittered_samples_only) {
  const scene::Scene sc = spd("balls-s2");
  auto s = tb::small_settings(24, 24);
  auto a = tb::render_scene(sc, s);
  s.seed = 99;
  auto b = tb::render_scene(sc, s);  // spp 1: pixel centres, the seed is unused
  BOOST_TEST((a.film.slots() == b.film.slots()));
  s.spp = 2;
  s.spp_given = true;
  auto c = tb::render_scene(sc, s);
  s.seed = 0;
  auto d = tb::render_scene(sc, s);
  BOOST_TEST(!(c.film.slots() == d.film.slots()));
}

BOOST_AUTO_TEST_CASE(spd_procedure_shoots_corner_rays) {
  const scene::Scene sc = spd("tetra-s2");
  auto s = tb::small_settings(32, 32);
  s.spd = true;
  auto r = tb::render_scene(sc, s);
  BOOST_TEST(r.report.stats.eye == 33u * 33u);
  BOOST_TEST(r.film.layout().corners);
  BOOST_TEST(r.film.resolve_rgb8().size() == 32u * 32u * 3u);
  // Default SPD run: 512 x 512, depth 5.
  render::RenderSettings d;
  d.scene_path = "tetra-s2.nff";
  d.spd = true;
  render::resolve(d, sc);
  BOOST_TEST(d.width == 512);
  BOOST_TEST(d.height == 512);
  BOOST_TEST(d.depth == 5);
}

BOOST_AUTO_TEST_CASE(effects_follow_the_scene) {
  // tetra: no Ks, no T: no reflected or refracted rays; one light.
  auto t = tb::render_scene(spd("tetra-s2"), tb::small_settings(32, 32));
  BOOST_TEST(!t.report.effects.reflection);
  BOOST_TEST(!t.report.effects.refraction);
  BOOST_TEST(t.report.stats.reflected == 0u);
  BOOST_TEST(t.report.stats.refracted == 0u);
  BOOST_TEST(t.report.stats.shadow > 0u);
  BOOST_TEST(!t.report.supersampling);
  // balls without its lights: no shadow rays at all.
  scene::Scene b = spd("balls-s2");
  b.lights.clear();
  auto r = tb::render_scene(b, tb::small_settings(32, 32));
  BOOST_TEST(!r.report.effects.shadows);
  BOOST_TEST(r.report.stats.shadow == 0u);
  BOOST_TEST(r.report.stats.reflected > 0u);
  // mount has glass: refraction on.
  auto m = tb::render_scene(spd("mount-s3"), tb::small_settings(32, 32));
  BOOST_TEST(m.report.effects.refraction);
  BOOST_TEST(m.report.stats.refracted > 0u);
}

BOOST_AUTO_TEST_CASE(float_and_double_agree_on_spd_scenes) {
  for (const char* name : {"balls-s2", "gears-s2", "teapot-s2", "tetra-s3"}) {
    const scene::Scene sc = spd(name);
    auto f = tb::render_scene(sc, tb::small_settings(48, 48, Precision::single_)).film.resolve_rgb8();
    auto d = tb::render_scene(sc, tb::small_settings(48, 48, Precision::double_)).film.resolve_rgb8();
    std::size_t differ = 0;
    for (std::size_t i = 0; i < f.size(); i += 3)
      if (std::abs(f[i] - d[i]) > 8 || std::abs(f[i + 1] - d[i + 1]) > 8 || std::abs(f[i + 2] - d[i + 2]) > 8) ++differ;
    BOOST_TEST_CONTEXT(name) { BOOST_TEST(differ <= f.size() / 3 / 50); }  // under 2% of pixels
  }
}

BOOST_AUTO_TEST_CASE(global_primitives_do_not_change_the_image) {
  // The floors kept out of the grid give the same hits as with every primitive in it.
  for (const char* name : {"balls-s2", "tree-s6"}) {
    const scene::Scene sc = spd(name);
    auto s = tb::small_settings(40, 40);
    s.scene_path = name;
    render::resolve(s, sc);
    auto a = render::render_native(sc, s);
    BOOST_TEST(a.report.database.globals > 0u);
    s.grid_no_globals = true;
    auto b = render::render_native(sc, s);
    BOOST_TEST(b.report.database.globals == 0u);
    const auto ia = a.film.resolve_rgb8(), ib = b.film.resolve_rgb8();
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ia.size(); ++i) differ += ia[i] != ib[i];
    BOOST_TEST_CONTEXT(name) { BOOST_TEST(differ <= 3u); }
  }
}
