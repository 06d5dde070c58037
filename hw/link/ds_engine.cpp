#include "link/ds_engine.h"

#include <algorithm>

namespace transray::hw::link {

namespace {
constexpr std::uint64_t data_bits = 10, ctrl_bits = 4, null_bits = 8, fct_chars = 8;
}

ds_engine::ds_engine(const link_timing& t, const link_params& p)
    : tm_(t), eop_(p.ds_eop), cap_(fct_chars * p.ds_rx_buffer_fcts) {
  for (auto& s : d_) {
    s.credit = cap_;
    s.promised = cap_;
  }
}

void ds_engine::add_send(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t) {
  auto& s = d_[end];
  s.submitted += n;
  if (eop_) {
    s.eop_tx.push_back(s.submitted);
    s.eop_rx.push_back(s.submitted);
    s.submitted += 1;
  }
  if (s.submitted == s.started) {  // empty message, no EOP: done at once
    s.send_done_q.push_back({id, t});
  } else {
    s.sends.push_back({id, s.submitted, t});
  }
  wake(t);
}

void ds_engine::add_receive(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t,
                            step_output& out) {
  auto& s = d_[1 - end];
  s.requested += n;
  s.recvs.push_back({id, s.requested, t});
  consume(1 - end, t, out);
  wake(t);
}

void ds_engine::consume(unsigned d, std::uint64_t t, step_output& out) {
  auto& s = d_[d];
  for (;;) {
    if (s.consumed < s.arrived && !s.eop_rx.empty() && s.eop_rx.front() == s.consumed) {
      s.eop_rx.pop_front();
      ++s.consumed;
    } else if (s.consumed < s.arrived && s.requested > s.bytes_consumed) {
      ++s.consumed;
      ++s.bytes_consumed;
    } else {
      break;
    }
  }
  while (!s.recvs.empty() && s.recvs.front().end_pos <= s.bytes_consumed) {
    out.done.push_back({s.recvs.front().id, t});
    s.recvs.pop_front();
  }
  const std::uint64_t buffered = s.arrived - s.consumed;
  while (cap_ - buffered - s.promised >= fct_chars) {
    s.promised += fct_chars;
    ++s.fct_queued;
  }
}

bool ds_engine::sendable(unsigned w) const {
  return d_[1 - w].fct_queued > 0 || (d_[w].started < d_[w].submitted && d_[w].credit > 0);
}

// An idle wire is sending NULLs from idle_since_; what became sendable at t goes at the
// first NULL boundary after t (the decisions at t have been taken already).
void ds_engine::wake(std::uint64_t t) {
  const std::uint64_t null_ps = null_bits * tm_.bit_ps;
  for (unsigned w = 0; w < 2; ++w) {
    if (decision_[w] != never || !sendable(w)) continue;
    const std::uint64_t k = (t - idle_since_[w]) / null_ps + 1;
    decision_[w] = idle_since_[w] + k * null_ps;
  }
}

std::uint64_t ds_engine::next_time() const {
  std::uint64_t t = std::min(decision_[0], decision_[1]);
  for (const auto& s : d_) {
    if (!s.send_done_q.empty()) t = std::min(t, s.send_done_q.front().t);
    if (!s.fct_arrive_q.empty()) t = std::min(t, s.fct_arrive_q.front());
    if (!s.arrive_q.empty()) t = std::min(t, s.arrive_q.front().t);
  }
  return t;
}

// One instant: wire decisions first (they see the state from before t), then what
// arrives at t; anything that becomes sendable at t waits for a boundary after t.
void ds_engine::process(std::uint64_t t, step_output& out) {
  for (unsigned w = 0; w < 2; ++w) {
    if (decision_[w] != t) continue;
    auto& rev = d_[1 - w];
    auto& fwd = d_[w];
    std::uint64_t len = 0;
    if (rev.fct_queued > 0) {
      --rev.fct_queued;
      len = ctrl_bits;
      rev.fct_arrive_q.push_back(t + (len - 1) * tm_.bit_ps + tm_.prop_ps);
      ++fwd.st.fcts;
    } else if (fwd.started < fwd.submitted && fwd.credit > 0) {
      const bool eop = !fwd.eop_tx.empty() && fwd.eop_tx.front() == fwd.started;
      if (eop) fwd.eop_tx.pop_front();
      len = eop ? ctrl_bits : data_bits;
      --fwd.credit;
      ++fwd.started;
      fwd.stalled = false;
      fwd.arrive_q.push_back({t + (len - 1) * tm_.bit_ps + tm_.prop_ps, eop});
      if (eop) ++fwd.st.eops; else ++fwd.st.data_chars;
      while (!fwd.sends.empty() && fwd.sends.front().end_pos <= fwd.started) {
        fwd.send_done_q.push_back({fwd.sends.front().id, t + len * tm_.bit_ps});
        fwd.sends.pop_front();
      }
    }
    if (len == 0) {  // nothing to send: NULLs from now on
      if (fwd.started < fwd.submitted && !fwd.stalled) {
        fwd.stalled = true;
        ++fwd.st.credit_stalls;
      }
      decision_[w] = never;
      idle_since_[w] = t;
    } else {
      busy_until_[w] = t + len * tm_.bit_ps;
      decision_[w] = busy_until_[w];
      fwd.st.busy_ps += len * tm_.bit_ps;
      out.wire_started.push_back(w);
    }
  }
  for (unsigned d = 0; d < 2; ++d) {
    auto& s = d_[d];
    while (!s.send_done_q.empty() && s.send_done_q.front().t == t) {
      out.done.push_back(s.send_done_q.front());
      ++s.st.messages;
      s.send_done_q.pop_front();
    }
    while (!s.fct_arrive_q.empty() && s.fct_arrive_q.front() == t) {
      s.fct_arrive_q.pop_front();
      s.credit += fct_chars;
    }
    while (!s.arrive_q.empty() && s.arrive_q.front().t == t) {
      const bool eop = s.arrive_q.front().eop;
      s.arrive_q.pop_front();
      ++s.arrived;
      --s.promised;
      if (!eop) {
        ++s.st.bytes;
        s.st.last_delivery_ps = t;
      }
      const auto before = s.consumed;
      consume(d, t, out);
      if (!eop && s.consumed == before) out.buffered.push_back(1 - d);
    }
  }
  wake(t);
}

void ds_engine::prepare_input(std::uint64_t t) {
  step_output sink;
  for (std::uint64_t n = next_time(); n <= t; n = next_time()) process(n, sink);
}

void ds_engine::advance_before(std::uint64_t t) {
  step_output sink;
  for (std::uint64_t n = next_time(); n < t; n = next_time()) {
    sink.done.clear();
    sink.buffered.clear();
    sink.wire_started.clear();
    process(n, sink);
  }
}

std::size_t ds_engine::available(unsigned end) const {
  const auto& s = d_[1 - end];
  std::uint64_t eops = 0;
  for (auto e : s.eop_rx)
    if (e < s.arrived) ++eops;
  return static_cast<std::size_t>(s.arrived - s.consumed - eops);
}

}  // namespace transray::hw::link
