#include "link/os_engine.h"

#include <algorithm>

namespace transray::hw::link {

namespace {
constexpr std::uint64_t data_bits = 11, ack_bits = 2;
}

// Periods learned by periodic_jump, for every engine of this thread with the same timing.
// A jump rests on one fact: while every boundary is beyond skip_margin, the evolution from
// a state depends only on its window (skip_key) and the timing.  A period found on one
// link therefore holds wherever the window recurs, on any link with that timing: machine
// traffic repeats the same few both-way patterns (two headers crossing, a frame against a
// stream of credits) on hundreds of links, and each used to be found afresh, three data
// starts into every transfer (two to record the window, one to match it), which is often
// all of a short transfer.  A learned period is looked up by the cheap part of the window
// (quick_key), checked against the whole window, and jumped at the first data start.
namespace {
struct learned_period {
  std::uint64_t hash;  // of the timing and the cheap part (period_book)
  std::uint64_t timing[4];
  std::int64_t quick[6];
  small_vec<std::int64_t, 96> key;
  std::uint64_t dt;
  std::vector<std::uint64_t> per;     // counters' change per period
  small_vec<std::uint64_t, 24> dper;  // distances' decrease per period
  std::uint32_t never_mask;           // distances that were `never` (no such boundary)
  // How long before the data start each direction's last byte arrived (st.last_delivery_ps),
  // where one arrives every period: the only counter that is a time, and the window does
  // not hold it (an engine that just reached the pattern delivered its last byte whenever
  // it did; after a jumped period, the one it learned says when).
  std::uint64_t last_rel[2];
};

// Open addressing on the hash (a power-of-two table, linear probing): a lookup at every
// both-way data start, most of them misses, was a division and a list walk in
// std::unordered_map.
class period_book {
 public:
  static constexpr std::size_t capacity = 4096;  // patterns kept per thread (each ~1.2 KB)
  static std::uint64_t hash_timing(const link_timing& t) {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (std::uint64_t x : {t.bit_ps, t.prop_ps, t.ack_delay_ps, t.gap_ps}) h = mix(h ^ x);
    return h;
  }
  static std::uint64_t hash(std::uint64_t timing_hash, const std::int64_t (&q)[6]) {
    std::uint64_t h = timing_hash;
    for (auto x : q) h = mix(h ^ static_cast<std::uint64_t>(x));
    return h;
  }
  // The patterns filed under hash h (a run of the table), or none.
  template <class F>
  void for_each(std::uint64_t h, F&& f) const {
    if (n_ == 0) return;
    for (std::size_t i = h & (slots - 1);; i = (i + 1) & (slots - 1)) {
      const std::uint32_t e = slot_[i];
      if (e == 0) return;
      const learned_period& p = all_[e - 1];
      if (p.hash == h && f(p)) return;
    }
  }
  void add(learned_period&& p) {
    if (n_ >= capacity) return;
    bool dup = false;
    for_each(p.hash, [&](const learned_period& o) {
      dup = std::equal(o.timing, o.timing + 4, p.timing) && o.key == p.key;
      return dup;
    });
    if (dup) return;
    if (slot_.empty()) slot_.assign(slots, 0);
    std::size_t i = p.hash & (slots - 1);
    while (slot_[i] != 0) i = (i + 1) & (slots - 1);
    all_.push_back(std::move(p));
    slot_[i] = static_cast<std::uint32_t>(all_.size());
    ++n_;
  }

 private:
  static constexpr std::size_t slots = 2 * capacity;  // at most half full
  static std::uint64_t mix(std::uint64_t x) {
    x *= 0xff51afd7ed558ccdull;
    return x ^ (x >> 33);
  }
  std::vector<std::uint32_t> slot_;  // 1 + index into all_, 0 for an empty slot
  std::vector<learned_period> all_;
  std::size_t n_ = 0;
};

period_book& book() {
  thread_local period_book b;
  return b;
}

std::uint32_t never_mask_of(const small_vec<std::uint64_t, 24>& d) {
  std::uint32_t m = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i] == never) m |= 1u << i;
  return m;
}
}  // namespace

os_engine::os_engine(const link_timing& t)
    : tm_(t), seen_at_start_(t.prop_ps == 0 && t.ack_delay_ps > 0),
      timing_hash_(period_book::hash_timing(t)) {}

void os_engine::add_send(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t) {
  forget_probes();  // a period is only a period of autonomous evolution
  auto& s = d_[end];
  if (s.started == s.submitted) s.avail_since = t;
  s.submitted += n;
  s.sends.push_back({id, s.submitted, t});
}

