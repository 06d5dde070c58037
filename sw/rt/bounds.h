#pragma once
// Axis-aligned boxes and the conservative slab test used by the grid and the regions.
#include <cmath>
#include <limits>

#include "rt/ray.h"
#include "rt/shapes.h"

namespace transray::rt {

template <class R>
struct Bounds3 {
  Vec3<R> lo, hi;
};

// pbrt's gamma(n) = n eps / (1 - n eps), eps = half an ULP of 1 (unit roundoff): bounds
// the relative error of n successive roundings.
// Evaluated in the plain floating type of R (numeric_limits<R>::epsilon()'s type), so it
// is a compile-time constant even for the op-counting real type.
template <class R>
constexpr auto gamma_bound(int n) {
  using E = decltype(std::numeric_limits<R>::epsilon());
  const E eps = std::numeric_limits<R>::epsilon() * E(0.5);
  return (E(n) * eps) / (E(1) - E(n) * eps);
}

// The factor t_far is enlarged by in the slab test: 1 + 2 gamma(3).
template <class R>
constexpr auto slab_grow() {
  using E = decltype(std::numeric_limits<R>::epsilon());
  return E(1) + E(2) * gamma_bound<R>(3);
}

// Conservative: a ray grazing a face or edge is never culled (t_far is enlarged by
// the rounding-error bound of the slab computation, pbrt's 1 + 2*gamma(3)).
// On success [t_near, t_far] overlaps [0, t_max]; t_near may be clamped to 0.
// A zero direction component is handled explicitly (the ray is inside that slab or
// misses), so no 0 * inf = NaN ever arises; -0 counts as 0.
template <class R>
inline bool intersect_bounds(const Bounds3<R>& b, const Ray<R>& ray, R t_max, R& t_near,
                             R& t_far) {
  constexpr auto grow_c = slab_grow<R>();
  const R grow = R(grow_c);
  R t0 = R(0), t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    const R o = comp(ray.origin, i), d = comp(ray.direction, i);
    const R lo = comp(b.lo, i), hi = comp(b.hi, i);
    if (d == R(0)) {
      if (o < lo || o > hi) return false;  // parallel to the slab and outside it
      continue;
    }
    const R inv = R(1) / d;
    R tn = (lo - o) * inv;
    R tf = (hi - o) * inv;
    if (tn > tf) {
      const R tmp = tn;
      tn = tf;
      tf = tmp;
    }
    tf = tf * grow;
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  t_near = t0;
  t_far = t1;
  return true;
}

// Boxes are rounded outward by one ULP on each side: the centre +- radius of a sphere
// and the cone's circle extents are rounded values, and the triangle test decides on
// sheared (rounded) vertices, so a box that is exactly tight could miss a hit the
// kernel reports.  (A triangle's own vertices are exact box corners; the ULP is slack
// for the shear.)
namespace detail {
template <class R>
inline R down(R x) { return std::nextafter(x, -std::numeric_limits<R>::infinity()); }
template <class R>
inline R up(R x) { return std::nextafter(x, std::numeric_limits<R>::infinity()); }
template <class R>
inline Bounds3<R> widen(const Vec3<R>& lo, const Vec3<R>& hi) {
  return {Vec3<R>(down(lo.x), down(lo.y), down(lo.z)), Vec3<R>(up(hi.x), up(hi.y), up(hi.z))};
}
}  // namespace detail

template <class R>
inline Bounds3<R> bounds_of(const Sphere<R>& s) {
  const Vec3<R> r(s.radius, s.radius, s.radius);
  return detail::widen<R>(s.centre - r, s.centre + r);
}

template <class R>
inline Bounds3<R> bounds_of(const Triangle<R>& t) {
  using glm::max;
  using glm::min;
  return detail::widen<R>(min(min(t.p0, t.p1), t.p2), max(max(t.p0, t.p1), t.p2));
}

// Each end circle (centre e, radius r, normal a) spans e_i +- r sqrt(1 - a_i^2) along
// axis i; the box of the lateral surface is the box of the two circles.
template <class R>
inline Bounds3<R> bounds_of(const Cone<R>& c) {
  using std::sqrt;
  const Vec3<R> apex = c.base + c.length * c.axis;
  Vec3<R> ext;
  for (int i = 0; i < 3; ++i) {
    const R ai = comp(c.axis, i);
    const R s = R(1) - ai * ai;
    (&ext.x)[i] = s > R(0) ? sqrt(s) : R(0);
  }
  // Slack for the rounding of sqrt and of the unit axis: one part in 2^-20 of each radius.
  const R slack = R(1) + R(1) / R(1 << 20);
  const Vec3<R> eb = ext * (c.base_radius * slack), ea = ext * (c.apex_radius * slack);
  using glm::max;
  using glm::min;
  return detail::widen<R>(min(c.base - eb, apex - ea), max(c.base + eb, apex + ea));
}

template <class R>
inline Bounds3<R> merge(const Bounds3<R>& a, const Bounds3<R>& b) {
  return {glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)};
}

}  // namespace transray::rt
