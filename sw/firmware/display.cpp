// The display transputer's program (programs.h, DisplaySpec): poll the workers in turn
// through the display switch and write each pixel into the frame store the moment it is
// known: as it arrives, resolved by its owner (pixel replies), or when the last of its
// slots' sums arrives (sums replies: SPD corners, or display.reply = sums).
#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "firmware/costs.h"
#include "firmware/programs.h"
#include "firmware/workspaces.h"

namespace transray::fw {

namespace {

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

// What the display's processes share: the slots and pixels still to come, and with sums
// replies the slot sums.  They run on one CPU, one at a time, and none waits while it
// holds a reply half taken, so they need no lock.
class PixelBook {
 public:
  PixelBook(const DisplaySpec& spec, DisplayStats* st)
      : spec_(spec), st_(st), reply_(reply_for(spec.reply, spec.layout)), slot_count_(spec.layout.slot_count()),
        pixel_count_(static_cast<std::uint64_t>(spec.layout.width) * static_cast<std::uint64_t>(spec.layout.height)) {
    st_->reply = reply_;
    seen_.assign(slot_count_, 0);
    rgb_of_.assign(3 * pixel_count_, 0);
    if (reply_ == DisplayReply::pixels) return;
    st_->frame.assign(slot_count_, {});
    missing_.assign(pixel_count_, 0);
    std::uint32_t idx[4];
    for (std::uint32_t s = 0; s < slot_count_; ++s)
      for (int k = 0, m = pixels_of_slot(spec.layout, s, idx); k < m; ++k) ++missing_[idx[k]];
  }

  DisplayReply reply() const { return reply_; }
  bool complete() const { return st_->slots_received == slot_count_; }

  // A slot's sum (sums replies): the pixels it completes are resolved at the next flush.
  void take(runtime::Context& ctx, const SlotValue& v) {
    arrived(ctx, v.slot);
    st_->frame[v.slot] = v.rgb;
    std::uint32_t idx[4];
    for (int k = 0, m = pixels_of_slot(spec_.layout, v.slot, idx); k < m; ++k)
      if (--missing_[idx[k]] == 0) ready_.push_back(idx[k]);
  }
  // A pixel its owner resolved (pixel replies): slot and pixel are one.
  void take(runtime::Context& ctx, const PixelValue& v) {
    const std::uint32_t p = v.pixel();
    arrived(ctx, p);
    std::copy(v.rgb(), v.rgb() + 3, rgb_of(p));
    ctx.charge(cost::store_pixel);
    ready_.push_back(p);
  }

  // Write the pixels completed by this reply as runs of consecutive pixels, one
  // frame-store write per run; with sums replies, resolve them first.
  void flush_pixels(runtime::Context& ctx) {
    if (ready_.empty()) return;
    std::sort(ready_.begin(), ready_.end());
    const render::FilmLayout& l = spec_.layout;
    const double spp = l.samples_per_pixel();
    std::uint32_t idx[4];
    if (reply_ == DisplayReply::sums) {
      for (const std::uint32_t p : ready_) {
        const int x = static_cast<int>(p % static_cast<std::uint32_t>(l.width));
        const int y = static_cast<int>(p / static_cast<std::uint32_t>(l.width));
        render::FixedRgb s;
        const int m = l.pixel_slots(x, y, idx);
        for (int k = 0; k < m; ++k) s += st_->frame[idx[k]];
        ctx.charge(cost::resolve_pixel(m));
        std::uint8_t* out = rgb_of(p);
        out[0] = render::to_rgb8(s.r, spp);
        out[1] = render::to_rgb8(s.g, spp);
        out[2] = render::to_rgb8(s.b, spp);
      }
    }
    run_.clear();
    std::size_t run_start = 0;
    for (std::size_t i = 0; i < ready_.size(); ++i) {
      const std::uint32_t p = ready_[i];
      run_.insert(run_.end(), rgb_of(p), rgb_of(p) + 3);
      const bool run_ends = i + 1 == ready_.size() || ready_[i + 1] != p + 1;
      if (run_ends) {
        const std::uint64_t n = i + 1 - run_start;
        if (spec_.frame_store) {
          spec_.frame_store->write_pixels(ctx, ready_[run_start], run_.data() + 3 * run_start, n);
          ++st_->frame_writes;
        }
        st_->pixels_written += n;
        run_start = i + 1;
      }
    }
    ready_.clear();
  }