void os_engine::add_receive(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t,
                            step_output& out) {
  forget_probes();
  auto& s = d_[1 - end];  // data for `end` travels in direction 1-end
  s.requested += n;
  s.recvs.push_back({id, s.requested, t});
  cover(1 - end);
  consume(1 - end, t, out);
}

// A pending ack may start once a receive() covers its byte: at the later of the ack delay
// after the start bit and the covering call.
void os_engine::cover(unsigned d) {
  auto& s = d_[d];
  if (s.t_seen == never || s.ack_ready_at != never || s.requested <= s.acks_sent) return;
  std::uint64_t t_cover = 0;
  for (const auto& r : s.recvs)
    if (r.end_pos > s.acks_sent) { t_cover = r.t_issue; break; }
  s.ack_ready_at = std::max(s.t_seen + tm_.ack_delay_ps, t_cover);
}

inline void os_engine::see_start_bit(unsigned d, std::uint64_t t) {
  auto& s = d_[d];
  ++s.seen;
  s.t_seen = t;
  s.ack_ready_at = never;
  cover(d);
}

void os_engine::consume(unsigned d, std::uint64_t t, step_output& out) {
  auto& s = d_[d];
  while (s.consumed < s.arrived && s.consumed < s.requested) {
    ++s.consumed;
    while (!s.recvs.empty() && s.recvs.front().end_pos <= s.consumed) {
      out.done.push_back({s.recvs.front().id, t});
      s.recvs.pop_front();
    }
  }
  // zero-length receives
  while (!s.recvs.empty() && s.recvs.front().end_pos <= s.consumed) {
    out.done.push_back({s.recvs.front().id, t});
    s.recvs.pop_front();
  }
}

// Both are on every step's path (next_time, process): inlined, they save a call each.
inline __attribute__((always_inline)) std::uint64_t os_engine::data_ready(unsigned d) const {
  const auto& s = d_[d];
  if (s.started >= s.submitted || s.awaiting_ack) return never;
  return std::max(s.next_data_ok, s.avail_since);
}

inline __attribute__((always_inline)) std::uint64_t os_engine::decision_time(unsigned w) const {
  std::uint64_t c = std::min(d_[1 - w].ack_ready_at, data_ready(w));
  return c == never ? never : std::max(c, busy_until_[w]);
}

std::uint64_t os_engine::next_time() const {
  std::uint64_t t = never;
  for (unsigned d = 0; d < 2; ++d) {
    const auto& s = d_[d];
    t = std::min(t, s.ack_arrival);
    if (!s.seen_q.empty()) t = std::min(t, s.seen_q.front());
    if (!s.arrive_q.empty()) t = std::min(t, s.arrive_q.front());
    t = std::min(t, decision_time(d));
  }
  return t;
}

// One pass handles every event at t that exists when it starts: the arrivals and seen
// bits (phases 1-3) only change what the wire decisions (phase 4) read, and a decision
// on one wire changes nothing the other wire's decision reads.  So another pass can find
// something only if a decision scheduled an event at t itself (zero propagation delay:
// the start bit is seen at once); the loop runs again only then (it used to run a
// second pass always, to find nothing: a third of the link model's steps).
void os_engine::process(std::uint64_t t, step_output& out) {
  for (;;) {
    bool again = false;
    for (unsigned d = 0; d < 2; ++d) {  // acks arriving at senders
      auto& s = d_[d];
      if (s.ack_arrival == t) {
        s.ack_arrival = never;
        s.awaiting_ack = false;
        ++s.acked;
        s.next_data_ok = t + tm_.gap_ps;
        while (!s.sends.empty() && s.sends.front().end_pos <= s.acked) {
          out.done.push_back({s.sends.front().id, t});
          ++s.st.messages;
          s.sends.pop_front();
        }
      }
    }
    for (unsigned d = 0; d < 2; ++d) {  // bytes arriving at receivers
      auto& s = d_[d];
      while (!s.arrive_q.empty() && s.arrive_q.front() == t) {
        s.arrive_q.pop_front();
        ++s.arrived;
        ++s.st.bytes;
        s.st.last_delivery_ps = t;
        const auto before = s.consumed;
        consume(d, t, out);
        if (s.consumed == before) out.buffered.push_back(1 - d);
      }
    }
    for (unsigned d = 0; d < 2 && !seen_at_start_; ++d) {  // start bits seen by receivers
      auto& s = d_[d];
      while (!s.seen_q.empty() && s.seen_q.front() == t) {
        s.seen_q.pop_front();
        see_start_bit(d, t);
      }
    }
    for (unsigned w = 0; w < 2; ++w) {  // wire decisions
      if (decision_time(w) != t) continue;
      auto& rev = d_[1 - w];  // ack for the reverse direction
      auto& fwd = d_[w];
      if (rev.ack_ready_at <= t) {
        rev.ack_ready_at = never;
        rev.t_seen = never;
        ++rev.acks_sent;
        rev.ack_arrival = t + ack_bits * tm_.bit_ps + tm_.prop_ps;
        again = again || rev.ack_arrival == t;
        busy_until_[w] = t + ack_bits * tm_.bit_ps;
        ++fwd.st.acks;
        fwd.st.busy_ps += ack_bits * tm_.bit_ps;
      } else {
        ++fwd.started;
        fwd.awaiting_ack = true;
        if (seen_at_start_) {
          see_start_bit(w, t);
        } else {
          fwd.seen_q.push_back(t + tm_.prop_ps);
          again = again || tm_.prop_ps == 0;
        }
        fwd.arrive_q.push_back(t + data_bits * tm_.bit_ps + tm_.prop_ps);
        again = again || fwd.arrive_q.back() == t;
        busy_until_[w] = t + data_bits * tm_.bit_ps;
        ++fwd.st.data_chars;
        fwd.st.busy_ps += data_bits * tm_.bit_ps;
      }
      out.wire_started.push_back(w);
    }
    if (!again) break;
  }
}

