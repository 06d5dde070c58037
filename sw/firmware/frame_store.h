#pragma once
// The display transputer's frame store: the memory-mapped frame buffer it writes finished
// pixels into (seed: "a dedicated display transputer ... interrogates the worker
// transputers in turn for pixel values already available").  Pixels are 8-bit RGB,
// row-major, numbered y * width + x.  The platform supplies the implementation (on the
// SystemC machine: a TLM write into hw/display's frame_buffer); the firmware only sees
// this interface, so it stays free of SystemC.
#include <cstdint>

#include "runtime/runtime.h"

namespace transray::fw {

class FrameStore {
 public:
  virtual ~FrameStore() = default;
  // Writes `n` consecutive pixels (3 bytes each) starting at pixel `first`, as the
  // calling process at its current local time.  Throws runtime::RuntimeError when the
  // store refuses the write (outside the image, bus error).
  virtual void write_pixels(runtime::Context& ctx, std::uint64_t first, const std::uint8_t* rgb,
                            std::uint64_t n) = 0;
};

}  // namespace transray::fw
