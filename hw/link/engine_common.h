#pragma once
// Types shared by the protocol engines (os_engine, ds_engine): plain C++ discrete-event
// models of a link's exact timing, integer ps, no SystemC.  The message and character
// fidelities drive an engine; the bit fidelity re-implements the same rules on wires.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <type_traits>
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

// FIFO with room for N elements in place: the engines' queues hold one or two entries,
// and a forecast copies the whole engine on every call, so a heap buffer per queue was
// one more cold cache line per queue per copy (and std::deque's block allocations were
// worse).  Past N it moves to a heap buffer, which is kept for reuse; once empty it is
// back in place.  Copy-assignment copies the whole array when in place (a fixed-size
// copy the compiler inlines: the live part's variable length cost a memmove call per
// queue, eight per engine copy), else only the live part.
template <class T, std::size_t N = 4>
class ring {
  static_assert(std::is_trivially_copyable_v<T>, "ring copies its elements as bytes");

 public:
  ring() = default;
  ring(const ring& o) { *this = o; }
  ring& operator=(const ring& o) {
    if (this != &o && !o.heap_) {  // in place: the whole array, a fixed-size copy (no call)
      std::copy(o.inl_, o.inl_ + N, inl_);
      head_ = o.head_;
      tail_ = o.tail_;
      heap_ = false;
    } else if (this != &o) {
      const std::size_t n = o.size();
      heap_ = n > N;
      if (heap_ && big_.size() < n) big_.resize(n);
      std::copy(o.begin(), o.end(), data());
      head_ = 0;
      tail_ = static_cast<std::uint32_t>(n);
    }
    return *this;
  }
  bool empty() const { return head_ == tail_; }
  std::size_t size() const { return tail_ - head_; }
  T& front() { return data()[head_]; }
  const T& front() const { return data()[head_]; }
  T& back() { return data()[tail_ - 1]; }
  const T& back() const { return data()[tail_ - 1]; }
  void push_back(const T& x) {
    if (tail_ == capacity()) make_room();
    data()[tail_++] = x;
  }
  void pop_front() {
    if (++head_ == tail_) clear();
  }
  void clear() {
    head_ = tail_ = 0;
    heap_ = false;
  }
  T* begin() { return data() + head_; }
  T* end() { return data() + tail_; }
  const T* begin() const { return data() + head_; }
  const T* end() const { return data() + tail_; }

 private:
  T* data() { return heap_ ? big_.data() : inl_; }
  const T* data() const { return heap_ ? big_.data() : inl_; }
  std::size_t capacity() const { return heap_ ? big_.size() : N; }
  void make_room() {
    const std::size_t n = size();
    if (head_ > 0 && 2 * n <= capacity()) {  // slide the live part down
      std::copy(begin(), end(), data());
    } else {  // to a heap buffer twice as large (the live part, from wherever it is)
      std::vector<T> b(std::max<std::size_t>(2 * capacity(), std::max<std::size_t>(big_.size(), 2 * N)));
      std::copy(begin(), end(), b.data());
      big_.swap(b);
      heap_ = true;
    }
    head_ = 0;
    tail_ = static_cast<std::uint32_t>(n);
  }
  std::uint32_t head_ = 0, tail_ = 0;
  bool heap_ = false;
  T inl_[N]{};
  std::vector<T> big_;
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
// The snapshots of a cycle_skipper: window -> (time, counters, distances), in flat pooled
// storage with open addressing.  An engine keeps one and lends it to each skipper (the
// map of vectors it replaces cost a few allocations per snapshot, on every forecast).
class skip_table {
 public:
  // Forget every snapshot, keeping the storage.
  void reset() {
    entries_.clear();
    keys_.clear();
    cd_.clear();
    if (++gen_ == 0) {  // wrapped: stamps of old generations could match again
      for (auto& s : index_) s.gen = 0;
      gen_ = 1;
    }
  }
  std::size_t size() const { return entries_.size(); }
  // Index of the snapshot with this window, or -1.
  long find(const std::vector<std::int64_t>& key) const {
    if (index_.empty()) return -1;
    const std::uint64_t h = hash(key);
    const std::size_t mask = index_.size() - 1;
    for (std::size_t i = h & mask;; i = (i + 1) & mask) {
      const slot& s = index_[i];
      if (s.gen != gen_) return -1;
      const entry& e = entries_[s.at];
      if (e.hash == h && e.key_n == key.size() &&
          std::equal(key.begin(), key.end(), keys_.begin() + static_cast<std::ptrdiff_t>(e.key_at)))
        return static_cast<long>(s.at);
    }
  }
  void insert(const std::vector<std::int64_t>& key, std::uint64_t t, const std::vector<std::uint64_t>& c,
              const std::vector<std::uint64_t>& d) {
    if (2 * (entries_.size() + 1) > index_.size()) grow();
    entry e;
    e.hash = hash(key);
    e.key_at = keys_.size();
    e.key_n = key.size();
    keys_.insert(keys_.end(), key.begin(), key.end());
    e.cd_at = cd_.size();
    e.c_n = c.size();
    e.d_n = d.size();
    cd_.insert(cd_.end(), c.begin(), c.end());
    cd_.insert(cd_.end(), d.begin(), d.end());
    e.t = t;
    entries_.push_back(e);
    place(entries_.size() - 1);
  }
  // Replace snapshot i's time, counters and distances (same window).
  void update(long i, std::uint64_t t, const std::vector<std::uint64_t>& c, const std::vector<std::uint64_t>& d) {
    entry& e = entries_[static_cast<std::size_t>(i)];
    if (c.size() != e.c_n || d.size() != e.d_n) {  // not seen with the engines here; stay exact
      e.cd_at = cd_.size();
      e.c_n = c.size();
      e.d_n = d.size();
      cd_.resize(cd_.size() + c.size() + d.size());
    }
    e.t = t;
    std::copy(c.begin(), c.end(), cd_.begin() + static_cast<std::ptrdiff_t>(e.cd_at));
    std::copy(d.begin(), d.end(), cd_.begin() + static_cast<std::ptrdiff_t>(e.cd_at + e.c_n));
  }
  std::uint64_t time(long i) const { return entries_[static_cast<std::size_t>(i)].t; }
  const std::uint64_t* counters(long i) const { return cd_.data() + entries_[static_cast<std::size_t>(i)].cd_at; }
  std::size_t counter_count(long i) const { return entries_[static_cast<std::size_t>(i)].c_n; }
  const std::uint64_t* distances(long i) const {
    const entry& e = entries_[static_cast<std::size_t>(i)];
    return cd_.data() + e.cd_at + e.c_n;
  }
  std::size_t distance_count(long i) const { return entries_[static_cast<std::size_t>(i)].d_n; }