bool os_engine::steady_run(std::uint64_t now, run& r) const {
  if (reference_) return false;
  // steady_run_dir's first test, here: a run starts only where a data packet just started
  const std::uint64_t busy = now + data_bits * tm_.bit_ps;
  return (busy_until_[0] == busy && steady_run_dir(0, now, r)) ||
         (busy_until_[1] == busy && steady_run_dir(1, now, r));
}

// The state just after process(now) in which wire d started data packet k, checked field
// by field against the steady pattern; from it, one period P later the same state recurs
// with every counter one higher (see the derivation in docs/links.md), as long as packet
// k is covered by a receive (k < requested) and packet k+1 exists (k+1 < submitted).
bool os_engine::steady_run_dir(unsigned d, std::uint64_t now, run& r) const {
  const auto& f = d_[d];
  const auto& b = d_[1 - d];
  const std::uint64_t T = tm_.bit_ps, p = tm_.prop_ps, a = tm_.ack_delay_ps;
  if (a == 0) return false;  // the ack could then start at the very instant of the seen bit
  if (busy_until_[d] != now + data_bits * T) return false;
  // the reverse direction generates no event and no ack on wire d (first: in both-way
  // traffic, the common case at a data start, this is the test that fails)
  if (b.ack_arrival != never || !b.seen_q.empty() || !b.arrive_q.empty() ||
      b.ack_ready_at != never || data_ready(1 - d) != never)
    return false;
  if (busy_until_[1 - d] > now + p + a) return false;
  if (!f.awaiting_ack || f.started != f.acked + 1 || f.ack_arrival != never) return false;
  const std::uint64_t k = f.started - 1;
  const std::uint64_t P = std::max(data_bits * T, 2 * p + a + ack_bits * T + tm_.gap_ps);
  // packet k-1 is still in flight iff it takes longer than a period to arrive
  if (f.arrive_q.size() != (data_bits * T + p > P ? 2u : 1u)) return false;
  if (f.arrive_q.back() != now + data_bits * T + p) return false;
  if (f.arrive_q.size() == 2 && f.arrive_q.front() + P != f.arrive_q.back()) return false;
  if (f.arrived + f.arrive_q.size() != f.started || f.consumed != f.arrived) return false;
  if (f.acks_sent != k || f.requested < k) return false;
  if (p > 0) {
    if (f.seen_q.size() != 1 || f.seen_q.front() != now + p || f.seen != k ||
        f.t_seen != never || f.ack_ready_at != never)
      return false;
  } else {
    if (!f.seen_q.empty() || f.seen != k + 1 || f.t_seen != now ||
        f.ack_ready_at != (f.requested > k ? now + a : never))
      return false;
  }
  if (!f.recvs.empty() && f.recvs.back().t_issue > now) return false;
  r = {d, k, std::min(f.submitted - 1, f.requested), now, P};
  return true;
}

