#define BOOST_TEST_MODULE rt_cone
#include <boost/test/unit_test.hpp>

#include <cstdio>

#include "rt/bounds.h"
#include "rt/intersect.h"
#include "test_util.h"

// Truncated cones and cylinders without caps (NFF "c"): analytic values, the
// degenerate quadratics (ray parallel to a generator, ray along the axis), and thin
// cylinders far away against a long double reference.

using namespace transray::rt;
using namespace transray::rt::test;

namespace {

template <class R>
constexpr R inf() { return std::numeric_limits<R>::infinity(); }

template <class R>
Cone<R> make_cone(const dvec3& base, double r0, const dvec3& apex, double r1) {
  const dvec3 a = apex - base;
  const double len = glm::length(a);
  return Cone<R>{to<R>(base), to<R>(a / len), R(len), R(r0), R(r1)};
}

// Signed distance-like error of a point from the lateral surface, and its height.
template <class R>
ld surface_error(const Cone<R>& c, const Vld& p, ld* height = nullptr) {
  const Vld a = to_ld(c.axis), f = p - to_ld(c.base);
  const ld h = dot_ld(f, a);
  const ld rho = ld(c.base_radius) + (ld(c.apex_radius) - ld(c.base_radius)) * h / ld(c.length);
  if (height) *height = h;
  return std::fabs(len_ld(f - h * a) - rho);
}

// First root in (0, inf) with 0 <= h <= length, in long double; < 0 if none.
template <class R>
ld ref_cone(const Cone<R>& c, const Ray<R>& ray, bool* grazing, ld band) {
  const Vld a = to_ld(c.axis), o = to_ld(ray.origin), d = to_ld(ray.direction);
  const Vld f = o - to_ld(c.base);
  const ld hf = dot_ld(f, a), hd = dot_ld(d, a);
  const Vld fp = f - hf * a, dp = d - hd * a;
  const ld k = (ld(c.apex_radius) - ld(c.base_radius)) / ld(c.length);
  const ld rf = ld(c.base_radius) + k * hf, rd = k * hd;
  const ld A = dot_ld(dp, dp) - rd * rd, G = rf * rd - dot_ld(fp, dp), C = dot_ld(fp, fp) - rf * rf;
  const ld disc = G * G - A * C;
  *grazing = false;
  // Near-tangent lines (distance from the surface within band) are ambiguous.
  if (std::fabs(disc) <= band * (std::fabs(G) + 1) * len_ld(dp) * 4) *grazing = true;
  if (disc < 0) return -1;
  const ld root = std::sqrt(disc);
  ld best = -1;
  for (const ld t : {(G - root) / A, (G + root) / A}) {
    if (!(t > 0) || !std::isfinite(t)) continue;
    const ld h = hf + t * hd;
    if (std::fabs(h) <= band || std::fabs(h - ld(c.length)) <= band) *grazing = true;
    if (h < 0 || h > ld(c.length)) continue;
    if (best < 0 || t < best) best = t;
  }
  return best;
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(analytic_values, R, reals) {
  R t = -1;
  // Cylinder of radius 1 along +y from y=0 to y=2, at z = -5.
  const Cone<R> cyl{Vec3<R>(0, 0, -5), Vec3<R>(0, 1, 0), R(2), R(1), R(1)};
  BOOST_TEST(intersect(cyl, Ray<R>{Vec3<R>(0, 1, 0), Vec3<R>(0, 0, -1)}, inf<R>(), t));
  BOOST_TEST(t == R(4));
  BOOST_TEST(!intersect(cyl, Ray<R>{Vec3<R>(0, R(2.5), 0), Vec3<R>(0, 0, -1)}, inf<R>(), t));  // above
  BOOST_TEST(!intersect(cyl, Ray<R>{Vec3<R>(0, R(-0.5), 0), Vec3<R>(0, 0, -1)}, inf<R>(), t)); // below
  BOOST_TEST(!intersect(cyl, Ray<R>{Vec3<R>(0, 1, 0), Vec3<R>(0, 0, -1)}, R(4), t));             // t_max
  // From inside: the exit (no caps, so also from inside through the open end).
  BOOST_TEST(intersect(cyl, Ray<R>{Vec3<R>(0, 1, -5), Vec3<R>(0, 0, 2)}, inf<R>(), t));
  BOOST_TEST(t == R(0.5));
  BOOST_TEST(intersect(cyl, Ray<R>{Vec3<R>(0, -1, -5), Vec3<R>(R(0.5), 1, 0)}, inf<R>(), t));
  BOOST_TEST(std::fabs(t - 2) <= 4 * eps<R>());  // enters through the open base, hits (1, 1)
  // Along the axis of a cylinder: parallel to the surface, no hit, no NaN.
  BOOST_TEST(!intersect(cyl, Ray<R>{Vec3<R>(0, -1, -5), Vec3<R>(0, 1, 0)}, inf<R>(), t));
  // Cone: radius 1 at y=0 to 0.5 at y=2: at y = 1 the radius is 0.75.
  const Cone<R> cone{Vec3<R>(0, -1, -4), Vec3<R>(0, 1, 0), R(2), R(1), R(0.5)};
  BOOST_TEST(intersect(cone, Ray<R>{Vec3<R>(0), Vec3<R>(0, 0, -1)}, inf<R>(), t));
  BOOST_TEST(t == R(3.25));
  // Ray parallel to a generator line (A = 0, a single root): cone r 1 -> 0 over [0, 1]
  // along y; from (0, 0, 0.5) along (-1, 1, 0) it meets the surface at t = 0.375.
  const Cone<R> tip{Vec3<R>(0), Vec3<R>(0, 1, 0), R(1), R(1), R(0)};
  BOOST_TEST(intersect(tip, Ray<R>{Vec3<R>(0, 0, R(0.5)), Vec3<R>(-1, 1, 0)}, inf<R>(), t));
  BOOST_TEST(std::fabs(t - R(0.375)) <= 4 * eps<R>());
  // Along the axis of the cone: it hits nothing inside (radius > 0), from below it
  // passes through the open base and reaches the pointed tip only at h = 1.
  BOOST_TEST(intersect(tip, Ray<R>{Vec3<R>(0, -1, 0), Vec3<R>(0, 1, 0)}, inf<R>(), t));
  BOOST_TEST(t == R(2));
  // Normals: radial for the cylinder; tilted by the slope for the cone.
  const Vec3<R> nc = cone_normal(cyl, Vec3<R>(0, 1, -4));
  BOOST_TEST(nc.x == R(0));
  BOOST_TEST(nc.y == R(0));
  BOOST_TEST(nc.z == R(1));
  const Vec3<R> nk = cone_normal(tip, Vec3<R>(R(0.5), R(0.5), 0));  // slope -1: (1, 1, 0)/sqrt2
  BOOST_TEST(std::fabs(nk.x - std::sqrt(R(0.5))) <= 4 * eps<R>());
  BOOST_TEST(std::fabs(nk.y - std::sqrt(R(0.5))) <= 4 * eps<R>());
  const Vec3<R> nt = cone_normal(tip, Vec3<R>(0, 1, 0));  // on the axis: finite
  BOOST_TEST(finite3(nt));
  // Bounds: the cylinder's box is [-1,1] x [0,2] x [-6,-4] (widened by an ULP or so).
  const Bounds3<R> b = bounds_of(cyl);
  BOOST_TEST((b.lo.x <= -1 && b.lo.x > R(-1.001) && b.hi.y >= 2 && b.lo.z <= -6 && b.hi.z >= -4));
}

// Random cones and cylinders (unequal radii, any orientation), random rays: the hit
// agrees with a long double reference, lies on the surface and within the height range;
// bounds contain every hit.  Then thin cylinders far away (the sphere's hard case).
BOOST_AUTO_TEST_CASE_TEMPLATE(random_and_far_cones, R, reals) {
  Rng rng(31);
  for (const double D : {0.0, 1e4, 1e5}) {
    int hits = 0, disagree = 0;
    ld worst = 0;
    for (int i = 0; i < 20000; ++i) {
      const dvec3 centre = D * glm::normalize(dvec3(0.6, -0.3, -0.7)) + rng.unit();
      const dvec3 ax = rng.unit();
      const double len = rng.uniform(0.5, 3);
      const double r0 = rng.uniform(0.1, 1), r1 = i % 3 == 0 ? r0 : rng.uniform(0, 1);
      const Cone<R> c = make_cone<R>(centre - 0.5 * len * ax, r0, centre + 0.5 * len * ax, r1);
      const dvec3 o = rng.uniform(0, 1) * rng.unit() + (i % 2 ? dvec3(0) : centre + 5.0 * rng.unit());
      const dvec3 target = centre + rng.uniform(-1.5, 1.5) * rng.unit();
      const Ray<R> ray{to<R>(o), to<R>(target - o)};
      const ld M = D + 8, band = 64 * eps<R>() * M;
      bool grazing = false;
      const ld tr = ref_cone(c, ray, &grazing, band);
      R t = -1;
      const bool hit = intersect(c, ray, inf<R>(), t);
      if (!grazing && hit != (tr > 0)) ++disagree;
      if (!hit) continue;
      ++hits;
      BOOST_REQUIRE(std::isfinite(t));
      const Vld p = to_ld(ray.origin) + ld(t) * to_ld(ray.direction);
      ld h = 0;
      worst = std::max(worst, surface_error(c, p, &h));
      BOOST_TEST((h >= -band && h <= ld(c.length) + band));
      const Bounds3<R> b = bounds_of(c);
      for (int k = 0; k < 3; ++k)
        BOOST_TEST((p[k] >= ld(comp(b.lo, k)) - band && p[k] <= ld(comp(b.hi, k)) + band));
      const Vec3<R> n = cone_normal(c, Vec3<R>(R(p.x), R(p.y), R(p.z)));
      BOOST_TEST(finite3(n));
    }
    std::printf("%s cones at D=%g: %d hits, %d disagreements, worst surface error %.3g eps*M\n",
                real_name<R>(), D, hits, disagree, double(worst / (eps<R>() * (D + 8))));
    BOOST_TEST(hits > 3000);
    BOOST_TEST(disagree == 0);
    BOOST_TEST(worst <= 8 * eps<R>() * (D + 8));  // was 341 eps*M before the origin shift
  }
}
