#include "firmware/frame_pool.h"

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
    const Frame& f = pool[slot];
    ctx.out(link, &f.h, sizeof f.h);
    if (f.h.bytes) ctx.out(link, f.body, f.h.bytes);
    pool.give_back(slot);
  }
}

}  // namespace transray::fw
