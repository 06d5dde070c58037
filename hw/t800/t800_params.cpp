#include "t800/t800_params.h"

#include <stdexcept>

namespace transray::hw::t800 {

namespace {
void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("t800.") + field + ": " + what);
}
}  // namespace

void validate(const Params& p) {
  require(p.clock_mhz > 0 || p.cycle_ps > 0, "clock_mhz", "must be positive");
  require(p.timeslice_ticks > 0, "timeslice_ticks", "must be positive");
  require(p.slices_before_deschedule > 0, "slices_before_deschedule", "must be positive");
  require(p.on_chip_word_cycles > 0, "on_chip_word_cycles", "must be positive");
  require(p.external_word_cycles > 0, "external_word_cycles", "must be positive");
  require(p.stack_bytes >= 16384, "stack_bytes", "must be at least 16384");
  require(p.fpu_overlap >= 0.0 && p.fpu_overlap <= 1.0, "fpu_overlap", "must be in [0, 1]");
}

std::uint64_t cycle_ps(const Params& p) {
  if (p.cycle_ps) return p.cycle_ps;
  return (2'000'000ull / p.clock_mhz + 1) / 2;  // round(1e6 / MHz)
}

std::uint32_t copy_word_cycles(const Params& p) {
  return p.copy_word_cycles ? p.copy_word_cycles : 2 * (p.external_word_cycles + p.wait_states);
}

CycleTable cycle_table(const Params& p, runtime::Memory workspace) {
  const std::uint32_t local_word_cycles =
      workspace == runtime::Memory::on_chip ? p.on_chip_word_cycles : p.external_word_cycles + p.wait_states;
  CycleTable t{};
  t.overlap_q16 = static_cast<std::uint32_t>(p.fpu_overlap * 65536.0 + 0.5);
  const OpPrices* prices[2] = {&p.single_length, &p.double_length};
  for (int prec = 0; prec < 2; ++prec) {
    const OpPrices& o = *prices[prec];
    const std::uint32_t words = prec == 0 ? 1 : 2;  // a real: 32 or 64 bits
    CycleRow& r = t.row[prec];
    auto at = [&](rt::Op op) -> std::uint32_t& { return r[static_cast<std::size_t>(op)]; };
    at(rt::Op::int_alu) = o.int_alu;
    at(rt::Op::int_mul) = o.int_mul;
    at(rt::Op::branch) = o.branch;
    at(rt::Op::fp_add) = o.fp_add;
    at(rt::Op::fp_mul) = o.fp_mul;
    at(rt::Op::fp_div) = o.fp_div;
    at(rt::Op::fp_sqrt) = o.fp_sqrt;
    at(rt::Op::fp_cmp) = o.fp_cmp;
    at(rt::Op::db_load) = words * (p.external_word_cycles + p.wait_states);
    at(rt::Op::local_load) = words * local_word_cycles;
    at(rt::Op::local_store) = words * local_word_cycles;
  }
  return t;
}

std::uint64_t price(const CycleTable& t, const rt::OpCounts& ops, runtime::Precision prec) {
  const CycleRow& r = t[prec];
  std::uint64_t iu = 0, fpu = 0;
  for (std::size_t i = 0; i < rt::op_count; ++i) (on_fpu(i) ? fpu : iu) += ops.n[i] * r[i];
  return iu + fpu - hidden_cycles(t, iu, fpu);
}

}  // namespace transray::hw::t800
