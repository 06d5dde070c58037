#include "link/os_engine.h"

#include <algorithm>

namespace transray::hw::link {

namespace {
constexpr std::uint64_t data_bits = 11, ack_bits = 2;
}

os_engine::os_engine(const link_timing& t) : tm_(t) {}

void os_engine::add_send(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t) {
  auto& s = d_[end];
  if (s.started == s.submitted) s.avail_since = t;
  s.submitted += n;
  s.sends.push_back({id, s.submitted, t});
}

void os_engine::add_receive(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t,
                            step_output& out) {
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

std::uint64_t os_engine::data_ready(unsigned d) const {
  const auto& s = d_[d];
  if (s.started >= s.submitted || s.awaiting_ack) return never;
  return std::max(s.next_data_ok, s.avail_since);
}

std::uint64_t os_engine::decision_time(unsigned w) const {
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

void os_engine::process(std::uint64_t t, step_output& out) {
  for (;;) {
    bool any = false;
    for (unsigned d = 0; d < 2; ++d) {  // acks arriving at senders
      auto& s = d_[d];
      if (s.ack_arrival == t) {
        any = true;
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
        any = true;
        s.arrive_q.pop_front();
        ++s.arrived;
        ++s.st.bytes;
        s.st.last_delivery_ps = t;
        const auto before = s.consumed;
        consume(d, t, out);
        if (s.consumed == before) out.buffered.push_back(1 - d);
      }
    }
    for (unsigned d = 0; d < 2; ++d) {  // start bits seen by receivers
      auto& s = d_[d];
      while (!s.seen_q.empty() && s.seen_q.front() == t) {
        any = true;
        s.seen_q.pop_front();
        ++s.seen;
        s.t_seen = t;
        s.ack_ready_at = never;
        cover(d);
      }
    }
    for (unsigned w = 0; w < 2; ++w) {  // wire decisions
      if (decision_time(w) != t) continue;
      any = true;
      auto& rev = d_[1 - w];  // ack for the reverse direction
      auto& fwd = d_[w];
      if (rev.ack_ready_at <= t) {
        rev.ack_ready_at = never;
        rev.t_seen = never;
        ++rev.acks_sent;
        rev.ack_arrival = t + ack_bits * tm_.bit_ps + tm_.prop_ps;
        busy_until_[w] = t + ack_bits * tm_.bit_ps;
        ++fwd.st.acks;
        fwd.st.busy_ps += ack_bits * tm_.bit_ps;
      } else {
        ++fwd.started;
        fwd.awaiting_ack = true;
        fwd.seen_q.push_back(t + tm_.prop_ps);
        fwd.arrive_q.push_back(t + data_bits * tm_.bit_ps + tm_.prop_ps);
        busy_until_[w] = t + data_bits * tm_.bit_ps;
        ++fwd.st.data_chars;
        fwd.st.busy_ps += data_bits * tm_.bit_ps;
      }
      out.wire_started.push_back(w);
    }
    if (!any) break;
  }
}

void os_engine::advance_before(std::uint64_t t) {
  run_engine(*this, t, true, [](std::uint64_t, const step_output&) {});
}

void os_engine::skip_key(std::vector<std::int64_t>& k, std::uint64_t now) const {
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

void os_engine::skip_counters(std::vector<std::uint64_t>& c) const {
  for (const auto& s : d_) {
    c.insert(c.end(), {s.started, s.acked, s.arrived, s.consumed, s.seen, s.acks_sent,
                       s.st.bytes, s.st.busy_ps, s.st.data_chars, s.st.acks,
                       s.st.last_delivery_ps});
  }
}

void os_engine::skip_distances(std::vector<std::uint64_t>& d) const {
  for (const auto& s : d_) {
    d.push_back(s.submitted - s.started);
    d.push_back(s.sends.empty() ? never : s.sends.front().end_pos - s.acked);
    d.push_back(s.requested - std::min(s.requested, s.consumed));
    d.push_back(s.requested - std::min(s.requested, s.acks_sent));
    d.push_back(s.recvs.empty() ? never : s.recvs.front().end_pos - s.consumed);
  }
}

void os_engine::skip_apply(std::uint64_t m, const std::vector<std::uint64_t>& per,
                           std::uint64_t dt) {
  std::size_t i = 0;
  const std::uint64_t by = m * dt;
  for (auto& s : d_) {
    for (std::uint64_t* f : {&s.started, &s.acked, &s.arrived, &s.consumed, &s.seen,
                             &s.acks_sent, &s.st.bytes, &s.st.busy_ps, &s.st.data_chars,
                             &s.st.acks, &s.st.last_delivery_ps})
      *f += m * per[i++];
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
