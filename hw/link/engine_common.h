#pragma once
// Types shared by the protocol engines (os_engine, ds_engine): plain C++ discrete-event
// models of a link's exact timing, integer ps, no SystemC.  The message and character
// fidelities drive an engine; the bit fidelity re-implements the same rules on wires.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "link/link_if.h"

namespace transray::hw::link {

constexpr std::uint64_t never = std::numeric_limits<std::uint64_t>::max();

// The rule of a periodic jump (cycle_skipper, os_engine::periodic_jump): how many whole
// periods of dt ps, from t, can be applied at once.  `now_d` are the distances of the
// counters to their next boundaries now, `then_d` one period earlier; none of the jumped
// periods may reach `limit` or bring a distance within `margin` of its boundary, and 0
// if a boundary was crossed inside the period (a distance grew).
template <class Now, class Then>
std::uint64_t periods_to_jump(std::uint64_t t, std::uint64_t dt, std::uint64_t limit, const Now& now_d,
                              const Then& then_d, std::uint64_t margin) {
  std::uint64_t m = dt == 0 ? 0 : (limit == never ? never : (limit - 1 - t) / dt);
  for (std::size_t i = 0; i < now_d.size() && m > 0; ++i) {
    if (now_d[i] > then_d[i]) return 0;
    const std::uint64_t per = then_d[i] - now_d[i];
    if (per == 0) continue;
    m = std::min(m, now_d[i] > margin ? (now_d[i] - margin) / per : 0);
  }
  return m;
}

// FIFO on a vector: pop_front moves a head index, the storage is reused once empty, and
// copy-assignment reuses capacity (engines are copied for forecasts on the hot path, so
// std::deque's per-copy block allocations showed up in profiles).
template <class T>
class ring {
 public:
  ring() = default;
  ring(ring&&) noexcept = default;
  ring& operator=(ring&&) noexcept = default;
  ring(const ring& o) : v_(o.begin(), o.end()) {}
  ring& operator=(const ring& o) {  // the live part only (head_ may be 64+ deep)
    if (this != &o) {
      v_.assign(o.begin(), o.end());
      head_ = 0;
    }
    return *this;
  }
  bool empty() const { return head_ == v_.size(); }
  std::size_t size() const { return v_.size() - head_; }
  T& front() { return v_[head_]; }
  const T& front() const { return v_[head_]; }
  T& back() { return v_.back(); }
  const T& back() const { return v_.back(); }
  void push_back(const T& x) {
    if (head_ > 0 && head_ == v_.size()) clear();
    if (head_ >= 64 && 2 * head_ >= v_.size()) {
      v_.erase(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
    v_.push_back(x);
  }
  void pop_front() {
    if (++head_ == v_.size()) clear();
  }
  void clear() {
    v_.clear();
    head_ = 0;
  }
  typename std::vector<T>::iterator begin() { return v_.begin() + static_cast<std::ptrdiff_t>(head_); }
  typename std::vector<T>::iterator end() { return v_.end(); }
  typename std::vector<T>::const_iterator begin() const {
    return v_.begin() + static_cast<std::ptrdiff_t>(head_);
  }
  typename std::vector<T>::const_iterator end() const { return v_.end(); }

 private:
  std::vector<T> v_;
  std::size_t head_ = 0;
};

// A vector of at most N elements in place (no allocation); push_back past N sets
// overflow() and drops the element, so a caller can refuse to use a truncated value.
template <class T, std::size_t N>
class small_vec {
 public:
  small_vec() = default;
  small_vec(const small_vec& o) { *this = o; }
  small_vec& operator=(const small_vec& o) {  // only the used part (engines are copied often)
    n_ = o.n_;
    over_ = o.over_;
    for (std::size_t i = 0; i < n_; ++i) v_[i] = o.v_[i];
    return *this;
  }
  void clear() { n_ = 0; over_ = false; }
  void push_back(T x) {
    if (n_ < N) v_[n_++] = x;
    else over_ = true;
  }
  std::size_t size() const { return n_; }
  bool overflow() const { return over_; }
  T& operator[](std::size_t i) { return v_[i]; }
  const T& operator[](std::size_t i) const { return v_[i]; }
  bool operator==(const small_vec& o) const {
    if (n_ != o.n_ || over_ || o.over_) return false;
    for (std::size_t i = 0; i < n_; ++i)
      if (v_[i] != o.v_[i]) return false;
    return true;
  }

 private:
  T v_[N];
  std::size_t n_ = 0;
  bool over_ = false;
};

// A send() or receive() call: it ends when the stream position reaches end_pos.
struct request {
  std::uint64_t id;
  std::uint64_t end_pos;  // cumulative bytes (OS, DS receive) or characters (DS send)
  std::uint64_t t_issue;
};

struct completion {
  std::uint64_t id;
  std::uint64_t t;
};

// What one engine step produced (all at the step's time unless stated).
// Callers keep one and clear() it between steps, so its buffers are reused.
struct step_output {
  std::vector<completion> done;        // send()/receive() calls that finished
  std::vector<unsigned> buffered;      // ends at which a byte arrived with no receive() waiting
  std::vector<unsigned> wire_started;  // wires on which a (non-NULL) character started
  void clear() {
    done.clear();
    buffered.clear();
    wire_started.clear();
  }
};

// Where a forecast reports what the engine will do with no further input: every call's
// completion time and the first time a byte arrives at each end with nobody receiving it.
struct forecast_sink {
  std::vector<completion> done;
  std::uint64_t first_buffered[2] = {never, never};
  void clear() {
    done.clear();
    first_buffered[0] = first_buffered[1] = never;
  }
  void buffered(unsigned end, std::uint64_t t) {
    if (t < first_buffered[end]) first_buffered[end] = t;
  }
};

}  // namespace transray::hw::link

#include <unordered_map>

namespace transray::hw::link {

// Jumping whole periods of a steady transfer, exactly.
//
// An engine's state splits into a small "window" (what is in flight, credit, buffer
// fill, times relative to now: skip_key) and monotonic counters (skip_counters).  Its
// behaviour depends on how far the counters are from the next boundary (end of a send,
// end of a receive, an EOP, the end of the submitted data: skip_distances) only when
// that distance is small (below E::skip_margin).  So if the window repeats after dt ps,
// the engine is periodic until a distance gets near its boundary, and m periods can be
// applied at once (counters += m * per-period change, every time += m * dt) with the same
// result as processing them one by one.  This makes the message fidelity O(1)-ish per
// transfer however long it is.
template <class E>
class cycle_skipper {
 public:
  static constexpr std::size_t warmup = E::skip_warmup, max_snapshots = 4096;