void os_engine::jump(const run& r, std::uint64_t j) {
  auto& f = d_[r.d];
  auto& b = d_[1 - r.d];
  const std::uint64_t T = tm_.bit_ps, p = tm_.prop_ps, a = tm_.ack_delay_ps;
  forget_probes();
  const std::uint64_t m = j - r.k, by = m * r.P, s_j = r.s(j);
  f.started += m;
  f.acked += m;
  f.arrived += m;
  f.consumed += m;
  f.seen += m;
  f.acks_sent += m;
  f.next_data_ok = s_j - r.P + 2 * p + a + ack_bits * T + tm_.gap_ps;  // after ack j-1
  for (auto& x : f.seen_q) x += by;
  for (auto& x : f.arrive_q) x += by;
  if (p == 0) {
    f.t_seen = s_j;
    f.ack_ready_at = f.requested > j ? s_j + a : never;
  }
  f.st.bytes += m;
  f.st.data_chars += m;
  f.st.busy_ps += m * data_bits * T;
  // packet arrived-1 (>= k-1) was the last to arrive
  f.st.last_delivery_ps = r.s_k + data_bits * T + p + (f.arrived - 1) * r.P - r.k * r.P;
  b.st.acks += m;  // acks for direction d are counted on wire 1-d
  b.st.busy_ps += m * ack_bits * T;
  busy_until_[r.d] = s_j + data_bits * T;
  busy_until_[1 - r.d] = s_j - r.P + p + a + ack_bits * T;
  while (!f.sends.empty() && f.sends.front().end_pos <= f.acked) {
    ++f.st.messages;
    f.sends.pop_front();
  }
  while (!f.recvs.empty() && f.recvs.front().end_pos <= f.consumed) f.recvs.pop_front();
  closed_form_bytes_ += m;
}

// The run's last event: packet `last` arriving, and its ack arriving if it is covered (a
// packet before it is acked before it starts).  Start bits seen at the packet start.
std::uint64_t os_engine::run_end(const run& r) const {
  const std::uint64_t T = tm_.bit_ps, a = tm_.ack_delay_ps, s_l = r.s(r.last);
  const std::uint64_t arrival = s_l + data_bits * T;
  return r.last < d_[r.d].requested ? std::max(arrival, s_l + a + ack_bits * T) : arrival;
}

// The state once every event of the run has been processed, in closed form (the catch-up
// after a forecast stepped the run's last packets one event at a time: two or three
// steps an input).  Start bits are seen at the packet start (seen_at_start_: p = 0, a > 0),
// so at s_k only packet k is in flight (P >= 11T), each packet j's ack starts at s_j + a
// (the previous ack ended by then) if it is covered, and the last packet, `last`, is
// either the end of the data (all covered) or packet `requested`, which arrives with no
// receive to take it and waits for its ack.
void os_engine::finish_run(const run& r) {
  auto& f = d_[r.d];
  auto& b = d_[1 - r.d];
  const std::uint64_t T = tm_.bit_ps, a = tm_.ack_delay_ps, L = r.last, s_l = r.s(L);
  const bool covered = L < f.requested;
  forget_probes();
  const std::uint64_t packets = L + 1 - f.started;  // started after s_k
  const std::uint64_t acks = (covered ? L + 1 : L) - f.acks_sent;
  f.started = f.seen = L + 1;
  f.st.data_chars += packets;
  f.st.busy_ps += packets * data_bits * T;
  f.st.bytes += L + 1 - f.arrived;
  f.arrived = L + 1;
  f.consumed = std::min(f.arrived, f.requested);
  f.acks_sent += acks;
  f.acked = f.acks_sent;
  b.st.acks += acks;  // acks for direction d are counted on wire 1-d
  b.st.busy_ps += acks * ack_bits * T;
  f.seen_q.clear();
  f.arrive_q.clear();
  f.ack_arrival = never;
  f.ack_ready_at = never;
  f.awaiting_ack = !covered;
  f.t_seen = covered ? never : s_l;
  f.st.last_delivery_ps = s_l + data_bits * T;
  busy_until_[r.d] = s_l + data_bits * T;
  // the last ack: packet last's, or packet last-1's (before s_l) if last is not covered;
  // with last = k uncovered, packet k-1's, before the run, already in the state
  const std::uint64_t s_acked = covered ? s_l : s_l - r.P;
  if (covered || L > r.k) {
    f.next_data_ok = s_acked + a + ack_bits * T + tm_.gap_ps;
    busy_until_[1 - r.d] = s_acked + a + ack_bits * T;
  }
  while (!f.sends.empty() && f.sends.front().end_pos <= f.acked) {
    ++f.st.messages;
    f.sends.pop_front();
  }
  while (!f.recvs.empty() && f.recvs.front().end_pos <= f.consumed) f.recvs.pop_front();
  closed_form_bytes_ += L - r.k;
}

