#define BOOST_TEST_MODULE rt_sphere
#include <boost/test/unit_test.hpp>

#include <cstdio>

#include "rt/intersect.h"
#include "test_util.h"

// Ray/sphere: analytic values, and the hard cases of RTG ch. 7 against a long double
// reference evaluated on the same (rounded) inputs.  Error measures are chosen to be
// well conditioned: the distance of the returned hit point from the sphere (not the
// error in t, which is unbounded for tangent rays whatever the algorithm), in units of
// eps * M, where M is the magnitude of the coordinates involved.

using namespace transray::rt;
using namespace transray::rt::test;

namespace {

struct RefRoots {
  bool real = false;
  ld t0 = 0, t1 = 0;  // t0 <= t1
  ld dist = 0;        // distance from the centre to the ray line
};

RefRoots ref_sphere(const Vld& c, ld r, const Vld& o, const Vld& d) {
  RefRoots out;
  const Vld L = c - o;
  const ld a = dot_ld(d, d), B = dot_ld(L, d);
  const Vld l = L - (B / a) * d;
  out.dist = len_ld(l);
  const ld disc = r * r - dot_ld(l, l);
  if (disc < 0) return out;
  const ld root = std::sqrt(a * disc);
  const ld q = B >= 0 ? B + root : B - root;
  const ld cc = dot_ld(L, L) - r * r;
  out.real = true;
  ld x = q / a, y = q != 0 ? cc / q : x;
  if (y < x) std::swap(x, y);
  out.t0 = x;
  out.t1 = y;
  return out;
}

// |o + t d - c| - r in long double.
template <class R>
ld surface_error(const Sphere<R>& s, const Ray<R>& ray, R t) {
  const Vld p = to_ld(ray.origin) + ld(t) * to_ld(ray.direction);
  return std::fabs(len_ld(p - to_ld(s.centre)) - ld(s.radius));
}

// The textbook formula (b^2 - 4ac, unstable root), only to show the tests can fail.
template <class R>
bool naive_sphere(const Sphere<R>& s, const Ray<R>& ray, R t_max, R& t) {
  const Vec3<R> f = ray.origin - s.centre;
  const R a = dot3(ray.direction, ray.direction), b = R(2) * dot3(f, ray.direction);
  const R c = dot3(f, f) - s.radius * s.radius;
  const R disc = b * b - R(4) * a * c;
  if (disc < 0) return false;
  const R sq = std::sqrt(disc);
  R t0 = (-b - sq) / (R(2) * a), t1 = (-b + sq) / (R(2) * a);
  if (t0 > 0 && t0 < t_max) { t = t0; return true; }
  if (t1 > 0 && t1 < t_max) { t = t1; return true; }
  return false;
}

template <class R>
constexpr R inf() { return std::numeric_limits<R>::infinity(); }

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(analytic_values, R, reals) {
  const Sphere<R> s{Vec3<R>(1, 2, -10), R(2)};
  R t = -1;
  // Through the centre, unit and non-unit direction: t scales with 1/|d|.
  const Vec3<R> c = s.centre;
  const R dist = std::sqrt(R(105));
  BOOST_TEST(intersect(s, Ray<R>{Vec3<R>(0), c / dist}, inf<R>(), t));
  BOOST_TEST(std::fabs(t - (dist - 2)) <= 4 * eps<R>() * dist);
  BOOST_TEST(intersect(s, Ray<R>{Vec3<R>(0), c}, inf<R>(), t));
  BOOST_TEST(std::fabs(t - (dist - 2) / dist) <= 4 * eps<R>());
  // Same through a PreparedRay: bit-identical.
  R t2 = -1;
  BOOST_TEST(intersect(s, prepare_ray(Ray<R>{Vec3<R>(0), c}), inf<R>(), t2));
  BOOST_TEST(t2 == t);
  // t_max cuts the hit; a sphere behind the origin is not hit.
  BOOST_TEST(!intersect(s, Ray<R>{Vec3<R>(0), c}, R(0.5), t));
  BOOST_TEST(!intersect(s, Ray<R>{Vec3<R>(0), -c}, inf<R>(), t));
  // From the centre: exit at r / |d|.
  BOOST_TEST(intersect(s, Ray<R>{c, Vec3<R>(0, 0, 4)}, inf<R>(), t));
  BOOST_TEST(t == R(0.5));
  // Exactly tangent: |l| = r exactly, a single root at t = 5.
  const Sphere<R> st{Vec3<R>(0, 1, -5), R(1)};
  BOOST_TEST(intersect(st, Ray<R>{Vec3<R>(0), Vec3<R>(0, 0, -1)}, inf<R>(), t));
  BOOST_TEST(t == R(5));
  // Just outside the tangent: miss.
  BOOST_TEST(!intersect(st, Ray<R>{Vec3<R>(0, R(-0.001), 0), Vec3<R>(0, 0, -1)}, inf<R>(), t));
  // Normal is unit and outward.
  const Vec3<R> n = sphere_normal(s, Vec3<R>(1, 2, -8));
  BOOST_TEST(n.x == R(0));
  BOOST_TEST(n.y == R(0));
  BOOST_TEST(n.z == R(1));
}

// A unit sphere 1e4..1e6 from the ray origin: classification agrees with the
// reference outside a silhouette band of width 32 eps D, and hit points lie on the
// sphere to within 8 eps D (a few ULPs of the coordinates; the naive formula is off by
// ~eps D^2).
BOOST_AUTO_TEST_CASE_TEMPLATE(small_sphere_far_away, R, reals) {
  Rng rng(11);
  const dvec3 u = glm::normalize(dvec3(0.3, -0.5, -0.8));
  const dvec3 e1 = glm::normalize(glm::cross(u, dvec3(0, 1, 0)));
  const dvec3 e2 = glm::cross(e1, u);
  bool naive_failed = false;
  for (const double D : {1e4, 1e5, 1e6}) {
    const Sphere<R> s{to<R>(D * u), R(1)};
    const ld band = 32 * eps<R>() * D, tol = 8 * eps<R>() * D;
    ld worst = 0;
    int hits = 0, mismatches = 0;
    for (int i = 0; i < 20000; ++i) {
      const dvec3 o = i % 2 ? dvec3(0) : dvec3(0.25, -0.5, 0.125);
      const dvec3 target = D * u + rng.uniform(-1.3, 1.3) * e1 + rng.uniform(-1.3, 1.3) * e2;
      const Ray<R> ray{to<R>(o), to<R>(target - o)};
      const RefRoots ref = ref_sphere(to_ld(s.centre), ld(s.radius), to_ld(ray.origin),
                                      to_ld(ray.direction));
      R t = -1;
      const bool hit = intersect(s, ray, inf<R>(), t);
      if (std::fabs(ref.dist - 1) > band && hit != ref.real) ++mismatches;
      if (hit) {
        ++hits;
        BOOST_REQUIRE(std::isfinite(t));
        worst = std::max(worst, surface_error(s, ray, t));
        // Nearest root: the entry point, not the exit.
        const ld sep = (ref.t1 - ref.t0) * len_ld(to_ld(ray.direction));
        if (sep > 4 * std::sqrt(tol)) BOOST_TEST(std::fabs(t - ref.t0) < std::fabs(t - ref.t1));
      }
      R tn = -1;
      if (naive_sphere(s, ray, inf<R>(), tn) && surface_error(s, ray, tn) > tol) naive_failed = true;
    }
    std::printf("%s D=%g: %d hits, worst surface error %.3g eps*D, %d mismatches\n",
                real_name<R>(), D, hits, double(worst / (eps<R>() * D)), mismatches);
    BOOST_TEST(hits > 5000);
    BOOST_TEST(mismatches == 0);
    BOOST_TEST(worst <= tol);
  }
  BOOST_TEST(naive_failed);  // the same checks catch the textbook formula
}

// Rays starting on the surface of spheres of radius 1..1e5 (origin = rounded surface
// point).  Such an origin has a root "at" the origin whose position along the normal is
// within rounding (tol) of the surface; the kernel may report it (rt/spawn.h moves
// spawned origins off the surface so it never arises there) or not.  Any other root
// returned must be the far end of the chord, with its point on the sphere.  Rays
// starting inside: always the exit point, accurately.
BOOST_AUTO_TEST_CASE_TEMPLATE(rays_on_and_inside_large_spheres, R, reals) {
  Rng rng(12);
  for (const double r : {1.0, 1e3, 1e5}) {
    const Sphere<R> s{to<R>(dvec3(0.37, -0.21, 0.11) * r), R(r)};
    const ld M = 2 * r, tol = 16 * eps<R>() * M;
    ld worst_on = 0, worst_in = 0;
    int far_hits = 0;
    for (int i = 0; i < 20000; ++i) {
      const dvec3 u = rng.unit();
      const bool inside = i % 2;
      const double depth = inside ? rng.uniform(0, 0.9999) : 1.0;
      const Ray<R> ray{to<R>(dvec3(s.centre) + depth * r * u), to<R>(rng.unit() * rng.uniform(0.5, 2))};
      const RefRoots ref = ref_sphere(to_ld(s.centre), ld(s.radius), to_ld(ray.origin),
                                      to_ld(ray.direction));
      const ld dl = len_ld(to_ld(ray.direction));
      R t = -1;
      const bool hit = intersect(s, ray, inf<R>(), t);
      if (hit) BOOST_REQUIRE(std::isfinite(t));
      if (inside) {
        BOOST_REQUIRE(hit);
        BOOST_REQUIRE(ref.real);
        worst_in = std::max(worst_in, std::fabs(ld(t) - ref.t1) * dl);
        continue;
      }
      // |cos| of the angle between the ray and the normal at the origin.
      const Vld n = (to_ld(ray.origin) - to_ld(s.centre)) / ld(r);
      const ld cs = std::fabs(dot_ld(n, to_ld(ray.direction))) / dl;
      const auto near_origin = [&](ld tt) { return std::fabs(tt) * dl * cs <= tol; };
      if (!hit) {
        // Only the root at the origin may be dropped.
        if (ref.real && ref.t1 > 0) BOOST_TEST(near_origin(ref.t1));
        continue;
      }
      if (near_origin(ld(t))) continue;  // the root at the origin
      ++far_hits;
      const ld far = std::fabs(ref.t0) > std::fabs(ref.t1) ? ref.t0 : ref.t1;
      BOOST_TEST(surface_error(s, ray, t) <= tol);
      worst_on = std::max(worst_on, std::fabs(ld(t) - far) * dl * cs);
    }
    std::printf("%s r=%g: inside exit error %.3g eps*M, on-surface chord end error x cos %.3g eps*M (%d)\n",
                real_name<R>(), r, double(worst_in / (eps<R>() * M)),
                double(worst_on / (eps<R>() * M)), far_hits);
    BOOST_TEST(worst_in <= tol);
    BOOST_TEST(worst_on <= tol);
    BOOST_TEST(far_hits > 1000);
  }
}

// Tangent rays to spheres at distance 1..1e5 (radius 1): a tangent ray may hit or miss
// (the tangent point is within rounding), but a hit lies on the sphere and near the
// tangent point, and rays nudged clearly inside / outside the silhouette hit / miss.
BOOST_AUTO_TEST_CASE_TEMPLATE(tangent_rays, R, reals) {
  Rng rng(13);
  for (const double D : {1.0 + 1e-3, 10.0, 1e3, 1e5}) {
    const dvec3 cd = D * rng.unit();
    const Sphere<R> s{to<R>(cd), R(1)};
    const ld tol = 16 * eps<R>() * (D + 1);
    const ld margin = std::max<ld>(1e-3, 64 * eps<R>() * D);
    int tangent_hits = 0;
    for (int i = 0; i < 5000; ++i) {
      const Vld c = to_ld(s.centre);
      const ld Lc = len_ld(c);
      const Vld ul = c / Lc;
      Vld w = to_ld(Vec3<double>(rng.unit()));
      w = w - dot_ld(w, ul) * ul;
      w = w / len_ld(w);
      for (const ld target : {ld(1), 1 - margin, 1 + margin}) {  // line distance / r
        const ld sn = target / Lc, cs = std::sqrt(1 - sn * sn);
        const Vld dl = ul * cs + w * sn;
        const Ray<R> ray{Vec3<R>(0), Vec3<R>(R(dl.x), R(dl.y), R(dl.z))};
        R t = -1;
        const bool hit = intersect(s, ray, inf<R>(), t);
        if (hit) {
          BOOST_REQUIRE(std::isfinite(t));
          BOOST_TEST(surface_error(s, ray, t) <= tol);
        }
        if (target == 1) {
          tangent_hits += hit;
          // Near the tangent point: t is ill-conditioned there (error ~ sqrt(eps D)).
          if (hit) BOOST_TEST(std::fabs(ld(t) - Lc * cs) <= std::sqrt(64 * eps<R>() * D) + tol);
        } else {
          BOOST_TEST(hit == (target < 1));
        }
      }
    }
    std::printf("%s D=%g: %d of 5000 exact tangents reported as hits\n", real_name<R>(), D,
                tangent_hits);
  }
}
