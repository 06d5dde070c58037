#pragma once
// The control bus joining the master controller(s) to every worker's target (the seed:
// "each working transputer is connected through a special control bus to a master
// controller").  A shared bus: one transaction at a time, granted by an arbiter (FIFO or
// fixed priority by master number), each transaction paying
//   arbitration                        grant time (fixed, after the grant),
//   overhead_cycles * cycle            address / turnaround phase, then the target is accessed,
//   ceil(8 * bytes / width_bits) * cycle   data phase,
// plus the target's own annotated access time.  Worker w answers at w * window.
// The bus consumes the initiator's annotated delay before arbitrating (arbitration needs
// real simulated time), so b_transport must be called from an SC_THREAD and returns with
// delay zero.  An address beyond every worker gets TLM_ADDRESS_ERROR_RESPONSE, after
// the address phase.
// Waveforms (hw/trace): `<bus>.master`, the master holding the bus (-1 while it is
// free: set at the grant, cleared at the release), and `<bus>.worker`, the worker its
// transaction addresses (set once the address phase is over, cleared at the release;
// never set for an address error).  Written only when traced.
//
// A bus with one master can also be driven by a caller that keeps the transaction's time
// itself (a CPU model that charges the bus time to its processor and catches SystemC up
// when it must): begin_timed at the grant, timed_access once SystemC is at the end of
// the address phase.  The timing, the target access, the statistics and the waveforms are
// b_transport's; only the waits are the caller's (the T800's quantum keeping: no SystemC
// thread of the bus's own).
#include <cstdint>
#include <memory>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/multi_passthrough_initiator_socket.h>
#include <tlm_utils/multi_passthrough_target_socket.h>

#include "ctrlbus/registers.h"
#include "switch/arbiter.h"

namespace transray::hw::ctrlbus {

struct bus_params {
  // No source gives the Supernode control bus timing (hardware-facts section 5: "a global
  // bus gives control and communications", figures U).  Defaults: a byte-wide bus clocked
  // at the transputers' 5 MHz ClockIn, two cycles of address/turnaround.
  sc_core::sc_time cycle = sc_core::sc_time(200, sc_core::SC_NS);
  unsigned width_bits = 8;
  unsigned overhead_cycles = 2;
  sc_core::sc_time arbitration = sc_core::SC_ZERO_TIME;  // fixed grant time per transaction
  std::uint64_t window = 0x100;  // bytes of address space per worker
  int masters = 1;               // initiators that may bind to `in`
  xbar::arbitration policy = xbar::arbitration::fifo;
  // Register the waveforms below with hw/trace (off for a bus whose transactions a
  // platform does not use, so a --trace of it says it matches nothing).
  bool waveforms = true;
};

struct bus_stats {
  std::uint64_t transactions = 0;
  std::uint64_t address_errors = 0;
};

class control_bus : public sc_core::sc_module {
 public:
  tlm_utils::multi_passthrough_target_socket<control_bus> in;    // masters, requester = bind order
  tlm_utils::multi_passthrough_initiator_socket<control_bus> out;  // worker w = bind order

  SC_HAS_PROCESS(control_bus);
  control_bus(sc_core::sc_module_name name, bus_params params = {});

  // Time one transaction of `bytes` data bytes holds the bus (target time excluded):
  // arbitration + (overhead_cycles + ceil(8 * bytes / width_bits)) * cycle.
  sc_core::sc_time transfer_time(unsigned bytes) const;
  // Grant, address (and turnaround) phase: arbitration + overhead_cycles * cycle.
  sc_core::sc_time address_phase() const;

  // One master only.  begin_timed: the caller's transaction is granted at `start` (not
  // before SystemC's time: the master's waveform is set then).  timed_access, called
  // once SystemC is at start + address_phase(): the target is accessed now and the
  // transaction ends after the returned time (its data phase plus the target's access
  // time), when the waveforms are cleared.  An address error ends it at once.
  void begin_timed(sc_core::sc_time start);
  sc_core::sc_time timed_access(tlm::tlm_generic_payload& gp);
  const bus_params& params() const { return params_; }
  const bus_stats& stats() const { return stats_; }
  const xbar::arbiter_stats& arbitration_stats() const { return arbiter_.stats(); }
  int workers() { return static_cast<int>(out.size()); }

 private:
  void b_transport(int id, tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
  unsigned transport_dbg(int id, tlm::tlm_generic_payload& gp);
  void before_end_of_elaboration() override;
  void start_of_simulation() override;
  // The target side of a transaction, shared by both paths: the worker addressed, its
  // access, and the time left after it (the data phase and the target's own time).
  // `worker` is -1 after an address error (the response says so; nothing is left).
  sc_core::sc_time address_target(tlm::tlm_generic_payload& gp, int& worker);
  // Timed waveform changes (begin_timed / timed_access), applied at their times.
  struct wave_change {
    sc_core::sc_time at;
    int master, worker;  // worker: kKeep leaves it
  };
  static constexpr int kKeep = -2;
  void schedule_wave(const wave_change& c);
  void apply_waves();

  bus_params params_;
  xbar::arbiter arbiter_;
  bus_stats stats_;
  // Written from whichever master's thread holds the bus.
  sc_core::sc_signal<int, sc_core::SC_MANY_WRITERS> master_sig_{"master", -1};
  sc_core::sc_signal<int, sc_core::SC_MANY_WRITERS> worker_sig_{"worker", -1};
  bool traced_ = false;  // decided at start_of_simulation (hw/trace)
  std::vector<wave_change> waves_;  // pending, in time order
  std::size_t wave_next_ = 0;
  sc_core::sc_event wave_ev_{"wave_ev"};
};

}  // namespace transray::hw::ctrlbus