  // The process that took the last slot ends the frame.
  void finish(runtime::Context& ctx) {
    if (st_->finished) return;
    if (spec_.frame_store && st_->pixels_written != pixel_count_)
      throw runtime::RuntimeError(ctx.name() + ": every slot arrived but " +
                                  std::to_string(pixel_count_ - st_->pixels_written) + " pixels were not written");
    st_->end_ps = st_->finished_ps = ctx.now_ps();
    st_->finished = true;
  }

 private:
  void arrived(runtime::Context& ctx, std::uint32_t slot) {
    if (slot >= slot_count_ || seen_[slot])
      throw runtime::RuntimeError(ctx.name() + ": bad or repeated slot " + std::to_string(slot));
    seen_[slot] = 1;
    ++st_->slots_received;
    st_->received_ps.push_back(ctx.now_ps());
  }
  std::uint8_t* rgb_of(std::uint32_t p) { return rgb_of_.data() + 3 * static_cast<std::size_t>(p); }

  const DisplaySpec& spec_;
  DisplayStats* st_;
  const DisplayReply reply_;
  const std::uint32_t slot_count_;
  const std::uint64_t pixel_count_;
  std::vector<char> seen_;
  std::vector<std::uint8_t> missing_;  // sums: slots still to come, per pixel
  std::vector<std::uint8_t> rgb_of_;   // every pixel's colour, 3 bytes each, once known
  std::vector<std::uint32_t> ready_;   // pixels completed by the current reply
  std::vector<std::uint8_t> run_;
};

// One data link's polling process: sweeps its share of the workers until every slot has
// arrived, pausing after a sweep that brought nothing.  `program` sends one switch
// command and returns once it is on the configuration link.
class Poller {
 public:
  using Program = std::function<void(runtime::Context&, const std::uint8_t (&)[3])>;
  Poller(runtime::Context& ctx, const DisplaySpec& spec, std::size_t link, PixelBook& frame, DisplayStats* st,
         Program program)
      : ctx_(ctx), spec_(spec), link_(spec.data[link]), first_(link), stride_(spec.data.size()), frame_(frame),
        st_(st), program_(std::move(program)) {
    if (frame.reply() == DisplayReply::pixels) pixels_.resize(spec.max_per_poll);
    else sums_.resize(spec.max_per_poll);
  }

  void run() {
    const runtime::Ticks pause = runtime::ticks_of(spec_.poll_seconds, ctx_.priority());
    const std::size_t n = spec_.worker_port.size();
    while (!frame_.complete()) {
      std::uint64_t got_this_sweep = 0;
      for (std::size_t w = first_; w < n && !frame_.complete(); w += stride_) got_this_sweep += poll(w);
      ++st_->sweeps;
      if (got_this_sweep == 0 && !frame_.complete()) ctx_.wait_until(ctx_.timer() + pause);
    }
    frame_.finish(ctx_);
  }

 private:
  void program(std::uint8_t op, int a, int b) {
    const std::uint8_t bytes[3] = {op, static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b)};
    program_(ctx_, bytes);
  }

