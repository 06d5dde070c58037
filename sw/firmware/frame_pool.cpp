#include "firmware/frame_pool.h"

#include <cstddef>

namespace transray::fw {

FramePool::FramePool(std::string owner, std::size_t size, bool grows) : owner_(std::move(owner)), grows_(grows) {
  frames_.resize(size);
  for (std::size_t i = size; i-- > 0;) free_.push_back(static_cast<Slot>(i));
}

FramePool::Slot FramePool::take() {
  if (free_.empty()) {
    if (!grows_) throw runtime::RuntimeError(owner_ + ": frame buffer pool exhausted");
    frames_.emplace_back();
    return static_cast<Slot>(frames_.size() - 1);
  }
  const Slot s = free_.back();
  free_.pop_back();
  return s;
}

void link_input_process(runtime::Context& ctx, runtime::Channel& link, runtime::Channel& to_owner,
                        FramePool& pool) {
  for (;;) {
    const FramePool::Slot slot = pool.take();
    Frame& f = pool[slot];
    ctx.in(link, &f.h, sizeof f.h);
    if (f.h.bytes > max_body) throw runtime::RuntimeError(ctx.name() + ": frame body too long");
    if (f.h.bytes) ctx.in(link, f.body, f.h.bytes);
    ctx.out(to_owner, slot);
  }
}

void link_output_process(runtime::Context& ctx, runtime::Channel& link, runtime::Channel& request,
                         runtime::Channel& give, FramePool& pool) {
  const std::uint8_t want = 1;
  for (;;) {
    ctx.out(request, want);
    FramePool::Slot slot;
    ctx.in(give, slot);
    // On a link, header and body go in one output (they are contiguous in a Frame): a
    // link carries a byte stream, so the receiver's two inputs (the header, then the body
    // it announces) take it as they would two outputs, and the sender is not descheduled
    // and restarted between them.  A soft channel (a worker without routers hands its
    // frames to its own switch) needs the two sides to agree on sizes: two outputs.
    const Frame& f = pool[slot];
    static_assert(offsetof(Frame, body) == sizeof(FrameHeader), "header and body contiguous");
    if (link.kind() == runtime::ChannelKind::link_out) {
      ctx.out(link, &f.h, f.wire_bytes());
    } else {
      ctx.out(link, &f.h, sizeof f.h);
      if (f.h.bytes) ctx.out(link, f.body, f.h.bytes);
    }
    pool.give_back(slot);
  }
}

}  // namespace transray::fw
