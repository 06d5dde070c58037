#pragma once
// Where secondary rays start.  A hit point is moved off the surface along the geometric
// normal by a few ULPs of its own coordinates (Wächter and Binder, Ray Tracing Gems
// ch. 6), with a fixed offset near zero where ULPs vanish: correct at every scale,
// with no scene-dependent epsilon.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "rt/vec.h"

namespace transray::rt {

// Constants of the offset (docs/numerics.md, "Ray origin offset").
//   int_scale: ULPs moved per unit of normal component.  256 ULPs is Wächter & Binder's
//     value; it is a count of ULPs, i.e. a RELATIVE offset (256 * 2^-23 ~ 3e-5 for
//     float, 256 * 2^-52 ~ 6e-14 for double), so it is the same for both types: the
//     hit-point error it has to cover is also a few ULPs of the coordinates.
//   origin: below this |coordinate| the ULPs of the coordinate are much smaller than
//     the error of a hit point computed from coordinates of size ~1, so a fixed offset
//     is used instead (W&B: 1/32).  Same for both types.
//   fixed: that fixed offset, fixed * n.  W&B: 1/65536 for float, which is 16x the ULP
//     offset at |p| = origin (256 * ulp(1/32) = 2^-20).  For double the same ratio to the
//     double ULP offset gives 16 * 256 * 2^-5 * 2^-52 = 2^-45.
// These assume a scene of size ~1 around the origin; SpawnScale lets the renderer scale
// `origin` and `fixed` to the extent of its rendering space, so scaling the scene by
// 1e-3 or 1e4 changes nothing relative to the scene (the ULP part is scale-free).
template <class R>
struct SpawnScale {
  R origin;
  R fixed;
};

template <class R>
constexpr int spawn_int_scale = 256;

template <class R>
constexpr SpawnScale<R> default_spawn_scale() {
  if constexpr (sizeof(R) == sizeof(float))
    return {R(1.0 / 32.0), R(1.0 / 65536.0)};
  else
    return {R(1.0 / 32.0), R(1.0 / 35184372088832.0)};  // 2^-45
}

// For a rendering space whose coordinates (scene, camera and lights) are bounded by
// `extent` in absolute value: the default constants scaled by extent rounded up to a
// power of two (so extent 1 gives exactly Wächter & Binder's constants).
template <class R>
inline SpawnScale<R> spawn_scale_for_extent(R extent) {
  const SpawnScale<R> d = default_spawn_scale<R>();
  if (!(extent > R(0)) || !std::isfinite(extent)) return d;
  int e = 0;
  const R m = std::frexp(extent, &e);  // extent = m 2^e, m in [0.5, 1)
  const R p2 = std::ldexp(R(1), m == R(0.5) ? e - 1 : e);
  return {d.origin * p2, d.fixed * p2};
}

namespace detail {
template <class R> struct bits_of;
template <> struct bits_of<float> { using type = std::int32_t; };
template <> struct bits_of<double> { using type = std::int64_t; };

template <class R>
inline R offset_component(R p, R n, R fixed, R origin) {
  using I = typename bits_of<R>::type;
  if (std::fabs(p) < origin) return p + fixed * n;
  // Integer offset: ULP steps away from zero if n and p have the same sign, towards
  // zero otherwise; |p| >= origin, so no step crosses zero or changes the exponent by
  // more than one binade.
  const I of = static_cast<I>(R(spawn_int_scale<R>) * n);
  I bits;
  std::memcpy(&bits, &p, sizeof bits);
  bits += p < R(0) ? -of : of;
  R out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
}  // namespace detail

// The unit normal offset_ray_origin uses for n.  offset_unit(-n) == -offset_unit(n) bit
// for bit (squares and products are sign-symmetric), so a caller that spawns several
// rays from one hit, on either side, may normalise once and use offset_ray_origin_unit
// with +-u: the same origins as offset_ray_origin(p, +-n).
template <class R>
inline Vec3<R> offset_unit(const Vec3<R>& n) {
  using std::sqrt;  // also the op-counting real (rt/counted.h)
  return n * (R(1) / sqrt(dot3(n, n)));
}

// `n` is the geometric normal, any length, pointing to the side the new ray leaves on.
// n is normalised here (the constants are per unit normal).  The result is strictly on
// n's side of the tangent plane: every component moves in the direction of n's sign.
template <class R>
inline Vec3<R> offset_ray_origin(const Vec3<R>& p, const Vec3<R>& n, const SpawnScale<R>& sc) {
  const Vec3<R> u = offset_unit(n);
  return Vec3<R>(detail::offset_component(p.x, u.x, sc.fixed, sc.origin),
                 detail::offset_component(p.y, u.y, sc.fixed, sc.origin),
                 detail::offset_component(p.z, u.z, sc.fixed, sc.origin));
}

// As above for a normal that is already unit length (to a few ULPs), e.g. from
// sphere_normal, cone_normal or a normalised triangle_normal: saves the sqrt and the
// division.  (Results can differ from the normalising overload in the last bit of u.)
template <class R>
inline Vec3<R> offset_ray_origin_unit(const Vec3<R>& p, const Vec3<R>& u, const SpawnScale<R>& sc) {
  return Vec3<R>(detail::offset_component(p.x, u.x, sc.fixed, sc.origin),
                 detail::offset_component(p.y, u.y, sc.fixed, sc.origin),
                 detail::offset_component(p.z, u.z, sc.fixed, sc.origin));
}

template <class R>
inline Vec3<R> offset_ray_origin(const Vec3<R>& p, const Vec3<R>& n) {
  return offset_ray_origin(p, n, default_spawn_scale<R>());
}

}  // namespace transray::rt
