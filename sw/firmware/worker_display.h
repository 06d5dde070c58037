#pragma once
// The display process of a worker of either program (distributed or farm).
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/display_queue.h"
#include "firmware/programs.h"
#include "firmware/workspaces.h"

namespace transray::fw::detail {

// Answers the display: request = max slots wanted (u32); reply = count (u32) + values
// (display_queue.h: already in the reply's form).
inline void display_server(runtime::Context& ctx, runtime::Channel& in, runtime::Channel& out, DisplayQueue& q) {
  std::vector<std::uint8_t> bytes;
  for (;;) {
    std::uint32_t max;
    ctx.in(in, max);
    const std::uint32_t count = q.take(max, bytes);
    ctx.out(out, count);
    if (count) ctx.out(out, bytes.data(), bytes.size());
  }
}

// The display process of either program: it hands over the worker's finished slots
// (`for_display`, filled by the mux or the farm's collector) in the order they finished.
template <class State>
void spawn_display(runtime::Processor& proc, const std::shared_ptr<State>& s) {
  if (!s->spec.display_in || !s->spec.display_out) return;
  proc.spawn(runtime::Priority::high, s->spec.name + ".display", [s](runtime::Context& ctx) {
    display_server(ctx, *s->spec.display_in, *s->spec.display_out, s->for_display);
  }, workspace::small_server);
}

}  // namespace transray::fw::detail
