#pragma once
// Operation counts by class: what a piece of firmware asks of the processor.  Kernels
// publish their static counts (rt/kernel_costs.h); the runtime prices them with a cycle
// table (hw/t800 for the T800: single- and double-length FP ops differ, so precision
// is a real cost).  Counts do not depend on R; the price does.
#include <array>
#include <cstddef>
#include <cstdint>

namespace transray::rt {

enum class Op : std::uint8_t {
  int_alu,      // integer add/sub/logic/compare, index arithmetic
  int_mul,      // integer multiply
  branch,       // taken or not (conditional jump, loop end)
  fp_add,       // add or subtract
  fp_mul,
  fp_div,
  fp_sqrt,
  fp_cmp,       // compare (incl. the result test)
  db_load,      // a real read from the scene database (external memory on a worker)
  local_load,   // a real read from the workspace (on-chip RAM)
  local_store,  // a real written to the workspace
  count_
};
constexpr std::size_t op_count = static_cast<std::size_t>(Op::count_);

struct OpCounts {
  std::array<std::uint64_t, op_count> n{};

  constexpr std::uint64_t& operator[](Op op) { return n[static_cast<std::size_t>(op)]; }
  constexpr std::uint64_t operator[](Op op) const { return n[static_cast<std::size_t>(op)]; }
  constexpr OpCounts& operator+=(const OpCounts& o) {
    for (std::size_t i = 0; i < op_count; ++i) n[i] += o.n[i];
    return *this;
  }
  friend constexpr OpCounts operator+(OpCounts a, const OpCounts& b) { return a += b; }
  friend constexpr OpCounts operator*(OpCounts a, std::uint64_t k) {
    for (auto& v : a.n) v *= k;
    return a;
  }
  // Not constexpr: std::array::operator== is constexpr only from C++20.
  friend bool operator==(const OpCounts& a, const OpCounts& b) { return a.n == b.n; }
};

constexpr const char* op_name(Op op) {
  constexpr const char* names[] = {"int_alu", "int_mul",  "branch",  "fp_add",
                                   "fp_mul",  "fp_div",   "fp_sqrt", "fp_cmp",
                                   "db_load", "local_load", "local_store"};
  return names[static_cast<std::size_t>(op)];
}

}  // namespace transray::rt
