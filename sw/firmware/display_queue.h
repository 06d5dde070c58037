#pragma once
// A worker's finished slots waiting for the display's next poll, already in the form its
// replies carry (display_protocol.h): with pixel replies the slot is resolved the moment
// it is complete, by whichever of the worker's processes completed it, so that a reply
// is only a copy onto the link, as the seed's "pixel values already available".
#include <cstdint>
#include <deque>
#include <vector>

#include "firmware/costs.h"
#include "firmware/display_protocol.h"
#include "runtime/runtime.h"

namespace transray::fw {

class DisplayQueue {
 public:
  void configure(DisplayReply asked, const render::FilmLayout& layout) {
    reply_ = reply_for(asked, layout);
    samples_ = layout.samples_per_pixel();
  }

  // A slot complete at its owner; resolving it is charged to `ctx`.
  void push(runtime::Context& ctx, const SlotValue& v) {
    if (reply_ == DisplayReply::sums) {
      sums_.push_back(v);
      return;
    }
    pixels_.push_back(PixelValue::of(v.slot, render::to_rgb8(v.rgb.r, samples_), render::to_rgb8(v.rgb.g, samples_),
                                     render::to_rgb8(v.rgb.b, samples_)));
    ctx.charge(cost::resolve_pixel(1) + cost::pack_pixel);
  }

  // Up to `max` values, oldest first, as the bytes of one reply (after its count).
  std::uint32_t take(std::uint32_t max, std::vector<std::uint8_t>& bytes) {
    bytes.clear();
    return reply_ == DisplayReply::sums ? take_from(sums_, max, bytes) : take_from(pixels_, max, bytes);
  }

 private:
  template <class V>
  static std::uint32_t take_from(std::deque<V>& q, std::uint32_t max, std::vector<std::uint8_t>& bytes) {
    std::uint32_t n = 0;
    for (; n < max && !q.empty(); ++n) {
      const auto* p = reinterpret_cast<const std::uint8_t*>(&q.front());
      bytes.insert(bytes.end(), p, p + sizeof(V));
      q.pop_front();
    }
    return n;
  }

  DisplayReply reply_ = DisplayReply::sums;
  double samples_ = 1;
  std::deque<SlotValue> sums_;
  std::deque<PixelValue> pixels_;
};

}  // namespace transray::fw
