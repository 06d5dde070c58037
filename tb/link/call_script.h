// Scripted calls on the two ends of one link engine, for the engine tests that compare a
// fast path against the same engine stepping every event (link_closed_form_test,
// link_ds_closed_form_test).  The driver plays the part of the calling processes: each
// end has a script of sends and receives, each issued a delay after the previous one of
// its kind finished; both engines see the same calls at the same times only as long as
// they agree, so any difference in a completion time shows up in `done`.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "link/engine_common.h"

namespace transray::hw::link::test {

struct call {
  std::uint64_t delay;  // after the previous call of this end and kind finished
  std::uint64_t n;
};

// One end and kind's progress through its script.
struct call_slot {
  std::size_t next = 0;
  std::uint64_t issue_at = never, id = 0, done_at = never;
  bool busy = false, immediate = false;  // immediate: finished within its own call
};
using call_slots = call_slot[2][2];

// Plays q[end][kind] (kind 0 send, 1 receive).  At each instant t the completions come
// first (appended to done[end][kind]), then the new calls in a fixed order (end 0 send,
// end 0 receive, end 1 ...).  For each, issue(end, kind, t, id, n, out) applies it and
// leaves in out.done the calls that finished at once; then refresh(slots) sets done_at
// of every busy slot that is not immediate (from a forecast).  before(t) runs before each
// instant, and once with t = never at the end.  Stops after max_steps instants.
template <class Issue, class Refresh, class Before>
void play_calls(const std::vector<call> (&q)[2][2], std::vector<std::uint64_t> (&done)[2][2], int max_steps,
                Issue&& issue, Refresh&& refresh, Before&& before) {
  call_slots s;
  for (unsigned end = 0; end < 2; ++end)
    for (unsigned k = 0; k < 2; ++k) s[end][k].issue_at = q[end][k].empty() ? never : q[end][k][0].delay;
  std::uint64_t next_id = 1;
  step_output out;
  for (int guard = 0; guard < max_steps; ++guard) {
    std::uint64_t t = never;
    for (auto& row : s)
      for (auto& sl : row) t = std::min(t, sl.busy ? sl.done_at : sl.issue_at);
    before(t);
    if (t == never) return;
    for (unsigned end = 0; end < 2; ++end)
      for (unsigned k = 0; k < 2; ++k) {
        call_slot& sl = s[end][k];
        if (!sl.busy || sl.done_at != t) continue;
        done[end][k].push_back(t);
        sl.busy = false;
        ++sl.next;
        sl.issue_at = sl.next < q[end][k].size() ? t + q[end][k][sl.next].delay : never;
      }
    for (unsigned end = 0; end < 2; ++end)
      for (unsigned k = 0; k < 2; ++k) {
        call_slot& sl = s[end][k];
        if (sl.busy || sl.issue_at != t) continue;
        sl.busy = true;
        sl.immediate = false;
        sl.id = next_id++;
        sl.done_at = never;
        out.clear();
        issue(end, k, t, sl.id, q[end][k][sl.next].n, out);
        for (const auto& c : out.done)  // finished at once (the bytes were buffered)
          for (auto& row : s)
            for (auto& x : row)
              if (x.busy && x.id == c.id) {
                x.done_at = c.t;
                x.immediate = true;
              }
        refresh(s);
      }
  }
}

// The call itself, as engine_link makes it (after its prepare_input).
template <class Engine>
void apply_call(Engine& e, unsigned end, unsigned kind, std::uint64_t t, std::uint64_t id, std::uint64_t n,
                step_output& out) {
  if (kind == 0)
    e.add_send(end, id, n, t);
  else
    e.add_receive(end, id, n, t, out);
}

// The forecast engine_link makes after every input, on a copy f of e; sets done_at of
// the busy, not immediate slots from its completions (never if it does not finish them).
template <class Engine>
void forecast_copy(const Engine& e, Engine& f, forecast_sink& sink, call_slots& s) {
  f = e;
  sink.clear();
  f.forecast(sink);
  for (auto& row : s)
    for (auto& sl : row) {
      if (!sl.busy || sl.immediate) continue;
      sl.done_at = never;
      for (const auto& c : sink.done)
        if (c.id == sl.id) sl.done_at = c.t;
    }
}

}  // namespace transray::hw::link::test