// Periods between consecutive data starts on one wire.  Equal windows at two such
// instants, with no input in between (add_send/add_receive forget the probes), mean the
// evolution from the second is the evolution from the first shifted by dt, with every
// counter higher by its change over the period, until a boundary comes within
// skip_margin (the argument of cycle_skipper, docs/links.md section 5).  Probing only at
// data starts finds a both-way stream's period after two packets, with no hash map.
// The general skipper snapshots only at data-packet starts: any steady pattern that moves
// data has them, and a snapshot (hashed, allocated) at every step of traffic that never
// repeats was the largest cost of the message fidelity in machine runs.
// A data packet started on a wire at now: steady_run, periodic_jump and (through
// data_started) the skipper all need one, and each tests this first.
bool os_engine::data_start_at(std::uint64_t now) const {
  const std::uint64_t b = now + data_bits * tm_.bit_ps;
  return busy_until_[0] == b || busy_until_[1] == b;
}

bool os_engine::data_started(std::uint64_t now) const {
  for (unsigned w = 0; w < 2; ++w)
    if (busy_until_[w] == now + data_bits * tm_.bit_ps && d_[w].awaiting_ack) return true;
  return false;
}

void os_engine::quick_key(std::int64_t (&q)[6], std::uint64_t now) const {
  for (unsigned d = 0; d < 2; ++d) {
    const auto& s = d_[d];
    q[3 * d] = rel_time(busy_until_[d], now, true);
    q[3 * d + 1] = rel_time(s.ack_arrival, now, false);
    q[3 * d + 2] = static_cast<std::int64_t>((s.started - s.acked) | (s.seen_q.size() << 8) |
                                             (s.arrive_q.size() << 16) |
                                             ((s.arrived - s.consumed) << 24));
  }
}


// A learned period for this state: its quick part and timing select the candidates, the
// distances say whether one period fits, and only then is the whole window compared.
bool os_engine::learned_jump(const std::int64_t (&q)[6], std::uint64_t now, std::uint64_t limit) {
  const std::uint64_t tmk[4] = {tm_.bit_ps, tm_.prop_ps, tm_.ack_delay_ps, tm_.gap_ps};
  const std::uint64_t h = period_book::hash(timing_hash_, q);
  bool have_dist = false, have_key = false, jumped = false;
  std::uint32_t nm = 0;
  book().for_each(h, [&](const learned_period& lp) {
    if (!std::equal(lp.quick, lp.quick + 6, q) || !std::equal(lp.timing, lp.timing + 4, tmk))
      return false;
    if (!have_dist) {
      w_.dist.clear();
      distances(w_.dist);
      nm = never_mask_of(w_.dist);
      have_dist = true;
    }
    if (lp.never_mask != nm) return false;
    w_.then.clear();
    for (std::size_t i = 0; i < w_.dist.size(); ++i)
      w_.then.push_back(w_.dist[i] == never ? never : w_.dist[i] + lp.dper[i]);
    const std::uint64_t m = periods_to_jump(now, lp.dt, limit, w_.dist, w_.then, skip_margin);
    if (m == 0 || m == never) return false;
    if (!have_key) {
      w_.key.clear();
      window(w_.key, now);
      have_key = true;
    }
    if (w_.key.overflow() || !(lp.key == w_.key)) return false;
    const std::uint64_t started = d_[0].started + d_[1].started;
    skip_apply(m, lp.per, lp.dt);
    for (unsigned d = 0; d < 2; ++d)
      if (lp.per[last_delivery_counter(d)] != 0)
        d_[d].st.last_delivery_ps = now + m * lp.dt - lp.last_rel[d];
    periodic_bytes_ += d_[0].started + d_[1].started - started;
    ++learned_jumps_;
    jumped = true;
    return true;
  });
  return jumped;
}

