#pragma once
// The INMOS T800 transputer as a SystemC/TLM-2.0 model that implements runtime.h: the
// CPU with its two-priority scheduler, cycle-table cost model, on-chip and external
// memory, and four link DMA engines running concurrently with the CPU.  Firmware
// processes are coroutines that take turns on the CPU's one SC_THREAD; the CPU runs
// ahead of SystemC time on a tlm_quantumkeeper (charge() is a few additions).
// docs/t800.md.
//
// Use (during elaboration, i.e. before sc_start):
//   hw::t800::T800 w("w0", params);            // child modules w0.cpu, w0.link0..3
//   w.bind_link(2, some_link->end(0));         // any subset of the four links
//   w.processor().spawn(runtime::Priority::low, "main", body);
//   sc_start(); ... w.stats(); w.rethrow_failure();
// Processes may also be spawned while the simulation runs (from firmware or a
// testbench thread).
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"
#include "runtime/runtime.h"
#include "t800/process_time.h"
#include "t800/t800_params.h"
#include "t800/utilisation.h"

namespace transray::hw::t800 {

class Cpu;
class LinkEngine;


class T800 : public sc_core::sc_module {
 public:
  T800(sc_core::sc_module_name name, const Params& params = {});
  ~T800() override;

  // Connect link `i` (0..3) to one end of a link model.  Throws std::invalid_argument
  // for a bad index or a link bound twice.  Unbound links fail at first use.
  void bind_link(int i, link::link_end_if& end);
  bool link_bound(int i) const;

  // The runtime::Processor the firmware and platform use (spawn, channels, links).
  runtime::Processor& processor();
  const Params& params() const;
  std::uint64_t cycle_ps() const;

  // Statistics up to the current simulation time (busy/idle/priority times, cycles by
  // op class, switches, link bytes and busy times).
  runtime::ProcessorStats stats() const;
  // Local CPU time in ps (>= sc_time_stamp(); the decoupled time of the CPU).
  std::uint64_t local_time_ps() const;

  // A firmware process that throws stops the simulation (sc_stop) and its exception
  // is kept here; call after sc_start returns.  Empty if nothing failed.
  std::exception_ptr failure() const;
  void rethrow_failure() const;

  // Names of processes not finished, with what they wait on ("w0.router: in on ...").
  std::vector<std::string> unfinished() const;
  // CPU time of every process spawned so far, in spawn order.
  std::vector<ProcessTime> process_times() const;
  // Busy time by priority, binned over simulated time (utilisation.h), and each link's
  // engaged time out and in (a transfer started and not yet complete): record_utilisation
  // before sc_start, utilisation() and link_engagement() after (or during) the run.
  void record_utilisation(std::uint64_t bin_ps);
  UtilisationTimeline utilisation() const;
  BinnedTime link_engagement(int link, bool out) const;

 private:
  Params params_;
  std::unique_ptr<Cpu> cpu_;  // child modules
  std::unique_ptr<LinkEngine> engines_[runtime::link_count];
};

}  // namespace transray::hw::t800
