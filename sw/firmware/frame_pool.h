#pragma once
// The frame buffers of one transputer's network processes, and the two link processes
// that fill and empty them.  A transputer's `in.<port>` process inputs a frame from its
// link straight into a pool buffer and hands the buffer's number to its owner (the
// router's switch, the worker's mux); the owner hands numbers to `out.<port>`, which
// outputs that buffer and gives it back.  Only 4-byte numbers cross the soft channels (a
// T800 C program passes pointers), so the link DMA engines are the only ones to move a
// frame; copying whole 168-byte frames over soft channels cost 42 words of CPU copying
// per hand-over (docs/machine.md "Protocol").
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "firmware/protocol.h"
#include "runtime/runtime.h"

namespace transray::fw {

class FramePool {
 public:
  using Slot = std::uint32_t;
  // `size` buffers; a pool that may not grow throws when they are all in use (a router's
  // pool is sized by the credit bound), a growing one adds buffers (a worker's outgoing
  // queues live in its external memory and are unbounded).
  FramePool(std::string owner, std::size_t size, bool grows);

  Slot take();
  void give_back(Slot s) { free_.push_back(s); }
  Frame& operator[](Slot s) { return frames_[s]; }
  const Frame& operator[](Slot s) const { return frames_[s]; }
  std::size_t size() const { return frames_.size(); }

 private:
  std::string owner_;
  bool grows_;
  std::deque<Frame> frames_;  // a deque: references stay valid while it grows
  std::vector<Slot> free_;
};

// in.<port>: header, then body (the wire protocol), into a buffer; its number to `to_owner`.
void link_input_process(runtime::Context& ctx, runtime::Channel& link, runtime::Channel& to_owner,
                        FramePool& pool);
// out.<port>: asks on `request`, gets a buffer number on `give`, outputs the frame (header
// and body in one output on a link, in two on a soft channel), frees it.
void link_output_process(runtime::Context& ctx, runtime::Channel& link, runtime::Channel& request,
                         runtime::Channel& give, FramePool& pool);

}  // namespace transray::fw
