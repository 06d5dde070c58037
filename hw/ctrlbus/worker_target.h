#pragma once
// The control-bus target on one worker: LOAD / COMMAND / STATUS / ID registers (see
// registers.h).  The bus side is a TLM-2.0 LT target; the worker side is
// worker_control_if, which the worker firmware reaches (through the T800 runtime, or
// directly from C++) to publish its load and to take the master's commands.
// Bad accesses set a TLM error response; the model never asserts.
#include <cstdint>
#include <deque>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

#include "ctrlbus/registers.h"

namespace transray::hw::ctrlbus {

class worker_control_if {
 public:
  virtual ~worker_control_if() = default;
  // The value the master reads from LOAD from now on.
  virtual void publish_load(std::uint32_t load) = 0;
  virtual std::uint32_t published_load() const = 0;
  // Oldest queued command, if any; never blocks.
  virtual bool try_take_command(command& out) = 0;
  // Oldest queued command; blocks the calling SC_THREAD until one arrives.
  virtual command take_command() = 0;
  // Notified (delta) whenever a command is queued; for ALT-style waiting.
  virtual const sc_core::sc_event& command_arrived() const = 0;
};

struct worker_target_params {
  unsigned command_depth = 4;                          // COMMAND FIFO entries (U)
  sc_core::sc_time access_time = sc_core::SC_ZERO_TIME;  // register access, beyond bus timing (U)
};

struct worker_target_stats {
  std::uint64_t reads = 0, writes = 0, commands = 0, errors = 0;
};

class worker_target : public sc_core::sc_module, public worker_control_if {
 public:
  tlm_utils::simple_target_socket<worker_target> in;

  worker_target(sc_core::sc_module_name name, std::uint32_t worker_id,
                worker_target_params params = {});

  void publish_load(std::uint32_t load) override;
  std::uint32_t published_load() const override;
  bool try_take_command(command& out) override;
  command take_command() override;
  const sc_core::sc_event& command_arrived() const override { return arrived_; }

  std::uint32_t worker_id() const { return id_; }
  std::size_t queued_commands() const { return occupied(); }
  const worker_target_stats& stats() const { return stats_; }

 private:
  void b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
  unsigned transport_dbg(tlm::tlm_generic_payload& gp);
  // Shared by b_transport and transport_dbg (debug access never queues commands).
  tlm::tlm_response_status access(tlm::tlm_generic_payload& gp, bool debug);

  // Order-independent within an instant: what one side writes is seen by the other from
  // the next evaluation phase (delta cycle) on, as a register latches.  Which of two
  // processes SystemC runs first in one phase is unspecified (and changes with unrelated
  // timed events), so a value written and read in the same phase must not depend on it:
  // a read sees the value from before the phase, a take only commands queued before it.
  // Stamps are sc_delta_count(), which grows with every phase.
  struct queued {
    command c;
    std::uint64_t phase;
  };
  std::size_t occupied() const;  // queued, plus those taken in this phase (STATUS, full)

  std::uint32_t id_;
  worker_target_params params_;
  std::uint32_t load_ = 0, load_before_ = 0;  // LOAD now, and before load_phase_
  std::uint64_t load_phase_ = 0;
  std::deque<queued> fifo_;
  std::uint64_t taken_phase_ = 0;
  std::size_t taken_in_phase_ = 0;
  sc_core::sc_event arrived_;
  worker_target_stats stats_;
};

}  // namespace transray::hw::ctrlbus
