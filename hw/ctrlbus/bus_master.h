#pragma once
// Master-side initiator of the control bus: the load-balancing unit's master controller
// reads every worker's LOAD and writes COMMANDs through it.  Call from an SC_THREAD
// (the bus arbitrates in simulated time).  read/write return the TLM response status;
// the convenience calls (read_load, send_command, ...) report a non-OK status with
// SC_REPORT_ERROR (message type "transray/ctrlbus/master"), which throws by default.
#include <cstdint>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include "ctrlbus/registers.h"

namespace transray::hw::ctrlbus {

class bus_master : public sc_core::sc_module {
 public:
  tlm_utils::simple_initiator_socket<bus_master> out;

  // `window` must equal the bus's bus_params::window.
  bus_master(sc_core::sc_module_name name, std::uint64_t window = 0x100);

  tlm::tlm_response_status read(std::uint64_t address, std::uint32_t& value);
  tlm::tlm_response_status write(std::uint64_t address, std::uint32_t value);

  std::uint32_t read_load(int worker);
  std::uint32_t read_status(int worker);
  std::uint32_t read_id(int worker);
  void send_command(int worker, const command& c);

  std::uint64_t address_of(int worker, std::uint32_t reg) const {
    return static_cast<std::uint64_t>(worker) * window_ + reg;
  }
  std::uint64_t transactions() const { return transactions_; }

 private:
  tlm::tlm_response_status transact(tlm::tlm_command cmd, std::uint64_t address,
                                    std::uint32_t& value);
  std::uint32_t checked_read(int worker, std::uint32_t reg);

  std::uint64_t window_;
  std::uint64_t transactions_ = 0;
};

}  // namespace transray::hw::ctrlbus
