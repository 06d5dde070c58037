#include "ctrlbus/bus_master.h"

#include <cstdio>
#include <string>

#include "ctrlbus/register_payload.h"

namespace transray::hw::ctrlbus {

static const char* const msg_type = "transray/ctrlbus/master";

bus_master::bus_master(sc_core::sc_module_name name, std::uint64_t window)
    : sc_core::sc_module(name), out("out"), window_(window) {}

tlm::tlm_response_status bus_master::transact(tlm::tlm_command cmd, std::uint64_t address,
                                              std::uint32_t& value) {
  tlm::tlm_generic_payload gp;
  set_register_access(gp, cmd, address, value);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  out->b_transport(gp, delay);
  if (delay > sc_core::SC_ZERO_TIME) sc_core::wait(delay);
  ++transactions_;
  return gp.get_response_status();
}

tlm::tlm_response_status bus_master::read(std::uint64_t address, std::uint32_t& value) {
  return transact(tlm::TLM_READ_COMMAND, address, value);
}

tlm::tlm_response_status bus_master::write(std::uint64_t address, std::uint32_t value) {
  return transact(tlm::TLM_WRITE_COMMAND, address, value);
}

static std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%llx", static_cast<unsigned long long>(v));
  return b;
}

static std::string response_text(tlm::tlm_response_status s) {
  tlm::tlm_generic_payload p;
  p.set_response_status(s);
  return p.get_response_string();
}

std::uint32_t bus_master::checked_read(int worker, std::uint32_t reg) {
  std::uint32_t v = 0;
  const auto s = read(address_of(worker, reg), v);
  if (s != tlm::TLM_OK_RESPONSE)
    SC_REPORT_ERROR(msg_type, (std::string(name()) + ": read of worker " +
                               std::to_string(worker) + " register " + hex(reg) +
                               " (address " + hex(address_of(worker, reg)) + "): " +
                               response_text(s))
                                  .c_str());
  return v;
}

std::uint32_t bus_master::read_load(int worker) { return checked_read(worker, reg_load); }
std::uint32_t bus_master::read_status(int worker) { return checked_read(worker, reg_status); }
std::uint32_t bus_master::read_id(int worker) { return checked_read(worker, reg_id); }

void bus_master::send_command(int worker, const command& c) {
  const auto s = write(address_of(worker, reg_command), c.encode());
  if (s != tlm::TLM_OK_RESPONSE) {
    SC_REPORT_ERROR(msg_type, (std::string(name()) + ": command " + to_string(c.op) +
                               " to worker " + std::to_string(worker) + ": " +
                               response_text(s))
                                  .c_str());
  }
}

}  // namespace transray::hw::ctrlbus