bool os_engine::periodic_jump(std::uint64_t now, std::uint64_t limit) {
  bool jumped = false;
  for (unsigned w = 0; w < 2 && !jumped; ++w) {
    if (busy_until_[w] != now + data_bits * tm_.bit_ps || d_[w].started == 0 ||
        !d_[w].awaiting_ack)
      continue;  // no data packet started on w at this instant
    // both directions busy: one-way runs are steady_run's, other patterns the skipper's
    const dir_state& b = d_[1 - w];
    if (b.started == b.submitted && !b.awaiting_ack) continue;
    // A cheap part of the window first: the full snapshot is only taken once it repeats
    // (machine traffic rarely repeats, and a full window per data start cost more than
    // the jumps saved there).  The most recent earlier data start whose cheap part
    // matches gets the full comparison; this data start takes the oldest slot.
    std::int64_t q[6];
    quick_key(q, now);
    if (learned_jump(q, now, limit)) return true;  // skip_apply forgot the probes
    probe* match = nullptr;  // an earlier start with the same cheap part and a snapshot
    bool quick_repeat = false;
    for (unsigned k = 1; k <= probe_depth; ++k) {
      probe& o = probe_[w][(probe_next_[w] + probe_depth - k) % probe_depth];
      if (!o.quick_valid || !std::equal(q, q + 6, o.quick)) continue;
      quick_repeat = true;
      if (o.valid) {
        match = &o;
        break;
      }
    }
    probe& pr = probe_[w][probe_next_[w]];
    probe_next_[w] = (probe_next_[w] + 1) % probe_depth;
    const bool reuse = match == &pr;  // the slot to be overwritten holds the match
    std::copy(q, q + 6, pr.quick);
    pr.quick_valid = true;
    if (!reuse) pr.valid = false;
    if (!quick_repeat) continue;
    w_.dist.clear();
    distances(w_.dist);
    std::uint64_t far = 0;  // no jump of 2+ periods unless some boundary is this far
    for (std::size_t i = 0; i < w_.dist.size(); ++i)
      if (w_.dist[i] != never && w_.dist[i] > far) far = w_.dist[i];
    if (far < skip_margin + 2) continue;
    // How far a jump against the snapshot could go depends on the distances alone: when
    // not one period fits (a boundary near, or the limit), the window is not worth
    // building, nor a snapshot that later starts would compare with (the distances only
    // shrink and the limit stays, within one run), unless a boundary was crossed since
    // (a distance grew: a new pattern may start).  Not jumping is exact, only slower.
    const std::uint64_t dt = match ? now - match->t : 0;
    const std::uint64_t m = match ? periods_to_jump(now, dt, limit, w_.dist, match->d, skip_margin) : 0;
    if (match && (m == 0 || m == never)) {
      bool grew = false;
      for (std::size_t i = 0; i < w_.dist.size(); ++i) grew = grew || w_.dist[i] > match->d[i];
      if (!grew) continue;
    }
    // No earlier snapshot to compare with: a snapshot taken now is only worth it if a
    // later jump could use it, which needs every distance that moves to be at least
    // margin + 2 periods' worth now.  A distance this near its boundary is taken to move
    // (a zero one cannot): in the tail of a both-way transfer most snapshots were never
    // used.  Not jumping is exact, only slower.  (margin + 1, 3, 6, 12 measured: 3 best.)
    if (!match) {
      bool near = false;
      for (std::size_t i = 0; i < w_.dist.size(); ++i)
        near = near || (w_.dist[i] != 0 && w_.dist[i] <= skip_margin + 3);
      if (near) continue;
    }
    w_.key.clear();
    window(w_.key, now);
    if (w_.key.overflow()) continue;  // too much in flight to be a steady stream
    if (match && match->key == w_.key) {
      if (m > 0 && m != never) {
        w_.c.clear();
        counters(w_.c);
        w_.per.resize(w_.c.size());
        for (std::size_t i = 0; i < w_.c.size(); ++i) w_.per[i] = w_.c[i] - match->c[i];
        learn(q, now, dt, match->d);
        const std::uint64_t started = d_[0].started + d_[1].started;
        skip_apply(m, w_.per, dt);
        periodic_bytes_ += d_[0].started + d_[1].started - started;
        ++detected_jumps_;
        jumped = true;  // skip_apply forgot the probes
      }
    }
    if (!jumped) {
      pr.valid = true;
      pr.t = now;
      pr.key = w_.key;
      pr.d = w_.dist;
      pr.c.clear();
      counters(pr.c);
    }
  }
  return jumped;
}

