#pragma once
// A real type that counts its own floating-point operations, to check the hand-counted
// kernel costs (rt/kernel_costs.h) against what the code really does: instantiate a
// kernel with Counted<double> and read the counters.  Only the FP classes are
// measurable this way (fp_add, fp_mul, fp_div, fp_sqrt, fp_cmp); branches, loads and
// integer work are counted by hand.  Unary minus counts as an fp_add (a T800 negates
// by subtracting from zero).  Not for production use: the counters are global.
#include <cmath>
#include <limits>

#include "rt/op_counts.h"

namespace transray::rt {

struct OpCounter {
  static OpCounts& counts() {
    static OpCounts c;
    return c;
  }
  static void reset() { counts() = OpCounts{}; }
  static void add(Op op) { ++counts()[op]; }
};

template <class B>
struct Counted {
  B v;  // trivial, so glm can keep it in its unions
  Counted() = default;
  constexpr Counted(B x) : v(x) {}  // implicit: literals and R(0) work as in the kernels
  template <class C, class = std::enable_if_t<std::is_arithmetic_v<C> && !std::is_same_v<C, B>>>
  constexpr Counted(C x) : v(static_cast<B>(x)) {}
  explicit operator B() const { return v; }

  friend Counted operator+(Counted a, Counted b) { OpCounter::add(Op::fp_add); return a.v + b.v; }
  friend Counted operator-(Counted a, Counted b) { OpCounter::add(Op::fp_add); return a.v - b.v; }
  friend Counted operator*(Counted a, Counted b) { OpCounter::add(Op::fp_mul); return a.v * b.v; }
  friend Counted operator/(Counted a, Counted b) { OpCounter::add(Op::fp_div); return a.v / b.v; }
  friend Counted operator-(Counted a) { OpCounter::add(Op::fp_add); return -a.v; }
  Counted& operator+=(Counted b) { return *this = *this + b; }
  Counted& operator-=(Counted b) { return *this = *this - b; }
  Counted& operator*=(Counted b) { return *this = *this * b; }
  Counted& operator/=(Counted b) { return *this = *this / b; }
  friend bool operator<(Counted a, Counted b) { OpCounter::add(Op::fp_cmp); return a.v < b.v; }
  friend bool operator>(Counted a, Counted b) { OpCounter::add(Op::fp_cmp); return a.v > b.v; }
  friend bool operator<=(Counted a, Counted b) { OpCounter::add(Op::fp_cmp); return a.v <= b.v; }
  friend bool operator>=(Counted a, Counted b) { OpCounter::add(Op::fp_cmp); return a.v >= b.v; }
  friend bool operator==(Counted a, Counted b) { OpCounter::add(Op::fp_cmp); return a.v == b.v; }
  friend bool operator!=(Counted a, Counted b) { OpCounter::add(Op::fp_cmp); return a.v != b.v; }
  friend Counted sqrt(Counted a) { OpCounter::add(Op::fp_sqrt); return std::sqrt(a.v); }
};

// The base real of a (possibly counted) real type.
template <class R> struct real_base { using type = R; };
template <class B> struct real_base<Counted<B>> { using type = B; };
template <class R> using real_base_t = typename real_base<R>::type;

}  // namespace transray::rt

template <class B>
class std::numeric_limits<transray::rt::Counted<B>> : public std::numeric_limits<B> {};
