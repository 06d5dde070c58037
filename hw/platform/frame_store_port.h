#pragma once
// The display transputer's way into hw/display's frame buffer: the firmware's FrameStore
// (sw/firmware/frame_store.h) as a TLM-2.0 initiator.  Each write_pixels() is one
// b_transport write of 3 bytes per pixel at byte address 3 * first; a refused write
// (address or byte-enable error) becomes a runtime::RuntimeError naming the pixels.
#include <cstdint>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include "firmware/frame_store.h"

namespace transray::hw::platform {

class frame_store_port : public sc_core::sc_module, public fw::FrameStore {
 public:
  tlm_utils::simple_initiator_socket<frame_store_port> out;

  explicit frame_store_port(sc_core::sc_module_name name);
  void write_pixels(runtime::Context& ctx, std::uint64_t first, const std::uint8_t* rgb,
                    std::uint64_t n) override;
};

}  // namespace transray::hw::platform
