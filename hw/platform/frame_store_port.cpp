#include "platform/frame_store_port.h"

#include <string>

namespace transray::hw::platform {

frame_store_port::frame_store_port(sc_core::sc_module_name name) : sc_core::sc_module(name), out("out") {}

void frame_store_port::write_pixels(runtime::Context& ctx, std::uint64_t first, const std::uint8_t* rgb,
                                    std::uint64_t n) {
  tlm::tlm_generic_payload gp;
  gp.set_command(tlm::TLM_WRITE_COMMAND);
  gp.set_address(3 * first);
  // The target only reads through the pointer on a write.
  gp.set_data_ptr(const_cast<unsigned char*>(rgb));
  gp.set_data_length(static_cast<unsigned>(3 * n));
  gp.set_streaming_width(static_cast<unsigned>(3 * n));
  gp.set_byte_enable_ptr(nullptr);
  gp.set_dmi_allowed(false);
  gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  // The frame buffer's writes are instantaneous (frame_buffer.h); the CPU time of
  // producing the pixels is charged by the display program.
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  out->b_transport(gp, delay);
  if (gp.get_response_status() != tlm::TLM_OK_RESPONSE)
    throw runtime::RuntimeError(ctx.name() + ": frame buffer refused pixels " + std::to_string(first) + ".." +
                                std::to_string(first + n) + " (" + gp.get_response_string() + ")");
}

}  // namespace transray::hw::platform
