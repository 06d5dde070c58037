#define BOOST_TEST_MODULE numerics_scale
#include <boost/test/unit_test.hpp>

// Issue 5 item 5 (a) and (e): a scene, the same scene translated 1e5 from the origin,
// scaled by 1e-3 and by 1e4 (and both: a tiny scene far away) renders the same image,
// in float and in double; float does not speckle against double; no pixel, ray or
// contribution of any of these images is NaN or Inf.
//
// Tolerance (docs/accuracy.md, "What the tests guarantee"), in 8-bit steps:
//  - a pixel DIFFERS if a channel differs by more than 1/255 (2 or more steps);
//  - a differing pixel is a SPECKLE if the reference is smooth there (no 8-neighbour
//    differs from it by more than 6/255), or if its value lies more than 8/255 outside
//    the range the reference has over the pixel's 3x3 neighbourhood.  A sub-pixel shift
//    of an edge (silhouette, shadow, checker square, reflection) gives an edge pixel the
//    colour of one side of the edge; acne, a leak or a NaN turned black is a value found
//    nowhere around it.  Speckles: zero.
//  - at most k = max(2, edges / 50) pixels may differ at all, where `edges` counts the
//    reference's edge pixels: 2 % of them, at least 2.  Rounding moves an edge by far
//    less than a pixel, so only the few edge pixels whose centre ray passes within a
//    rounding error of the edge can flip.
#include <cstdio>
#include <string>

#include "numerics_util.h"

using namespace transray;
using namespace transray::tb::numerics;
using render::Precision;

namespace {

constexpr int W = 64, H = 64;
const Tolerance tol{};  // 1, 6, 8 steps (numerics_util.h)

int allowed(const Comparison& c) { return std::max(2, c.edges / 50); }

struct Variant {
  std::string name;
  scene::Scene scene;
};

std::vector<Variant> variants(const scene::Scene& s) {
  const scene::dvec3 far(1e5, 1e5, 1e5);
  return {{"translated 1e5", translated(s, far)},
          {"scaled 1e-3", scaled(s, 1e-3)},
          {"scaled 1e4", scaled(s, 1e4)},
          {"scaled 1e-3 and translated 1e5", translated(scaled(s, 1e-3), far)}};
}

const char* pname(Precision p) { return render::precision_name(p); }

void expect_clean(const CheckedImage& img, const std::string& what) {
  BOOST_TEST_INFO(what);
  BOOST_TEST(img.anomalies.nonfinite_contributions == 0u);
  BOOST_TEST(img.anomalies.negative_contributions == 0u);
  BOOST_TEST(img.anomalies.nonfinite_rays == 0u);
  BOOST_TEST(img.anomalies.nonfinite_pixels == 0u);
}

void check_scene(const std::string& file) {
  const scene::Scene base = load_scene(file);
  Image8 ref[2];
  for (Precision p : {Precision::single_, Precision::double_}) {
    const render::RenderSettings st = small_settings(W, H, p);
    const CheckedImage img = render_checked(base, st);
    // The checked driver is the renderer: same film bit for bit as render_native.
    BOOST_TEST_INFO(file << " " << pname(p));
    BOOST_TEST(same_film(img.film, render_library(base, st).film));
    expect_clean(img, file + " " + pname(p));
    ref[p == Precision::double_] = image8(img);
    for (const Variant& v : variants(base)) {
      const CheckedImage vi = render_checked(v.scene, st);
      expect_clean(vi, file + " " + v.name + " " + pname(p));
      const Comparison c = compare(ref[p == Precision::double_], image8(vi), tol);
      std::printf("%-16s %-6s %-32s differing %3d (speckles %d, allowed %d of %d edge pixels), max diff %d, max outside %d\n",
                  file.c_str(), pname(p), v.name.c_str(), c.differing, c.speckles, allowed(c), c.edges,
                  c.max_diff, c.max_outside);
      BOOST_TEST_INFO(file << " " << v.name << " " << pname(p));
      BOOST_TEST(c.speckles == 0);
      BOOST_TEST(c.differing <= allowed(c));
      // Same pixels, same rays: the ray tree does not change shape with the transform
      // beyond the flipped edge pixels (a flipped eye hit changes a handful of rays).
      const double ratio = static_cast<double>(vi.stats.total_rays()) / static_cast<double>(
          render_checked(base, st).stats.total_rays());
      BOOST_TEST(std::fabs(ratio - 1.0) < 0.01);
    }
  }
  // Float does not speckle: against double, only edge pixels may differ.
  for (const Variant& v : variants(base)) {
    const CheckedImage f = render_checked(v.scene, small_settings(W, H, Precision::single_));
    const CheckedImage d = render_checked(v.scene, small_settings(W, H, Precision::double_));
    const Comparison c = compare(image8(d), image8(f), tol);
    std::printf("%-16s float vs double %-32s differing %3d (speckles %d, allowed %d of %d edge pixels), max diff %d, max outside %d\n",
                file.c_str(), v.name.c_str(), c.differing, c.speckles, allowed(c), c.edges, c.max_diff, c.max_outside);
    BOOST_TEST_INFO(file << " " << v.name << " float vs double");
    BOOST_TEST(c.speckles == 0);
    BOOST_TEST(c.differing <= allowed(c));
  }
  const Comparison c = compare(ref[1], ref[0], tol);
  std::printf("%-16s float vs double %-32s differing %3d (speckles %d, allowed %d of %d edge pixels), max diff %d, max outside %d\n",
              file.c_str(), "as shipped", c.differing, c.speckles, allowed(c), c.edges, c.max_diff, c.max_outside);
  BOOST_TEST(c.speckles == 0);
  BOOST_TEST(c.differing <= allowed(c));
}

}  // namespace

