#define BOOST_TEST_MODULE rt_bounds
#include <boost/test/unit_test.hpp>

#include <cstdio>

#include "rt/bounds.h"
#include "rt/intersect.h"
#include "test_util.h"

// Conservative slab test: grazing rays on faces and edges are never culled, zero
// direction components give no NaN, and the bounds of each shape contain it.

using namespace transray::rt;
using namespace transray::rt::test;

namespace {

template <class R>
constexpr R inf() { return std::numeric_limits<R>::infinity(); }

// Does the ray (read exactly, in long double) touch the closed box within [0, t_max]?
// Long double has 11 (double) or 40 (float) more bits than R: its own rounding is far
// below the margin the R test adds, and only cases it calls hits are checked.
template <class R>
bool ref_touches(const Bounds3<R>& b, const Ray<R>& ray, ld t_max) {
  ld t0 = 0, t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    const ld o = comp(ray.origin, i), d = comp(ray.direction, i);
    const ld lo = comp(b.lo, i), hi = comp(b.hi, i);
    if (d == 0) {
      if (o < lo || o > hi) return false;
      continue;
    }
    ld tn = (lo - o) / d, tf = (hi - o) / d;
    if (tn > tf) std::swap(tn, tf);
    t0 = std::max(t0, tn);
    t1 = std::min(t1, tf);
    if (t0 > t1) return false;
  }
  return true;
}

// The slab test without the 1 + 2 gamma(3) margin (only to show what it would cull).
template <class R>
bool naive_slab(const Bounds3<R>& b, const Ray<R>& ray, R t_max) {
  R t0 = 0, t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    const R inv = R(1) / comp(ray.direction, i);
    R tn = (comp(b.lo, i) - comp(ray.origin, i)) * inv, tf = (comp(b.hi, i) - comp(ray.origin, i)) * inv;
    if (tn > tf) std::swap(tn, tf);
    t0 = tn > t0 ? tn : t0;
    t1 = tf < t1 ? tf : t1;
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(analytic_values, R, reals) {
  const Bounds3<R> b{Vec3<R>(1, 2, 3), Vec3<R>(2, 4, 7)};
  R tn = -1, tf = -1;
  BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(0, 3, 5), Vec3<R>(1, 0, 0)}, inf<R>(), tn, tf));
  BOOST_TEST(tn == R(1));
  BOOST_TEST((tf >= R(2) && tf <= R(2) * slab_grow<R>()));
  // Negative direction, non-unit.
  BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(R(1.5), 3, 10), Vec3<R>(0, 0, -2)}, inf<R>(), tn, tf));
  BOOST_TEST(tn == R(1.5));
  // Origin inside: t_near clamps to 0.
  BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(R(1.5), 3, 5), Vec3<R>(1, 1, 1)}, inf<R>(), tn, tf));
  BOOST_TEST(tn == R(0));
  // Box behind, box beyond t_max, ray passing beside.
  BOOST_TEST(!intersect_bounds(b, Ray<R>{Vec3<R>(3, 3, 5), Vec3<R>(1, 0, 0)}, inf<R>(), tn, tf));
  BOOST_TEST(!intersect_bounds(b, Ray<R>{Vec3<R>(0, 3, 5), Vec3<R>(1, 0, 0)}, R(0.5), tn, tf));
  BOOST_TEST(!intersect_bounds(b, Ray<R>{Vec3<R>(0, -1, 5), Vec3<R>(1, 1, 0)}, inf<R>(), tn, tf));
  // Through the corner edge (2, 2, z) exactly: touching counts as a hit.
  BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(0, 0, 5), Vec3<R>(1, 1, 0)}, inf<R>(), tn, tf));
}

// Zero direction components (including -0): a ray in the plane of a face is inside
// that slab; one just outside it misses; t_near/t_far are always finite.
BOOST_AUTO_TEST_CASE_TEMPLATE(zero_direction_components, R, reals) {
  const Bounds3<R> b{Vec3<R>(0), Vec3<R>(1)};
  R tn = -1, tf = -1;
  for (const R z : {R(0), -R(0)}) {
    // In the face x = 0, along y; also along the edge x = 0, z = 1.
    BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(0, -1, R(0.5)), Vec3<R>(z, 1, z)}, inf<R>(), tn, tf));
    BOOST_TEST((std::isfinite(tn) && std::isfinite(tf)));
    BOOST_TEST(tn == R(1));
    BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(0, -1, 1), Vec3<R>(z, 1, z)}, inf<R>(), tn, tf));
    BOOST_TEST((std::isfinite(tn) && std::isfinite(tf)));
    // One ULP outside the face: a miss (it is parallel and truly outside).
    const R out = std::nextafter(R(0), R(-1));
    BOOST_TEST(!intersect_bounds(b, Ray<R>{Vec3<R>(out, -1, R(0.5)), Vec3<R>(z, 1, z)}, inf<R>(), tn, tf));
    // Axis-parallel ray from inside, zero in two components.
    BOOST_TEST(intersect_bounds(b, Ray<R>{Vec3<R>(R(0.49), R(0.49), -1), Vec3<R>(z, z, 2)}, inf<R>(), tn, tf));
    BOOST_TEST(tn == R(0.5));
    BOOST_TEST((tf >= R(1) && std::isfinite(tf)));
  }
}

