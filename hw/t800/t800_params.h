#pragma once
// Parameters of one T800 and the cycle table derived from them.  No SystemC here, so
// other tools (precision-cost tables, the native runtime's reports) can price op counts
// exactly as the model does.  Figures, sources and status: docs/t800.md.
#include <array>
#include <cstdint>
#include <string>

#include "rt/op_counts.h"
#include "runtime/runtime.h"

namespace transray::hw::t800 {

// Cycles per op class that do not depend on the memory system (the memory classes
// db_load/local_load/local_store are derived from word counts and memory timing).
// FP prices include the +1 cycle of the prefix byte every 2-byte FP instruction has
// (pfix 8; opr ...), and fp_sqrt the prefixes of its fpusqrtfirst/step/last sequence.
struct OpPrices {
  std::uint32_t int_alu = 2;
  std::uint32_t int_mul = 38;
  std::uint32_t branch = 3;
  std::uint32_t fp_add = 8;
  std::uint32_t fp_mul = 12;
  std::uint32_t fp_div = 18;
  std::uint32_t fp_sqrt = 75;
  std::uint32_t fp_cmp = 6;
};

struct Params {
  // Clock.  The processor cycle is 1e6 / clock_mhz ps rounded to the nearest ps:
  // 20 MHz -> 50000 ps, 25 MHz -> 40000 ps, 30 MHz -> 33333 ps (0.001 % fast).
  // cycle_ps, if non-zero, overrides the derived value.
  std::uint32_t clock_mhz = 20;
  std::uint64_t cycle_ps = 0;

  // Temporal decoupling: the CPU runs ahead of SystemC time by at most one quantum
  // (sync points are aligned to multiples of quantum_ps).  External events (link
  // completions, ALT wake-ups from links) are seen at the next sync point, so a
  // pre-emption caused by one is late by at most one quantum.
  std::uint64_t quantum_ps = 100'000'000;  // 100 us
  // Exact pre-emption by external events: a sync wait is cut short when a link
  // completion (or an outside spawn) readies a high process while a low one runs; the
  // CPU clock is wound back to that instant for the high process, and the low process
  // resumes later by the time it had already run ahead (docs/t800.md §5).  false: the
  // plain quantum behaviour (pre-emption noticed at the next sync point).
  bool rewind_preemption = true;
  // Synchronise on communication: before each channel operation (soft or link), ALT and
  // timer wait, a CPU running ahead of SystemC time waits until SystemC catches up (with
  // rewind pre-emption), so every rendezvous and scheduling decision sees every external
  // event before it; the quantum then only bounds runs of pure computation.  Costs a
  // SystemC wait per communication made ahead (docs/t800.md §5).
  bool sync_on_communication = false;

  // Cycle table.  single_length / double_length: prices at each precision.
  OpPrices single_length{};
  // int_alu, int_mul, branch, fp_add, fp_mul, fp_div, fp_sqrt, fp_cmp
  OpPrices double_length{2, 38, 3, 8, 20, 33, 140, 6};
  // Memory: a real is 1 word (single) or 2 words (double).  On-chip RAM 1 cycle a
  // word; external memory 3 cycles plus wait states a word.  db_load is priced as an
  // external read, local_load/local_store where the process's workspace was placed:
  // on-chip while the workspaces spawned so far fit in on_chip_bytes (less the 0x70
  // bytes below MemStart), else external.  on_chip_bytes 0: no on-chip RAM (the
  // DisableIntRAM pin), every workspace external.
  std::uint32_t on_chip_word_cycles = 1;
  std::uint32_t external_word_cycles = 3;
  std::uint32_t wait_states = 0;
  std::uint64_t on_chip_bytes = 4096;
  std::uint64_t reserved_on_chip_bytes = runtime::default_reserved_on_chip_bytes;  // below MemStart
  std::uint64_t external_bytes = 4ull << 20;
  // FPU concurrency (simplified): the FPU runs alongside the integer unit, so within
  // one charge() this fraction of the integer-unit cycles (int_*, branch, loads and
  // stores) is hidden under the FPU cycles (fp_*), never more than the FPU cycles.
  // 0.5 calibrates the typical ray-tracing mix to ~13.2 cycles a flop (1.5 Mflops at
  // 20 MHz); docs/t800.md shows the arithmetic.
  double fpu_overlap = 0.5;

  // Scheduler.  Low-priority timeslice: a timeslice tick every timeslice_ticks high
  // ticks (1 us each); a low process is descheduled at the first scheduling point after
  // it has seen `slices_before_deschedule` ticks, if another low process is ready.
  std::uint64_t timeslice_ticks = 1024;
  std::uint32_t slices_before_deschedule = 2;
  std::uint32_t switch_cycles = 10;     // deschedule one process, start the next
  std::uint32_t preempt_cycles = 19;    // low -> high pre-emption (760 ns @ 25 MHz)
  std::uint32_t resume_cycles = 10;     // back to the interrupted low process

  // Communication instruction costs.  Soft channel: each side pays chan_cycles; the
  // second to arrive also pays the copy, copy_word_cycles per 4-byte word (0: derived
  // as 2 * (external_word_cycles + wait_states), a block move in external memory).
  std::uint32_t chan_cycles = 20;
  std::uint32_t copy_word_cycles = 0;
  std::uint32_t link_cycles = 20;       // in/out on a hard channel: start the DMA
  std::uint32_t alt_cycles = 10;        // alt + altwt/altend
  std::uint32_t alt_guard_cycles = 8;   // enable + disable, per enabled guard
  std::uint32_t timer_cycles = 2;       // ldtimer
  std::uint32_t timer_wait_cycles = 30; // tin that deschedules

  // Host: stack of the coroutine of every firmware process (mapped, touched on use).
  std::uint64_t stack_bytes = 512u << 10;
};

// Prices by op class at one precision, memory classes included, for a process whose
// workspace is in one memory (local_load / local_store are priced there).
using CycleRow = std::array<std::uint32_t, rt::op_count>;
struct CycleTable {
  CycleRow row[2];  // [Precision]
  std::uint32_t overlap_q16 = 0;  // fpu_overlap in 1/65536
  const CycleRow& operator[](runtime::Precision p) const { return row[static_cast<int>(p)]; }
};

// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const Params& p);
std::uint64_t cycle_ps(const Params& p);
CycleTable cycle_table(const Params& p, runtime::Memory workspace = runtime::Memory::on_chip);
std::uint32_t copy_word_cycles(const Params& p);
// Op classes executed by the FPU (the rest run on the integer unit).
constexpr bool on_fpu(std::size_t op) {
  return op == static_cast<std::size_t>(rt::Op::fp_add) || op == static_cast<std::size_t>(rt::Op::fp_mul) ||
         op == static_cast<std::size_t>(rt::Op::fp_div) || op == static_cast<std::size_t>(rt::Op::fp_sqrt) ||
         op == static_cast<std::size_t>(rt::Op::fp_cmp);
}
// Cycles hidden by FPU concurrency for `iu` integer-unit and `fpu` FPU cycles.
inline std::uint64_t hidden_cycles(const CycleTable& t, std::uint64_t iu, std::uint64_t fpu) {
  const std::uint64_t h = (iu * t.overlap_q16) >> 16;
  return h < fpu ? h : fpu;
}
// Cycles the model charges for `ops` at precision `prec` (overlap included).
std::uint64_t price(const CycleTable& t, const rt::OpCounts& ops, runtime::Precision prec);

}  // namespace transray::hw::t800
