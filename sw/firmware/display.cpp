// The display transputer's program (programs.h, DisplaySpec): poll the workers in turn
// through the display switch, keep the slot sums, and write each pixel into the frame
// store the moment its last slot arrives.
#include <algorithm>
#include <string>
#include <vector>

#include "firmware/programs.h"

namespace transray::fw {

namespace {


// What resolving one pixel asks of the CPU: sum its slots (double-length integers on a
// 32-bit transputer: two adds per channel and slot), then per channel a divide, two
// compares for the clamp, a multiply and a rounding add, and a byte store.
rt::OpCounts resolve_ops(int slots_per_pixel) {
  rt::OpCounts o;
  o[rt::Op::int_alu] = 6 * static_cast<std::uint64_t>(slots_per_pixel - 1) + 6;
  o[rt::Op::fp_div] = 3;
  o[rt::Op::fp_cmp] = 6;
  o[rt::Op::fp_mul] = 3;
  o[rt::Op::fp_add] = 3;
  o[rt::Op::branch] = 6;
  o[rt::Op::local_store] = 3;
  return o;
}

// Pixels a newly arrived slot belongs to: itself (centres) or the up to four pixels that
// share a corner slot.
int pixels_of_slot(const render::FilmLayout& l, std::uint32_t slot, std::uint32_t out[4]) {
  if (!l.corners) {
    out[0] = slot;
    return 1;
  }
  const int sw = static_cast<int>(l.slot_width());
  const int sx = static_cast<int>(slot) % sw, sy = static_cast<int>(slot) / sw;
  int n = 0;
  for (int y = sy - 1; y <= sy; ++y)
    for (int x = sx - 1; x <= sx; ++x)
      if (x >= 0 && y >= 0 && x < l.width && y < l.height)
        out[n++] = static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(l.width) + static_cast<std::uint32_t>(x);
  return n;
}

class Display {
 public:
  Display(runtime::Context& ctx, const DisplaySpec& spec, DisplayStats* st)
      : ctx_(ctx), spec_(spec), st_(st), slot_count_(spec.layout.slot_count()),
        pixel_count_(static_cast<std::uint64_t>(spec.layout.width) * static_cast<std::uint64_t>(spec.layout.height)) {
    st_->frame.assign(slot_count_, {});
    seen_.assign(slot_count_, 0);
    missing_.assign(pixel_count_, 0);
    std::uint32_t idx[4];
    for (std::uint32_t s = 0; s < slot_count_; ++s)
      for (int k = 0, m = pixels_of_slot(spec.layout, s, idx); k < m; ++k) ++missing_[idx[k]];
    buf_.resize(spec.max_per_poll);
  }

  void run() {
    const runtime::Ticks pause = runtime::ticks_of(spec_.poll_seconds, ctx_.priority());
    const int n = static_cast<int>(spec_.worker_port.size());
    while (st_->slots_received < slot_count_) {
      std::uint64_t got_this_sweep = 0;
      for (int w = 0; w < n && st_->slots_received < slot_count_; ++w) got_this_sweep += poll(w);
      ++st_->sweeps;
      if (got_this_sweep == 0 && st_->slots_received < slot_count_) ctx_.wait_until(ctx_.timer() + pause);
    }
    if (spec_.frame_store && st_->pixels_written != pixel_count_)
      throw runtime::RuntimeError(ctx_.name() + ": every slot arrived but " +
                                  std::to_string(pixel_count_ - st_->pixels_written) + " pixels were not written");
    st_->end_ps = st_->finished_ps = ctx_.now_ps();
    st_->finished = true;
  }

 private:
  void program(std::uint8_t op, int a, int b) {
    const std::uint8_t bytes[3] = {op, static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b)};
    ctx_.out(*spec_.config_out, bytes, 3);
  }