// Called with w_.key, w_.dist and w_.per holding this data start's window, distances and
// the counters' change since the matching data start `dt` ago, whose distances were `then`.
void os_engine::learn(const std::int64_t (&q)[6], std::uint64_t now, std::uint64_t dt,
                      const small_vec<std::uint64_t, 24>& then) {
  learned_period lp;
  for (unsigned d = 0; d < 2; ++d) lp.last_rel[d] = now - d_[d].st.last_delivery_ps;
  lp.timing[0] = tm_.bit_ps;
  lp.timing[1] = tm_.prop_ps;
  lp.timing[2] = tm_.ack_delay_ps;
  lp.timing[3] = tm_.gap_ps;
  std::copy(q, q + 6, lp.quick);
  lp.key = w_.key;
  lp.dt = dt;
  lp.per = w_.per;
  for (std::size_t i = 0; i < w_.dist.size(); ++i) {
    if ((w_.dist[i] == never) != (then[i] == never)) return;  // not a steady boundary
    lp.dper.push_back(w_.dist[i] == never ? 0 : then[i] - w_.dist[i]);
  }
  lp.never_mask = never_mask_of(w_.dist);
  lp.hash = period_book::hash(timing_hash_, q);
  book().add(std::move(lp));
}

// A steady run found at now, taken as far as advance_before(t) would step it: to its end
// in closed form if that is before t, else to its last packet start before t.
void os_engine::run_until(const run& r, std::uint64_t now, std::uint64_t t) {
  if (seen_at_start_ && run_end(r) < t) return finish_run(r);
  const std::uint64_t j = std::min(r.last, r.k + (t - 1 - now) / r.P);
  if (j > r.k) jump(r, j);
}

void os_engine::after_process(std::uint64_t now, std::uint64_t t, cycle_skipper<os_engine>& sk) {
  if (!data_start_at(now)) return;  // what each of the three below tests first
  run r;
  if (steady_run(now, r)) {
    run_until(r, now, t);
  } else if (!reference_) {
    if (!periodic_jump(now, t) && data_started(now)) sk.after_step(*this, now, t);
  }
}

void os_engine::advance_before(std::uint64_t t) {
  cycle_skipper<os_engine> sk;
  for (std::uint64_t now = next_time(); now < t; now = next_time()) {
    w_.tmp.clear();
    process(now, w_.tmp);
    after_process(now, t, sk);
  }
}

void os_engine::prepare_input_from(os_engine& f, std::uint64_t t) {
  if (!f.forecast_reaches(t)) return advance_before(t);
  f.take_over(*this, t);
  *this = f;
}

void os_engine::take_over(const os_engine& old, std::uint64_t t) {
  const std::uint64_t stop = forecast_stop_;
  // This copy counted its closed-form completions, which the state has not jumped yet;
  // its periodic jumps are part of the state.
  closed_form_bytes_ = old.closed_form_bytes_;
  adoptions_ = old.adoptions_ + 1;
  forget_probes();  // they describe the forecast's path to this state
  forecast_stop_ = never;
  // Returned at a steady run: finish that instant as advance_before would (the run it
  // found, jumped).  Ran out of events: the instant was finished (nothing can follow it).
  if (forecast_steady_) run_until(forecast_run_, stop, t);
  forecast_steady_ = false;
  advance_before(t);
}

// Completion times in a steady run, from packet k on (packets j in [k, last] start at
// s_j): a send ending with packet e-1 is done when its ack arrives, s_{e-1} + 2p + a + 2T,
// if that packet is covered; a receive ending with packet e-1 when it arrives,
// s_{e-1} + 11T + p.  Packet `requested`, if it is sent, arrives with nobody receiving it.
void os_engine::forecast(forecast_sink& out) {
  cycle_skipper<os_engine> sk;
  const std::uint64_t T = tm_.bit_ps, p = tm_.prop_ps, a = tm_.ack_delay_ps;
  run r;
  forecast_stop_ = never;
  forecast_steady_ = false;
  for (std::uint64_t now = next_time(); now != never; now = next_time()) {
    w_.tmp.clear();
    process(now, w_.tmp);
    forecast_stop_ = now;
    for (const auto& c : w_.tmp.done) out.done.push_back(c);
    for (unsigned e : w_.tmp.buffered) out.buffered(e, now);
    if (!data_start_at(now)) continue;  // what each of the three below tests first
    if (steady_run(now, r)) {
      const auto& f = d_[r.d];
      for (const auto& s : f.sends) {
        const std::uint64_t e = s.end_pos - 1;
        if (e > r.last || e >= f.requested) break;
        out.done.push_back({s.id, r.s(e) + 2 * p + a + ack_bits * T});
      }
      for (const auto& c : f.recvs) {
        const std::uint64_t e = c.end_pos - 1;
        if (e > r.last) break;
        // e may be k-1, still in flight: s_{k-1} = s_k - P
        out.done.push_back({c.id, r.s_k + data_bits * T + p + e * r.P - r.k * r.P});
      }
      if (f.requested <= r.last) out.buffered(1 - r.d, r.s(f.requested) + data_bits * T + p);
      closed_form_bytes_ += r.last - r.k;
      forecast_steady_ = true;
      forecast_run_ = r;
      return;  // after the run both directions are quiescent
    }
    if (!reference_ && !periodic_jump(now, never) && data_started(now))
      sk.after_step(*this, now, never);
  }
}

