#pragma once
// Exact termination by credit (docs/machine.md "Termination").  Every eye ray carries
// credit 1 = 2^credit_bits units.  A ray that terminates having spawned n rays gives each
// child 2^-k of its own credit (2^k >= n, the smallest such k) and returns the rest,
// (2^k - n) shares, to the slot's owner with its report; a ray that spawns nothing
// returns all of it.  Credit is neither created nor lost, whatever order reports arrive
// in, so a slot is finished exactly when its owner has got back samples x 2^credit_bits:
// no ray of its tree is left anywhere, and none was counted twice.
#include <cstdint>
#include <stdexcept>

namespace transray::fw {

using CreditSum = unsigned __int128;
constexpr int credit_bits = 100;  // 2^100 units per eye ray; up to 2^27 samples per slot

inline CreditSum credit_units(std::uint32_t m, int exp) {
  if (exp > credit_bits) throw std::runtime_error("ray tree too deep for exact credit accounting");
  return static_cast<CreditSum>(m) << (credit_bits - exp);
}
inline CreditSum slot_credit(std::uint32_t samples) { return static_cast<CreditSum>(samples) << credit_bits; }

// Smallest k with 2^k >= n (n >= 1).
inline int ceil_log2(std::uint32_t n) {
  int k = 0;
  while ((std::uint32_t{1} << k) < n) ++k;
  return k;
}

// Split a terminating ray's credit 2^-exp among n children: child_exp for each child,
// and the returned remainder m_back * 2^-back_exp.  With `report` (the ray has a
// contribution to deliver) the remainder is never zero: the report itself holds credit,
// so the slot cannot be complete before the contribution has arrived, even when the
// children's reports overtake it.
struct CreditSplit {
  int child_exp = 0;
  std::uint32_t m_back = 0;
  int back_exp = 0;
};
inline CreditSplit split_credit(int exp, std::uint32_t n, bool report = false) {
  if (n == 0) return {exp, 1, exp};
  const int k = ceil_log2(n + (report ? 1u : 0u));
  const int e = exp + k;
  if (e > credit_bits) throw std::runtime_error("ray tree too deep for exact credit accounting");
  return {e, (std::uint32_t{1} << k) - n, e};
}

}  // namespace transray::fw
