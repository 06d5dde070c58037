#pragma once
// The generic payload of one control-bus register access (registers.h): 4 bytes, whole
// and aligned, no byte enables, no DMI.  The bus master and the platform's firmware bus
// both build it; the worker target refuses anything else (worker_target.cpp).
#include <cstdint>

#include <tlm>

namespace transray::hw::ctrlbus {

inline void set_register_access(tlm::tlm_generic_payload& gp, tlm::tlm_command cmd, std::uint64_t address,
                                std::uint32_t& value) {
  gp.set_command(cmd);
  gp.set_address(address);
  gp.set_data_ptr(reinterpret_cast<unsigned char*>(&value));
  gp.set_data_length(4);
  gp.set_streaming_width(4);
  gp.set_byte_enable_ptr(nullptr);
  gp.set_dmi_allowed(false);
  gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
}

}  // namespace transray::hw::ctrlbus
