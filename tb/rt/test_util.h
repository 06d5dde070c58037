#pragma once
// Shared by the rt tests: a deterministic generator (same numbers on every platform,
// unlike std:: distributions), long double helpers for reference values, and the
// real types every test runs in.
#include <cmath>
#include <cstdint>
#include <tuple>

#include "rt/vec.h"
#include "scene/splitmix64.h"

namespace transray::rt::test {

using reals = std::tuple<float, double>;
using ld = long double;
using Vld = glm::vec<3, long double, glm::defaultp>;

template <class R> constexpr const char* real_name() { return sizeof(R) == 4 ? "float" : "double"; }
template <class R> constexpr ld eps() { return std::numeric_limits<R>::epsilon() / 2; }

// The scene layer's splitmix64, with the draws the rt tests use.
class Rng : public scene::SplitMix64 {
 public:
  using SplitMix64::SplitMix64;
  using SplitMix64::uniform;
  double uniform() { return SplitMix64::unit(); }  // [0, 1)
  dvec3 unit() {  // uniform on the sphere
    for (;;) {
      dvec3 v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      const double l2 = glm::dot(v, v);
      if (l2 > 1e-4 && l2 <= 1) return v / std::sqrt(l2);
    }
  }
};

template <class R> Vec3<R> to(const dvec3& v) { return Vec3<R>(R(v.x), R(v.y), R(v.z)); }
template <class R> Vld to_ld(const Vec3<R>& v) { return Vld(ld(v.x), ld(v.y), ld(v.z)); }
inline ld dot_ld(const Vld& a, const Vld& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline ld len_ld(const Vld& a) { return std::sqrt(dot_ld(a, a)); }
template <class R> bool finite3(const Vec3<R>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace transray::rt::test