  // One visit: join the display's link to worker w's, ask until a reply is short, part.
  std::uint64_t poll(int w) {
    const int port = spec_.worker_port[static_cast<std::size_t>(w)];
    program(1, spec_.display_port, port);  // C004 link pair
    std::uint64_t got = 0;
    for (;;) {
      const std::uint32_t max = spec_.max_per_poll;
      ctx_.out(*spec_.data_out, max);
      std::uint32_t count;
      ctx_.in(*spec_.data_in, count);
      ++st_->polls;
      if (count > max) throw runtime::RuntimeError(ctx_.name() + ": worker sent too many slots");
      if (count) ctx_.in(*spec_.data_in, buf_.data(), count * sizeof(SlotValue));
      st_->bytes += 8 + count * sizeof(SlotValue);
      for (std::uint32_t i = 0; i < count; ++i) take(buf_[i]);
      got += count;
      ctx_.charge_cycles(20 + 10 * static_cast<std::uint64_t>(count));
      flush_pixels();
      if (count < max) break;
    }
    program(6, spec_.display_port, port);  // C004 disconnect pair
    return got;
  }

  void take(const SlotValue& v) {
    if (v.slot >= slot_count_ || seen_[v.slot])
      throw runtime::RuntimeError(ctx_.name() + ": bad or repeated slot " + std::to_string(v.slot));
    seen_[v.slot] = 1;
    st_->frame[v.slot] = v.rgb;
    ++st_->slots_received;
    std::uint32_t idx[4];
    for (int k = 0, m = pixels_of_slot(spec_.layout, v.slot, idx); k < m; ++k)
      if (--missing_[idx[k]] == 0) ready_.push_back(idx[k]);
  }

  // Resolve the pixels completed by this reply and write them as runs of consecutive
  // pixels, one frame-store write per run.
  void flush_pixels() {
    if (ready_.empty()) return;
    std::sort(ready_.begin(), ready_.end());
    const render::FilmLayout& l = spec_.layout;
    const double spp = l.samples_per_pixel();
    std::uint32_t idx[4];
    rgb_.clear();
    std::size_t run_start = 0;
    for (std::size_t i = 0; i < ready_.size(); ++i) {
      const std::uint32_t p = ready_[i];
      const int x = static_cast<int>(p % static_cast<std::uint32_t>(l.width));
      const int y = static_cast<int>(p / static_cast<std::uint32_t>(l.width));
      render::FixedRgb s;
      const int m = l.pixel_slots(x, y, idx);
      for (int k = 0; k < m; ++k) s += st_->frame[idx[k]];
      ctx_.charge(resolve_ops(m));
      rgb_.push_back(render::to_rgb8(s.r, spp));
      rgb_.push_back(render::to_rgb8(s.g, spp));
      rgb_.push_back(render::to_rgb8(s.b, spp));
      const bool run_ends = i + 1 == ready_.size() || ready_[i + 1] != p + 1;
      if (run_ends) {
        const std::uint64_t n = i + 1 - run_start;
        if (spec_.frame_store) {
          spec_.frame_store->write_pixels(ctx_, ready_[run_start], rgb_.data() + 3 * run_start, n);
          ++st_->frame_writes;
        }
        st_->pixels_written += n;
        run_start = i + 1;
      }
    }
    ready_.clear();
  }

  runtime::Context& ctx_;
  const DisplaySpec& spec_;
  DisplayStats* st_;
  const std::uint32_t slot_count_;
  const std::uint64_t pixel_count_;
  std::vector<char> seen_;
  std::vector<std::uint8_t> missing_;  // slots still to come, per pixel
  std::vector<std::uint32_t> ready_;   // pixels completed by the current reply
  std::vector<std::uint8_t> rgb_;
  std::vector<SlotValue> buf_;
};

}  // namespace

void start_display(runtime::Processor& proc, const DisplaySpec& spec, DisplayStats* stats) {
  proc.spawn(runtime::Priority::high, spec.name + ".poll", [spec, stats](runtime::Context& ctx) {
    Display(ctx, spec, stats).run();
  });
}

}  // namespace transray::fw