template <class K>
void os_engine::window(K& k, std::uint64_t now) const {
  for (const auto& s : d_) {
    k.push_back(static_cast<std::int64_t>(s.started - s.acked));
    k.push_back(s.awaiting_ack);
    k.push_back(s.started < s.submitted);
    k.push_back(s.requested > s.consumed);
    k.push_back(s.requested > s.acks_sent);
    k.push_back(rel_time(s.next_data_ok, now, true));
    k.push_back(rel_time(s.avail_since, now, true));
    k.push_back(rel_time(s.ack_arrival, now, false));
    k.push_back(static_cast<std::int64_t>(s.seen_q.size()));
    for (auto x : s.seen_q) k.push_back(rel_time(x, now, false));
    k.push_back(static_cast<std::int64_t>(s.arrive_q.size()));
    for (auto x : s.arrive_q) k.push_back(rel_time(x, now, false));
    k.push_back(static_cast<std::int64_t>(s.arrived - s.consumed));
    k.push_back(static_cast<std::int64_t>(s.seen - s.acks_sent));
    k.push_back(static_cast<std::int64_t>(s.acks_sent) - static_cast<std::int64_t>(s.consumed));
    // t_seen only matters through t_seen + ack delay, and not at all once that is past
    k.push_back(s.t_seen == never ? -1 : rel_time(s.t_seen + tm_.ack_delay_ps, now, true));
    k.push_back(rel_time(s.ack_ready_at, now, false));
  }
  for (auto b : busy_until_) k.push_back(rel_time(b, now, true));
}

// counters() per direction, in this order (skip_apply reads them the same way).
template <class C>
void os_engine::counters(C& c) const {
  for (const auto& s : d_)
    for (std::uint64_t x : {s.started, s.acked, s.arrived, s.consumed, s.seen, s.acks_sent,
                            s.st.bytes, s.st.busy_ps, s.st.data_chars, s.st.acks,
                            s.st.last_delivery_ps})
      c.push_back(x);
}

template <class D>
void os_engine::distances(D& d) const {
  for (const auto& s : d_) {
    d.push_back(s.submitted - s.started);
    d.push_back(s.sends.empty() ? never : s.sends.front().end_pos - s.acked);
    d.push_back(s.requested - std::min(s.requested, s.consumed));
    d.push_back(s.requested - std::min(s.requested, s.acks_sent));
    d.push_back(s.recvs.empty() ? never : s.recvs.front().end_pos - s.consumed);
  }
}

void os_engine::skip_key(std::vector<std::int64_t>& k, std::uint64_t now) const { window(k, now); }
void os_engine::skip_counters(std::vector<std::uint64_t>& c) const { counters(c); }
void os_engine::skip_distances(std::vector<std::uint64_t>& d) const { distances(d); }

void os_engine::skip_apply(std::uint64_t m, const std::vector<std::uint64_t>& per,
                           std::uint64_t dt) {
  forget_probes();  // their times and counters are from before the jump
  std::size_t i = 0;
  const std::uint64_t by = m * dt;
  for (auto& s : d_) {
    for (std::uint64_t* f : {&s.started, &s.acked, &s.arrived, &s.consumed, &s.seen,
                             &s.acks_sent, &s.st.bytes, &s.st.busy_ps, &s.st.data_chars,
                             &s.st.acks})
      *f += m * per[i++];
    // a time, not a count: it moves with the period if a byte arrived in it
    if (per[i++] != 0) s.st.last_delivery_ps += by;
    shift_time(s.next_data_ok, by);
    shift_time(s.avail_since, by);
    shift_time(s.ack_arrival, by);
    for (auto& x : s.seen_q) shift_time(x, by);
    for (auto& x : s.arrive_q) shift_time(x, by);
    shift_time(s.t_seen, by);
    shift_time(s.ack_ready_at, by);
    for (auto& r : s.sends) shift_time(r.t_issue, by);
    for (auto& r : s.recvs) shift_time(r.t_issue, by);
  }
  for (auto& b : busy_until_) shift_time(b, by);
}

std::size_t os_engine::available(unsigned end) const {
  const auto& s = d_[1 - end];
  return static_cast<std::size_t>(s.arrived - s.consumed);
}

}  // namespace transray::hw::link
