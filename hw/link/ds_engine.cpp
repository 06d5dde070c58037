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
      char_start_[w] = t;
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
  jump_report r;
  r.buffered_at = &buffered_now;
  r.at = t;
  run(t + 1, r, [&](std::uint64_t at, const step_output& o) {
    if (at == t)
      for (unsigned e : o.buffered) buffered_now |= 1u << e;
  });
}

void ds_engine::forecast(forecast_sink& out) {
  jump_report r;
  r.sink = &out;
  run(never, r, [&](std::uint64_t t, const step_output& o) {
    for (const auto& c : o.done) out.done.push_back(c);
    for (unsigned e : o.buffered) out.buffered(e, t);
  });
}

template <class F>
void ds_engine::run(std::uint64_t limit, const jump_report& rep, F&& on_step) {
  for (bool again = true; again;) {
    again = false;
    // a fresh skipper after a jump: its snapshots are from before it
    cycle_skipper<ds_engine> sk;
    for (std::uint64_t t = next_time(); t < limit; t = next_time()) {
      tmp_.clear();
      process(t, tmp_);
      on_step(t, tmp_);
      if (reference_) continue;
      const bool c0 = char_start_[0] == t, c1 = char_start_[1] == t;
      if (!c0 && !c1) continue;
      // The one-way jump costs about one FCT's planning per 8 characters, the period
      // skipper a few snapshots per jump of whole periods: long runs are the skipper's,
      // and the jump takes the last jump_max_chars (and every ray-sized message).
      auto short_run = [&](unsigned d) { return d_[d].submitted - d_[d].started <= jump_max_chars; };
      if ((c0 && short_run(0) && one_way_jump(0, t, limit, rep)) ||
          (c1 && short_run(1) && one_way_jump(1, t, limit, rep))) {
        again = true;
        break;
      }
      // The period skipper snapshots only where a character started (every steady
      // pattern has such instants; the steps between cost it a snapshot each for nothing).
      sk.after_step(*this, t, limit);
    }
  }
}

