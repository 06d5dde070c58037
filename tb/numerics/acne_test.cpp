#define BOOST_TEST_MODULE numerics_acne
#include <boost/test/unit_test.hpp>

// Issue 5 item 5 (b) and (e): a floor under a light (scenes/floor.nff) has zero acne
// pixels, in float and double, at every scale, with the floor as a global primitive or
// in the grid, with a grazing light, at 1 and 4 samples per pixel.  The floor is alone
// in the scene, so nothing may block a shadow ray: every floor pixel must have its
// analytic value N.L * Kd * colour * I, and `shadow_blocked` must be 0.
#include <cmath>
#include <cstdio>
#include <string>

#include "numerics_util.h"

using namespace transray;
using namespace transray::tb::numerics;
using render::Precision;

namespace {

constexpr int W = 128, H = 128;

struct FloorCase {
  std::string name;
  scene::Scene scene;
  bool globals = true;
  int spp = 1;
};

// The analytic image of the floor scene: floor (z = 0 plane, the scene's polygon's
// square) with diffuse Lambert shading from one unoccluded light, background elsewhere.
struct FloorAnalytic {
  const scene::Scene& sc;
  render::CameraFrame cam;
  double lo_x, hi_x, lo_y, hi_y, z;

  explicit FloorAnalytic(const scene::Scene& s)
      : sc(s), cam(render::CameraFrame::from_scene(s.camera, W, H)) {
    const auto& v = s.polygons.at(0).vertices;
    lo_x = hi_x = v[0].x;
    lo_y = hi_y = v[0].y;
    z = v[0].z;
    for (const auto& p : v) {
      lo_x = std::min(lo_x, p.x); hi_x = std::max(hi_x, p.x);
      lo_y = std::min(lo_y, p.y); hi_y = std::max(hi_y, p.y);
    }
  }
  // Floor hit of the ray through image point (x, y); false for the background.
  bool hit(double x, double y, scene::dvec3& p) const {
    const rt::dvec3 d = cam.direction(x, y);
    if (!(d.z < 0)) return false;
    const double t = (z - sc.camera.from.z) / d.z;
    p = sc.camera.from + t * d;
    return p.x >= lo_x && p.x <= hi_x && p.y >= lo_y && p.y <= hi_y;
  }
  // Pixel (x, y) is well inside the floor: its centre and the four half-pixel
  // neighbours hit it (the horizon and the floor's far edge are hit-or-miss there).
  bool inside(int x, int y) const {
    scene::dvec3 p;
    for (const auto& o : {std::pair{0.0, 0.0}, {-0.5, 0.0}, {0.5, 0.0}, {0.0, -0.5}, {0.0, 0.5}})
      if (!hit(x + o.first, y + o.second, p)) return false;
    return true;
  }
  // Linear value of a floor point (channel c).
  double value(const scene::dvec3& p, int c) const {
    const scene::Material& m = sc.materials.at(sc.polygons[0].material);
    double v = 0;
    for (const auto& l : sc.lights) {
      const scene::dvec3 L = glm::normalize(l.position - p);
      v += m.colour[c] * m.kd * std::max(0.0, L.z) * render::light_intensity(sc.lights.size()) * l.colour[c];
    }
    return v;
  }
};

std::vector<FloorCase> cases() {
  const scene::Scene base = load_scene("floor.nff");
  BOOST_REQUIRE_EQUAL(base.polygons.size(), 1u);
  BOOST_REQUIRE_EQUAL(base.lights.size(), 1u);
  scene::Scene grazing = base;  // light 0.4 degrees above the far floor: grazing shadow rays
  grazing.lights[0].position = {60, 140, 1.2};
  const scene::dvec3 far(1e5, 1e5, 1e5);
  return {{"as shipped", base},
          {"floor in the grid", base, false},
          {"4 spp jittered", base, true, 4},
          {"translated 1e5", translated(base, far)},
          {"scaled 1e-3", scaled(base, 1e-3)},
          {"scaled 1e4", scaled(base, 1e4)},
          {"scaled 1e-3 and translated 1e5", translated(scaled(base, 1e-3), far)},
          {"grazing light", grazing},
          {"grazing light, floor in the grid", grazing, false},
          {"grazing light scaled 1e4", scaled(grazing, 1e4)}};
}

struct AcneCount {
  int floor_pixels = 0, dark = 0, wrong = 0;
  double max_err = 0;
};

// Floor pixels at 1 spp: compare with the analytic value.  At 4 spp the samples are
// jittered, so only the dark test applies (every sample lit: the pixel is at least the
// darkest analytic value of its neighbourhood).
AcneCount count_acne(const FloorCase& fc, const CheckedImage& img) {
  const FloorAnalytic fa(fc.scene);
  const std::vector<double> lin = img.film.resolve_linear();
  AcneCount n;
  for (int y = 1; y < H - 1; ++y)
    for (int x = 1; x < W - 1; ++x) {
      if (!fa.inside(x, y)) continue;
      ++n.floor_pixels;
      scene::dvec3 p(0.0);  // set by hit(); initialised for the compiler
      fa.hit(x, y, p);
      for (int c = 0; c < 3; ++c) {
        const double got = lin[3 * (static_cast<std::size_t>(y) * W + x) + c];
        const double want = fa.value(p, c);
        if (fc.spp == 1) {
          const double err = std::fabs(got - want);
          n.max_err = std::max(n.max_err, err);
          if (err > 1e-3) ++n.wrong;
        }
        // Acne: a lit sample turned dark.  Half the analytic value would be two of four
        // samples shadowed; at 1 spp any shadowed pixel is 0.
        if (got < 0.75 * want) {
          ++n.dark;
          break;
        }
      }
    }
  return n;
}

void check_case(const FloorCase& fc, Precision p) {
  render::RenderSettings st = small_settings(W, H, p, fc.spp);
  render::PreprocessOptions po;
  po.globals = fc.globals;
  st.grid_no_globals = !fc.globals;
  const CheckedImage img = render_checked(fc.scene, st, po);
  const AcneCount n = count_acne(fc, img);
  std::printf("floor %-34s %-6s floor pixels %5d, dark %d, wrong %d, max |error| %.2e, shadow rays %llu blocked %llu\n",
              fc.name.c_str(), render::precision_name(p), n.floor_pixels, n.dark, n.wrong, n.max_err,
              static_cast<unsigned long long>(img.stats.shadow),
              static_cast<unsigned long long>(img.stats.shadow_blocked));
  BOOST_TEST_INFO(fc.name << " " << render::precision_name(p));
  BOOST_TEST(same_film(img.film, render_library(fc.scene, st).film));
  BOOST_TEST(n.floor_pixels > W * H / 3);
  BOOST_TEST(n.dark == 0);
  BOOST_TEST(n.wrong == 0);
  BOOST_TEST(img.stats.shadow > 0u);
  BOOST_TEST(img.stats.shadow_blocked == 0u);
  BOOST_TEST(img.anomalies.total() == 0u);
}

}  // namespace

BOOST_AUTO_TEST_CASE(floor_has_no_acne_float) {
  for (const FloorCase& fc : cases()) check_case(fc, Precision::single_);
}

BOOST_AUTO_TEST_CASE(floor_has_no_acne_double) {
  for (const FloorCase& fc : cases()) check_case(fc, Precision::double_);
}

// The acne count can fail: a ball between the floor and the light shadows part of it.
BOOST_AUTO_TEST_CASE(acne_count_detects_a_shadowed_floor) {
  for (Precision p : {Precision::single_, Precision::double_}) {
    FloorCase fc{"with a blocker", load_scene("floor.nff")};
    fc.scene.spheres.push_back({{10, 15, 12}, 3, fc.scene.polygons[0].material});
    const CheckedImage img = render_checked(fc.scene, small_settings(W, H, p));
    const AcneCount n = count_acne(fc, img);
    BOOST_TEST(n.dark > 0);
    BOOST_TEST(img.stats.shadow_blocked > 0u);
  }
}