// Rays aimed at random points on the faces and edges of boxes of every scale and
// position (the origin is computed back from the point, so the ray passes within
// rounding of it): whenever the exact test on the rounded ray touches the box, the
// conservative test must pass it.  The naive test's culls are counted to show the case
// is real.
BOOST_AUTO_TEST_CASE_TEMPLATE(grazing_rays_are_never_culled, R, reals) {
  Rng rng(41);
  long touching = 0, culled = 0, naive_culled = 0;
  for (const double scale : {1e-3, 1.0, 1e4}) {
    for (const double shift : {0.0, 1e5}) {
      const dvec3 lo = dvec3(shift) + scale * dvec3(-0.3, 0.1, -2), hi = lo + scale * dvec3(1, 2.5, 0.7);
      const Bounds3<R> b{to<R>(lo), to<R>(hi)};
      const dvec3 blo = dvec3(b.lo), bhi = dvec3(b.hi);
      for (int i = 0; i < 20000; ++i) {
        // A point on a face (i % 3 == 0), an edge (1) or a corner (2) of the R box.
        dvec3 p;
        for (int k = 0; k < 3; ++k) p[k] = blo[k] + rng.uniform() * (bhi[k] - blo[k]);
        const int fixed = i % 3 + 1;
        for (int j = 0; j < fixed; ++j) {
          const int k = (i / 3 + j) % 3;
          p[k] = rng.uniform() < 0.5 ? blo[k] : bhi[k];
        }
        // Grazing: direction nearly in the face plane.
        dvec3 d = rng.unit();
        if (i % 2) d[(i / 3) % 3] *= 1e-4;
        const dvec3 o = p - rng.uniform(0.5, 3) * scale * d;
        const Ray<R> ray{to<R>(o), to<R>(d)};
        if (!ref_touches(b, ray, ld(inf<R>()))) continue;
        ++touching;
        R tn = -1, tf = -1;
        const bool hit = intersect_bounds(b, ray, inf<R>(), tn, tf);
        culled += !hit;
        if (hit) BOOST_REQUIRE((std::isfinite(tn) && std::isfinite(tf) && tn <= tf));
        naive_culled += !naive_slab(b, ray, inf<R>());
      }
    }
  }
  std::printf("%s: %ld rays touching a face/edge/corner, %ld culled (naive slab test: %ld)\n",
              real_name<R>(), touching, culled, naive_culled);
  BOOST_TEST(touching > 30000);
  BOOST_TEST(culled == 0);
  BOOST_TEST(naive_culled > 0);  // the margin matters on exactly these rays
}

// Bounds of each shape contain the shape (sampled surface points, in long double).
BOOST_AUTO_TEST_CASE_TEMPLATE(bounds_of_contain_the_shapes, R, reals) {
  Rng rng(42);
  for (int i = 0; i < 2000; ++i) {
    const double s = std::pow(10.0, rng.uniform(-3, 4));
    const dvec3 c = s * 10.0 * rng.unit();
    auto inside = [](const Bounds3<R>& b, const Vld& p) {
      for (int k = 0; k < 3; ++k)
        if (p[k] < ld(comp(b.lo, k)) || p[k] > ld(comp(b.hi, k))) return false;
      return true;
    };
    const Sphere<R> sp{to<R>(c), R(s)};
    const Bounds3<R> bs = bounds_of(sp);
    // Extreme points along the axes are the hardest.
    for (int k = 0; k < 3; ++k)
      for (const ld sg : {ld(-1), ld(1)}) {
        Vld p = to_ld(sp.centre);
        p[k] += sg * ld(sp.radius);
        BOOST_TEST(inside(bs, p));
      }
    const dvec3 ax = rng.unit();
    const Cone<R> cn{to<R>(c), to<R>(ax), R(s * rng.uniform(0.1, 3)), R(s * rng.uniform(0, 1)),
                     R(s * rng.uniform(0, 1))};
    const Bounds3<R> bc = bounds_of(cn);
    const Vld a = to_ld(cn.axis);
    Vld e1 = glm::abs(a.x) < 0.5 ? Vld(0, a.z, -a.y) : Vld(a.y, -a.x, 0);
    e1 = e1 / len_ld(e1);
    const Vld e2 = Vld(a.y * e1.z - a.z * e1.y, a.z * e1.x - a.x * e1.z, a.x * e1.y - a.y * e1.x);
    for (int j = 0; j < 16; ++j) {
      const ld phi = ld(j) * 0.39269908169872415481L, h = (j % 2) ? ld(cn.length) : 0;
      const ld r = (j % 2) ? ld(cn.apex_radius) : ld(cn.base_radius);
      const Vld p = to_ld(cn.base) + h * a + r * (std::cos(phi) * e1 + std::sin(phi) * e2);
      BOOST_TEST(inside(bc, p));
    }
  }
}