  // The skipper's working buffers (reused like the snapshots).
  std::vector<std::int64_t> key;
  std::vector<std::uint64_t> per_c, dist, cur_c, then_d;

 private:
  struct entry {
    std::uint64_t hash = 0, t = 0;
    std::size_t key_at = 0, key_n = 0, cd_at = 0, c_n = 0, d_n = 0;
  };
  struct slot {
    std::uint32_t gen = 0;
    std::uint32_t at = 0;
  };
  static std::uint64_t hash(const std::vector<std::int64_t>& v) {
    std::uint64_t h = 1469598103934665603ull;
    for (auto x : v) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
    return h ^ (h >> 29);
  }
  void place(std::size_t at) {
    const std::size_t mask = index_.size() - 1;
    for (std::size_t i = entries_[at].hash & mask;; i = (i + 1) & mask)
      if (index_[i].gen != gen_) {
        index_[i] = {gen_, static_cast<std::uint32_t>(at)};
        return;
      }
  }
  void grow() {
    index_.assign(std::max<std::size_t>(64, 2 * index_.size()), slot{});
    gen_ = 1;
    for (std::size_t k = 0; k < entries_.size(); ++k) place(k);
  }
  std::vector<entry> entries_;
  std::vector<std::int64_t> keys_;
  std::vector<std::uint64_t> cd_;
  std::vector<slot> index_;  // size a power of two, at most half full
  std::uint32_t gen_ = 1;
};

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

  // The snapshots live in one table per thread, shared by every engine of a kind (one
  // skipper runs at a time): warm in the cache, and no allocation once grown (storage per engine cost
  // more in cache misses than the allocations it saved).  It is reset when this skipper
  // first needs it (most runs never do, and a skipper is made for every forecast and
  // catch-up).
  cycle_skipper() = default;
  cycle_skipper(const cycle_skipper&) = delete;
  cycle_skipper& operator=(const cycle_skipper&) = delete;

  // Call after e.process(t) (the OS engine only at data starts, the DS engine only at
  // character starts: their skip_warmup counts those); never jumps to or past `limit`.
  void after_step(E& e, std::uint64_t t, std::uint64_t limit) {
    if (++steps_ <= warmup) return;
    skip_table& seen_ = store_;
    if (!started_) {
      started_ = true;
      seen_.reset();
    }
    std::vector<std::int64_t>& key_ = seen_.key;
    std::vector<std::uint64_t>&per_c_ = seen_.per_c, &dist_ = seen_.dist, &cur_c_ = seen_.cur_c,
    &then_d_ = seen_.then_d;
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
    const long it = seen_.find(key_);
    cur_c_.clear();
    e.skip_counters(cur_c_);
    if (it < 0) {
      if (seen_.size() >= max_snapshots) seen_.reset();
      seen_.insert(key_, t, cur_c_, dist_);
      return;
    }
    const std::uint64_t dt = t - seen_.time(it);
    then_d_.assign(seen_.distances(it), seen_.distances(it) + seen_.distance_count(it));
    const std::uint64_t m = periods_to_jump(t, dt, limit, dist_, then_d_, E::skip_margin);
    if (m == 0 || m == never) {
      seen_.update(it, t, cur_c_, dist_);
      return;
    }
    const std::uint64_t* a = seen_.counters(it);
    per_c_.resize(cur_c_.size());
    for (std::size_t i = 0; i < cur_c_.size(); ++i) per_c_[i] = cur_c_[i] - a[i];
    e.skip_apply(m, per_c_, dt);
    skipped_periods_ += m;
    seen_.reset();
  }
  std::uint64_t skipped_periods() const { return skipped_periods_; }

 private:
  std::size_t steps_ = 0;
  std::uint64_t skipped_periods_ = 0;
  bool started_ = false;
  static skip_table& shared_table() {
    thread_local skip_table t;
    return t;
  }
  skip_table& store_ = shared_table();
};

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