  // Call after e.process(t) (the OS engine only at data starts: its skip_warmup counts
  // those); never jumps to or past `limit`.
  void after_step(E& e, std::uint64_t t, std::uint64_t limit) {
    if (++steps_ <= warmup) return;
    // Every boundary within the margin: no jump can be made (a jump is bounded by the
    // distance of each boundary that moves), so spare the snapshot.  Not jumping is
    // always exact, only slower.
    dist_.clear();
    e.skip_distances(dist_);
    std::uint64_t far = 0;
    for (auto x : dist_)
      if (x != never && x > far) far = x;
    if (far <= E::skip_margin) return;
    key_.clear();
    e.skip_key(key_, t);
    auto it = seen_.find(key_);
    snap cur;
    cur.t = t;
    e.skip_counters(cur.c);
    e.skip_distances(cur.d);
    if (it == seen_.end()) {
      if (seen_.size() >= max_snapshots) seen_.clear();
      seen_.emplace(key_, std::move(cur));
      return;
    }
    const snap& a = it->second;
    const std::uint64_t dt = t - a.t;
    const std::uint64_t m = periods_to_jump(t, dt, limit, cur.d, a.d, E::skip_margin);
    if (m == 0 || m == never) {
      it->second = std::move(cur);
      return;
    }
    per_c_.resize(cur.c.size());
    for (std::size_t i = 0; i < cur.c.size(); ++i) per_c_[i] = cur.c[i] - a.c[i];
    e.skip_apply(m, per_c_, dt);
    skipped_periods_ += m;
    seen_.clear();
  }
  std::uint64_t skipped_periods() const { return skipped_periods_; }

 private:
  struct vec_hash {
    std::size_t operator()(const std::vector<std::int64_t>& v) const {
      std::uint64_t h = 1469598103934665603ull;
      for (auto x : v) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  struct snap {
    std::uint64_t t = 0;
    std::vector<std::uint64_t> c, d;
  };
  std::size_t steps_ = 0;
  std::uint64_t skipped_periods_ = 0;
  std::vector<std::int64_t> key_;
  std::vector<std::uint64_t> per_c_, dist_;
  std::unordered_map<std::vector<std::int64_t>, snap, vec_hash> seen_;
};

// Process every event before `limit`, calling on_step(t, out) after each instant and
// jumping steady periods when `skip` is set.  `o` is the caller's reusable buffer.
template <class E, class F>
void run_engine(E& e, std::uint64_t limit, bool skip, step_output& o, F&& on_step) {
  cycle_skipper<E> sk;
  for (std::uint64_t t = e.next_time(); t < limit; t = e.next_time()) {
    o.clear();
    e.process(t, o);
    on_step(t, o);
    if (skip) sk.after_step(e, t, limit);
  }
}

// Helpers for skip_key: a time relative to now (never -> -1; past clamped to 0 if asked).
inline std::int64_t rel_time(std::uint64_t x, std::uint64_t now, bool clamp_past) {
  if (x == never) return -1;
  if (x < now) return clamp_past ? 0 : -2 - static_cast<std::int64_t>(now - x);
  return static_cast<std::int64_t>(x - now);
}
inline void shift_time(std::uint64_t& x, std::uint64_t by) {
  if (x != never) x += by;
}

}  // namespace transray::hw::link
