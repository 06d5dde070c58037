#pragma once
// Vector types of the renderer.  Everything geometric is templated on the real type R
// (float or double): the T800 FPU does both, at different costs, and the accuracy
// study compares them.
#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

namespace transray::rt {

template <class R>
using Vec3 = glm::vec<3, R, glm::defaultp>;

using dvec3 = glm::dvec3;

// Small helpers the kernels use instead of glm::dot/cross/normalize: they spell out the
// evaluation order (bit-exactness between native and firmware builds), and they also
// work for the operation-counting real type (rt/counted.h), which glm's geometric
// functions reject with a static assert.
template <class R>
inline R dot3(const Vec3<R>& a, const Vec3<R>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

template <class R>
inline Vec3<R> cross3(const Vec3<R>& a, const Vec3<R>& b) {
  return Vec3<R>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

template <class R>
inline R abs_r(R x) {
  return x < R(0) ? -x : x;
}

template <class R>
inline R min_r(R a, R b) {
  return b < a ? b : a;
}

template <class R>
inline R max_r(R a, R b) {
  return a < b ? b : a;
}

// Component k (0, 1, 2) without glm's switch and assert: vec3 is three packed reals.
template <class R>
inline const R& comp(const Vec3<R>& v, int k) {
  static_assert(sizeof(Vec3<R>) == 3 * sizeof(R), "vec3 must be three packed reals");
  return (&v.x)[k];
}

}  // namespace transray::rt