// Spheres, a cylinder, unit cubes whose faces lie on typical cell planes, two lights,
// mirrors.
BOOST_AUTO_TEST_CASE(boundary_scene_is_scale_and_translation_invariant) { check_scene("boundary.nff"); }

// Refraction and total internal reflection through a glass ball over a checkerboard.
BOOST_AUTO_TEST_CASE(glass_scene_is_scale_and_translation_invariant) { check_scene("glass.nff"); }

// Sphereflake level 3: 820 spheres down to 1/40 of the root, on a floor, 3 lights.
BOOST_AUTO_TEST_CASE(flake_scene_is_scale_and_translation_invariant) { check_scene("flake3.nff"); }

// The comparison can fail: one pixel's worth of damage in a smooth region is a speckle.
BOOST_AUTO_TEST_CASE(comparison_detects_a_single_speckle) {
  const scene::Scene base = load_scene("boundary.nff");
  const CheckedImage img = render_checked(base, small_settings(W, H, Precision::double_));
  const Image8 a = image8(img);
  Image8 b = a;
  int x = -1, y = -1;
  for (int yy = 1; yy < H - 1 && x < 0; ++yy)
    for (int xx = 1; xx < W - 1; ++xx)
      if (!is_edge(a, xx, yy, tol.edge) && a.at(xx, yy, 0) > 40) {  // smooth and lit
        x = xx;
        y = yy;
        break;
      }
  BOOST_REQUIRE(x >= 0);
  b.rgb[3 * (static_cast<std::size_t>(y) * W + x)] -= 30;  // an acne-dark pixel
  const Comparison c = compare(a, b, tol);
  BOOST_TEST(c.differing == 1);
  BOOST_TEST(c.speckles == 1);
}

// The NaN check can fail: a NaN diffuse coefficient poisons every lit hit of that
// material (a NaN light position does not: N.L > 0 is false and the light is skipped).
BOOST_AUTO_TEST_CASE(nan_check_detects_a_poisoned_contribution) {
  scene::Scene s = load_scene("boundary.nff");
  s.materials[0].kd = std::nan("");
  for (Precision p : {Precision::single_, Precision::double_}) {
    const CheckedImage img = render_checked(s, small_settings(16, 16, p));
    BOOST_TEST(img.anomalies.total() > 0u);
  }
}