// The one-way run (docs/links.md, "Closed-form one-way DS runs").  Character k started on
// wire d at now = s_k; direction 1-d is quiescent.  Then, as long as the sender has
// credit at each decision:
//  - characters start back to back: s_{i+1} = s_i + len_i T (10 bits data, 4 EOP) and
//    arrive at a_i = s_i + (len_i - 1) T + p, where they are consumed at once up to x:
//    the first one no receive covers, or the first of all if a byte already waits at the
//    head of the buffer; from x on they wait in the buffer and queue no FCT;
//  - with u0 = cap - promised unpromised places now, the m-th FCT (m = 0, 1, ...) is
//    queued at the arrival of character arrived + 8 - u0 - 1 + 8m;
//  - wire 1-d carries only those FCTs: one queued at q before the end e of the previous
//    one starts at e, else at the first NULL boundary after q, e + ((q - e) / 8T + 1) 8T;
//    it is credited at the sender 3T + p after its start;
//  - character i has credit iff i - k <= credit + 8 * (FCTs credited before s_i).
// Everything up to the jump's target j is computed from these, per FCT, not per event.
bool ds_engine::one_way_jump(unsigned d, std::uint64_t now, std::uint64_t limit,
                             const jump_report& rep) {
  std::vector<completion>* done = rep.sink ? &rep.sink->done : nullptr;
  auto on_buffered = [&](unsigned e, std::uint64_t t) {
    if (rep.sink) rep.sink->buffered(e, t);
    if (rep.buffered_at && t == rep.at) *rep.buffered_at |= 1u << e;
  };
  auto& f = d_[d];
  auto& b = d_[1 - d];
  if (b.started != b.submitted || !b.arrive_q.empty() || !b.send_done_q.empty() ||
      b.fct_queued != 0)
    return false;
  if (f.arrived + f.arrive_q.size() != f.started || f.started == 0) return false;
  const std::uint64_t buffered0 = f.arrived - f.consumed;
  if (f.eop_rx.size() > 64 || cap_ < buffered0 + f.promised ||
      cap_ - buffered0 - f.promised >= fct_chars)
    return false;
  const std::uint64_t T = tm_.bit_ps, p = tm_.prop_ps, N = null_bits * T;
  const std::uint64_t k = f.started - 1, a0 = f.arrived, s1 = busy_until_[d];
  // EOP positions from the head of the buffer on (sorted; eop_rx holds every one not
  // consumed, eop_tx only those not started)
  auto& eops = w_.eops;
  eops.assign(f.eop_rx.begin(), f.eop_rx.end());
  // (one to three entries in practice: a scan beats a binary search)
  auto eops_below = [&](std::uint64_t x) {  // EOPs at positions < x
    std::uint64_t n = 0;
    while (n < eops.size() && eops[n] < x) ++n;
    return n;
  };
  auto is_eop = [&](std::uint64_t i) {
    for (auto e : eops)
      if (e >= i) return e == i;
    return false;
  };
  const std::uint64_t eops_k1 = eops_below(k + 1);
  auto s = [&](std::uint64_t i) {  // i > k
    return s1 + (i - k - 1) * data_bits * T - (eops_below(i) - eops_k1) * (data_bits - ctrl_bits) * T;
  };
  auto len = [&](std::uint64_t i) { return is_eop(i) ? ctrl_bits : data_bits; };
  auto a = [&](std::uint64_t i) {  // i >= a0
    if (i <= k) return f.arrive_q.begin()[i - a0].t;
    return s(i) + (len(i) - 1) * T + p;
  };
  // the data character that is the n-th (from 0) at or after position `from`
  auto nth_data = [&](std::uint64_t from, std::uint64_t n) {
    std::uint64_t x = from + n;
    for (auto e : eops)
      if (e >= from && e <= x) ++x;
      else if (e > x) break;
    return x;
  };
  // x: the first character not consumed at its arrival (a data character no receive
  // covers, or anything behind a byte waiting at the head of the buffer); it and all
  // after it wait in the buffer, and queue no FCT (the free places stay promised)
  std::uint64_t x = never;
  if (buffered0 > 0) {
    x = a0;
  } else {
    const std::uint64_t covered = f.requested - f.bytes_consumed;  // requested >= consumed
    if (covered < f.submitted) x = nth_data(a0, covered);
  }
  // the run's last character: submitted, and starting before limit
  std::uint64_t last = f.submitted - 1;
  if (last <= k || s(k + 1) >= limit) return false;
  if (s(last) >= limit) {  // binary search: the last character starting before limit
    std::uint64_t lo = k + 1, hi = last;  // s(lo) < limit <= s(hi)
    while (hi - lo > 1) {
      const std::uint64_t mid = lo + (hi - lo) / 2;
      (s(mid) < limit ? lo : hi) = mid;
    }
    last = lo;
  }
  // FCTs: the ones in flight to the sender, the ones queued, then new ones as needed
  auto& fc = w_.fcts;
  fc.clear();
  const std::uint64_t q0 = f.fct_queued, B0 = busy_until_[1 - d], D0 = decision_[1 - d];
  const bool busy = D0 != never && D0 == B0;
  if (q0 > 0 && D0 == never) return false;
  std::uint64_t e = busy ? B0 : idle_since_[1 - d];  // when wire 1-d is next free
  for (std::uint64_t i = 0; i < q0; ++i) {
    const std::uint64_t st = i == 0 ? D0 : e;
    fc.push_back({0, st, st + (ctrl_bits - 1) * T + p});
    e = st + ctrl_bits * T;
  }
  const std::uint64_t first_trigger = a0 + (fct_chars - (cap_ - buffered0 - f.promised)) - 1;
  std::uint64_t m_new = 0;  // new FCTs planned
  auto plan_next = [&](std::uint64_t upto_char, std::uint64_t upto_time) {
    const std::uint64_t c = first_trigger + fct_chars * m_new;
    if (c > upto_char || c >= x) return false;
    const std::uint64_t q = a(c);
    if (q > upto_time) return false;
    const std::uint64_t st = q < e ? e : e + ((q - e) / N + 1) * N;
    fc.push_back({q, st, st + (ctrl_bits - 1) * T + p});
    e = st + ctrl_bits * T;
    ++m_new;
    return true;
  };
  // credit: the first character without credit ends the run before it
  const std::uint64_t inflight = f.fct_arrive_q.size();
  std::uint64_t n_r = 0;  // credits counted (in flight first, then planned)
  for (;;) {
    const std::uint64_t i0 = k + f.credit + fct_chars * n_r + 1;
    if (i0 > last) break;
    std::uint64_t r;
    if (n_r < inflight) {
      r = f.fct_arrive_q.begin()[n_r];
    } else {
      const std::uint64_t idx = n_r - inflight;
      if (idx >= fc.size() && !plan_next(i0 - 1, never)) {
        last = i0 - 1;
        break;
      }
      r = fc[idx].r;
    }
    if (r < s(i0)) {
      ++n_r;
    } else {
      last = i0 - 1;
      break;
    }
  }
  if (last <= k) return false;
  const std::uint64_t j = last, S = s(j);
  while (plan_next(j, S)) {
  }
  // --- the state just after process(S) ---
  // arrivals up to S (monotone in i): a0 .. a0 + n_a - 1
  std::uint64_t n_a = 0;
  {
    // the first i with a(i) > S: from j down (only the characters in flight are past S,
    // a few unless the propagation is long), by bisection below that
    std::uint64_t hi = j + 1, step = 0;
    while (hi > a0 && a(hi - 1) > S && ++step < 8) --hi;
    if (hi > a0 && a(hi - 1) > S) {
      std::uint64_t lo = a0;  // a(i) > S for i >= hi; search [lo, hi)
      while (lo < hi) {
        const std::uint64_t mid = lo + (hi - lo) / 2;
        if (a(mid) <= S) lo = mid + 1;
        else hi = mid;
      }
    }
    n_a = hi - a0;
  }
  const std::uint64_t arrived = a0 + n_a;
  const std::uint64_t data_arrived = n_a - (eops_below(arrived) - eops_below(a0));
  const std::uint64_t consumed = buffered0 > 0 ? f.consumed : std::min(arrived, x);
  // bytes that arrived with nobody receiving them: the first and the last (a forecast
  // keeps the first, prepare_input looks for one at its own instant)
  if (arrived > x && (rep.sink || rep.buffered_at)) {
    const std::uint64_t first_b = nth_data(x, 0);
    if (first_b < arrived) {
      std::uint64_t last_b = arrived - 1;
      while (is_eop(last_b)) --last_b;
      on_buffered(1 - d, a(first_b));
      on_buffered(1 - d, a(last_b));
    }
  }
  // receives that end by then, at the arrival of their last byte
  const std::uint64_t bytes0 = f.bytes_consumed;
  if (buffered0 == 0) f.bytes_consumed += (consumed - a0) - (eops_below(consumed) - eops_below(a0));
  while (!f.recvs.empty() && f.recvs.front().end_pos <= f.bytes_consumed) {
    if (done) {
      const std::uint64_t pos = f.recvs.front().end_pos;
      const std::uint64_t at = pos > bytes0 ? a(nth_data(a0, pos - 1 - bytes0)) : now;
      done->push_back({f.recvs.front().id, at});
    }
    f.recvs.pop_front();
  }
  if (data_arrived > 0) {
    std::uint64_t lastd = arrived - 1;
    while (is_eop(lastd)) --lastd;
    f.st.last_delivery_ps = a(lastd);
  }
  f.st.bytes += data_arrived;
  // the characters still in flight (a() reads the old queue: build the new one aside)
  {
    ring<arrival> q;
    for (std::uint64_t i = arrived; i <= j; ++i) q.push_back({a(i), is_eop(i)});
    f.arrive_q = q;
  }
  while (!f.eop_rx.empty() && f.eop_rx.front() < consumed) f.eop_rx.pop_front();
  const std::uint64_t new_eops = eops_below(j + 1) - eops_k1;  // among k+1 .. j
  f.arrived = arrived;
  f.consumed = consumed;
  // FCTs: queued (at the receiver) by S, started by S, credited by S
  std::uint64_t started_f = 0, queued_new = 0;
  for (const auto& x : fc) {
    if (x.f <= S) ++started_f;
    if (x.q != 0 && x.q <= S) ++queued_new;  // q == 0: queued before now
  }
  f.promised = f.promised - n_a + fct_chars * queued_new;
  f.fct_queued = q0 + queued_new - started_f;
  std::uint64_t credited = 0;
  while (!f.fct_arrive_q.empty() && f.fct_arrive_q.front() <= S) {
    f.fct_arrive_q.pop_front();
    ++credited;
  }
  for (std::size_t i = 0; i < started_f; ++i) {
    if (fc[i].r <= S) ++credited;
    else f.fct_arrive_q.push_back(fc[i].r);
  }
  f.credit = f.credit - (j - k) + fct_chars * credited;
  // the sender: characters k+1 .. j started, the sends they end
  f.started = j + 1;
  while (!f.eop_tx.empty() && f.eop_tx.front() <= j) f.eop_tx.pop_front();
  while (!f.sends.empty() && f.sends.front().end_pos <= f.started) {
    const std::uint64_t last_c = f.sends.front().end_pos - 1;
    f.send_done_q.push_back({f.sends.front().id, last_c <= k ? s1 : s(last_c) + len(last_c) * T});
    f.sends.pop_front();
  }
  while (!f.send_done_q.empty() && f.send_done_q.front().t <= S) {
    if (done) done->push_back(f.send_done_q.front());
    ++f.st.messages;
    f.send_done_q.pop_front();
  }
  const std::uint64_t end_j = S + len(j) * T;
  f.st.busy_ps += end_j - s1;
  f.st.eops += new_eops;
  f.st.data_chars += (j - k) - new_eops;
  busy_until_[d] = decision_[d] = end_j;
  char_start_[d] = S;
  // wire 1-d: the FCTs it started, and where its decisions stand at S
  b.st.fcts += started_f;
  b.st.busy_ps += started_f * ctrl_bits * T;
  std::uint64_t free_at = busy ? B0 : idle_since_[1 - d];
  if (started_f > 0) {
    free_at = fc[started_f - 1].f + ctrl_bits * T;
    busy_until_[1 - d] = free_at;
  }
  if ((started_f > 0 || busy) && free_at > S) {
    decision_[1 - d] = free_at;
  } else {
    idle_since_[1 - d] = free_at;
    const bool pending = started_f < fc.size() && fc[started_f].q <= S;
    decision_[1 - d] = pending ? fc[started_f].f : never;
  }
  // FCTs in flight to end 1-d (its credit; it has nothing to send)
  while (!b.fct_arrive_q.empty() && b.fct_arrive_q.front() <= S) {
    b.fct_arrive_q.pop_front();
    b.credit += fct_chars;
  }
  closed_form_chars_ += j - k;
  return true;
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
  run(t, jump_report{}, [](std::uint64_t, const step_output&) {});
}

std::size_t ds_engine::available(unsigned end) const {
  const auto& s = d_[1 - end];
  std::uint64_t eops = 0;
  for (auto e : s.eop_rx)
    if (e < s.arrived) ++eops;
  return static_cast<std::size_t>(s.arrived - s.consumed - eops);
}

}  // namespace transray::hw::link