  // One visit: join the data link to worker w's, ask until a reply is short, part.
  std::uint64_t poll(std::size_t w) {
    const int port = spec_.worker_port[w];
    program(1, link_.port, port);  // C004 link pair
    std::uint64_t got = 0;
    for (;;) {
      const std::uint32_t max = spec_.max_per_poll;
      ctx_.out(*link_.out, max);
      std::uint32_t count;
      ctx_.in(*link_.in, count);
      ++st_->polls;
      ++st_->polls_by_link[first_];
      if (count > max) throw runtime::RuntimeError(ctx_.name() + ": worker sent too many slots");
      if (frame_.reply() == DisplayReply::pixels) {
        if (count) ctx_.in(*link_.in, pixels_.data(), count * sizeof(PixelValue));
        for (std::uint32_t i = 0; i < count; ++i) frame_.take(ctx_, pixels_[i]);
      } else {
        if (count) ctx_.in(*link_.in, sums_.data(), count * sizeof(SlotValue));
        for (std::uint32_t i = 0; i < count; ++i) frame_.take(ctx_, sums_[i]);
      }
      st_->bytes += 8 + count * reply_value_bytes(frame_.reply());
      got += count;
      ctx_.charge_cycles(20 + 10 * static_cast<std::uint64_t>(count));
      frame_.flush_pixels(ctx_);
      if (count < max) break;
    }
    program(6, link_.port, port);  // C004 disconnect pair
    return got;
  }

  runtime::Context& ctx_;
  const DisplaySpec& spec_;
  const DisplayLink link_;
  const std::size_t first_, stride_;
  PixelBook& frame_;
  DisplayStats* st_;
  Program program_;
  std::vector<SlotValue> sums_;
  std::vector<PixelValue> pixels_;
};

}  // namespace

void start_display(runtime::Processor& proc, const DisplaySpec& spec, DisplayStats* stats) {
  if (spec.data.empty()) throw runtime::RuntimeError(spec.name + ": no data link to poll the workers over");
  struct Shared {
    DisplaySpec spec;
    PixelBook frame;
    Shared(const DisplaySpec& s, DisplayStats* st) : spec(s), frame(spec, st) {}
  };
  auto sh = std::make_shared<Shared>(spec, stats);
  stats->polls_by_link.assign(spec.data.size(), 0);
  if (spec.data.size() == 1) {  // the one poller owns the configuration link
    proc.spawn(runtime::Priority::high, spec.name + ".poll", [sh, stats](runtime::Context& ctx) {
      runtime::Channel* config = sh->spec.config_out;
      Poller(ctx, sh->spec, 0, sh->frame, stats, [config](runtime::Context& c, const std::uint8_t(&b)[3]) {
        c.out(*config, b, 3);
      }).run();
    }, workspace::control);
    return;
  }
  // Several pollers share the one configuration link: a process owns it and takes their
  // commands in turn (one writer a channel, as on the hardware), answering each once it
  // is sent.
  const std::size_t k = spec.data.size();
  std::vector<runtime::Channel*> req(k), ack(k);
  for (std::size_t i = 0; i < k; ++i) {
    req[i] = &proc.make_channel(spec.name + ".switch_req" + std::to_string(i));
    ack[i] = &proc.make_channel(spec.name + ".switch_ack" + std::to_string(i));
  }
  proc.spawn(runtime::Priority::high, spec.name + ".switch", [sh, req, ack](runtime::Context& ctx) {
    std::vector<runtime::Guard> g;
    for (runtime::Channel* r : req) g.push_back(runtime::Guard::input(*r));
    for (;;) {
      const std::size_t i = ctx.alt(g.data(), g.size());
      std::uint8_t b[3];
      ctx.in(*req[i], b, 3);
      ctx.out(*sh->spec.config_out, b, 3);
      const std::uint8_t done = 1;
      ctx.out(*ack[i], done);
    }
  }, workspace::small_server);
  // A data link with no worker to visit (more links than workers) gets no poller: one
  // would only pause and look again, and at a pause shorter than its own loop it would
  // never block, keeping the other (high-priority) pollers from ever running.
  const std::size_t pollers = std::min(k, spec.worker_port.size());
  for (std::size_t i = 0; i < pollers; ++i)
    proc.spawn(runtime::Priority::high, spec.name + ".poll" + std::to_string(i),
               [sh, stats, i, r = req[i], a = ack[i]](runtime::Context& ctx) {
                 Poller(ctx, sh->spec, i, sh->frame, stats, [r, a](runtime::Context& c, const std::uint8_t(&b)[3]) {
                   c.out(*r, b, 3);
                   std::uint8_t done;
                   c.in(*a, done);
                 }).run();
               },
               workspace::control);
}

}  // namespace transray::fw
