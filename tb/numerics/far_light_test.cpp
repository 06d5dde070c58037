#define BOOST_TEST_MODULE numerics_far_light
#include <boost/test/unit_test.hpp>

// Float must not speckle when the lights are far away.  The SPD scenes put their lights
// ~100 units from a scene of size ~1 (mount: glass balls of radius 0.17 under a light at
// (-100, -100, 100)).
//
// Found by the accuracy study and fixed in render::preprocess: the ray-origin offset
// (rt::spawn_scale_for_extent) used to be scaled to the largest |coordinate| of the grid
// box AND THE LIGHTS; it is now the primitives' box only.  Before the fix:  A light 100 units away makes the
// extent 128, so every hit point with |p| < 128/32 = 4 (the whole visible scene) is
// moved off its surface by the fixed offset 128/65536 = 1/512 ~ 0.002 instead of a few
// ULPs: 1.1 % of a mount glass ball's radius.  Refracted rays then start 0.002 inside
// or outside the balls, float shows total internal reflection where double has none,
// and edge-free pixels change (speckles).  Double is not affected (its fixed offset is
// 2^-45 times the extent).  Hit points never lie at a light, so lights should not count
// in that extent.  Reproducer: the same scene with its lights moved 100x further away
// (flake3), and mount-s3 as shipped, at 64x64, float vs double:
//   flake3 lights x1    16 differing pixels,  0 speckles
//   flake3 lights x100 370 differing pixels, 30 speckles
//   mount-s3           66 differing pixels,  8 speckles, 10 TIR in float, 0 in double
//   mount-s3 lights x0.03  1 differing pixel, 0 speckles
#include <cstdio>

#include "numerics_util.h"

using namespace transray;
using namespace transray::tb::numerics;
using render::Precision;

namespace {

constexpr int N = 64;

// Float against double of the same scene: the rule of numerics_scale_test.
int check_float_vs_double(const scene::Scene& s, const char* what) {
  const CheckedImage f = render_checked(s, small_settings(N, N, Precision::single_));
  const CheckedImage d = render_checked(s, small_settings(N, N, Precision::double_));
  const Comparison c = compare(image8(d), image8(f));
  const int allowed = std::max(2, c.edges / 50);
  std::printf("%-22s float vs double: differing %d (speckles %d, allowed %d of %d edge pixels), "
              "TIR float %llu double %llu\n",
              what, c.differing, c.speckles, allowed, c.edges,
              static_cast<unsigned long long>(f.stats.total_internal_reflections),
              static_cast<unsigned long long>(d.stats.total_internal_reflections));
  BOOST_TEST_INFO(what);
  BOOST_TEST(f.anomalies.total() + d.anomalies.total() == 0u);
  return c.speckles + std::max(0, c.differing - allowed);
}

}  // namespace

// The control: the same scenes with their lights near pass today.
BOOST_AUTO_TEST_CASE(near_lights_float_does_not_speckle) {
  BOOST_TEST(check_float_vs_double(load_scene("flake3.nff"), "flake3") == 0);
  scene::Scene m = scene::read_nff_file(tb::spd_dir() + "/mount-s3.nff");
  for (auto& l : m.lights) l.position *= 0.03;
  BOOST_TEST(check_float_vs_double(m, "mount-s3 lights x0.03") == 0);
}

// KNOWN FAILURE, see the file comment: 2 failing assertions expected until the fix.
BOOST_AUTO_TEST_CASE(far_lights_float_does_not_speckle) {
  scene::Scene f = load_scene("flake3.nff");
  for (auto& l : f.lights) l.position *= 100.0;
  BOOST_TEST(check_float_vs_double(f, "flake3 lights x100") == 0);
  BOOST_TEST(check_float_vs_double(scene::read_nff_file(tb::spd_dir() + "/mount-s3.nff"), "mount-s3") == 0);
}
