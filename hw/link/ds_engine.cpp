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

void ds_engine::prepare_input(std::uint64_t t) { advance_before(t + 1); }

void ds_engine::prepare_input(std::uint64_t t, unsigned& buffered_now) {
  run_engine(*this, t + 1, true, tmp_, [&](std::uint64_t at, const step_output& o) {
    if (at == t)
      for (unsigned e : o.buffered) buffered_now |= 1u << e;
  });
}

void ds_engine::forecast(forecast_sink& out) {
  run_engine(*this, never, true, tmp_, [&](std::uint64_t t, const step_output& o) {
    for (const auto& c : o.done) out.done.push_back(c);
    for (unsigned e : o.buffered) out.buffered(e, t);
  });
}

void ds_engine::skip_key(std::vector<std::int64_t>& k, std::uint64_t now) const {
  const std::uint64_t null_ps = null_bits * tm_.bit_ps;
  for (const auto& s : d_) {
    k.push_back(static_cast<std::int64_t>(s.credit));
    k.push_back(static_cast<std::int64_t>(s.promised));
    k.push_back(static_cast<std::int64_t>(s.fct_queued));
    k.push_back(static_cast<std::int64_t>(s.arrived - s.consumed));
    k.push_back(s.stalled);
    k.push_back(s.started < s.submitted);
    k.push_back(s.requested > s.bytes_consumed);
    k.push_back(static_cast<std::int64_t>(s.arrive_q.size()));
    for (const auto& a : s.arrive_q) {
      k.push_back(rel_time(a.t, now, false));
      k.push_back(a.eop);
    }
    k.push_back(static_cast<std::int64_t>(s.fct_arrive_q.size()));
    for (auto x : s.fct_arrive_q) k.push_back(rel_time(x, now, false));
    k.push_back(static_cast<std::int64_t>(s.send_done_q.size()));
    for (const auto& c : s.send_done_q) k.push_back(rel_time(c.t, now, false));
  }
  for (unsigned w = 0; w < 2; ++w) {
    k.push_back(rel_time(decision_[w], now, false));
    k.push_back(rel_time(busy_until_[w], now, true));
    k.push_back(decision_[w] == never ? static_cast<std::int64_t>((now - idle_since_[w]) % null_ps)
                                      : -1);
  }
}

void ds_engine::skip_counters(std::vector<std::uint64_t>& c) const {
  for (const auto& s : d_) {
    c.insert(c.end(), {s.started, s.arrived, s.consumed, s.bytes_consumed, s.st.bytes,
                       s.st.busy_ps, s.st.data_chars, s.st.fcts, s.st.eops,
                       s.st.credit_stalls, s.st.last_delivery_ps});
  }
}

void ds_engine::skip_distances(std::vector<std::uint64_t>& d) const {
  for (const auto& s : d_) {
    d.push_back(s.submitted - s.started);
    d.push_back(s.eop_tx.empty() ? never : s.eop_tx.front() - s.started);
    d.push_back(s.eop_rx.empty() ? never : s.eop_rx.front() - s.consumed);
    d.push_back(s.sends.empty() ? never : s.sends.front().end_pos - s.started);
    d.push_back(s.requested - std::min(s.requested, s.bytes_consumed));
    d.push_back(s.recvs.empty() ? never : s.recvs.front().end_pos - s.bytes_consumed);
  }
}

void ds_engine::skip_apply(std::uint64_t m, const std::vector<std::uint64_t>& per,
                           std::uint64_t dt) {
  std::size_t i = 0;
  const std::uint64_t by = m * dt;
  for (auto& s : d_) {
    for (std::uint64_t* f : {&s.started, &s.arrived, &s.consumed, &s.bytes_consumed,
                             &s.st.bytes, &s.st.busy_ps, &s.st.data_chars, &s.st.fcts,
                             &s.st.eops, &s.st.credit_stalls})
      *f += m * per[i++];
    // a time, not a count: it moves with the period if a byte arrived in it
    if (per[i++] != 0) s.st.last_delivery_ps += by;
    for (auto& r : s.sends) shift_time(r.t_issue, by);
    for (auto& r : s.recvs) shift_time(r.t_issue, by);
    for (auto& c : s.send_done_q) shift_time(c.t, by);
    for (auto& x : s.fct_arrive_q) shift_time(x, by);
    for (auto& a : s.arrive_q) shift_time(a.t, by);
  }
  for (unsigned w = 0; w < 2; ++w) {
    shift_time(busy_until_[w], by);
    shift_time(decision_[w], by);
    shift_time(idle_since_[w], by);
  }
}

void ds_engine::advance_before(std::uint64_t t) {
  run_engine(*this, t, true, tmp_, [](std::uint64_t, const step_output&) {});
}

std::size_t ds_engine::available(unsigned end) const {
  const auto& s = d_[1 - end];
  std::uint64_t eops = 0;
  for (auto e : s.eop_rx)
    if (e < s.arrived) ++eops;
  return static_cast<std::size_t>(s.arrived - s.consumed - eops);
}

}  // namespace transray::hw::link
