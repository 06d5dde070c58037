#include "link/engine_link.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "trace/trace.h"

namespace transray::hw::link {

namespace {
std::uint64_t now_ps() { return sc_core::sc_time_stamp().value(); }
sc_core::sc_time ps(std::uint64_t v) { return sc_core::sc_time::from_value(v); }

template <class Engine>
Engine make_engine(const link_timing& t, const link_params& p);
template <>
os_engine make_engine<os_engine>(const link_timing& t, const link_params&) { return os_engine(t); }
template <>
ds_engine make_engine<ds_engine>(const link_timing& t, const link_params& p) {
  return ds_engine(t, p);
}
}  // namespace

// One end: serialises its own callers (ticket order), then hands the call to the engine.
template <class Engine>
class engine_link<Engine>::end_port : public link_end_if {
 public:
  end_port(engine_link& l, unsigned e) : l_(l), e_(e) {}

  void send(const std::uint8_t* data, std::size_t n) override {
    if (n == 0) return;
    ticket t(send_q_);
    auto& q = l_.payload_[e_];
    q.insert(q.end(), data, data + n);
    if (!l_.character_) l_.busy_[e_]->write(true);
    const auto id = l_.input(true, e_, n);
    l_.wait_for(id);
    if (!l_.character_) l_.busy_[e_]->write(false);
  }

  void receive(std::uint8_t* data, std::size_t n) override {
    if (n == 0) return;
    ticket t(recv_q_);
    const auto id = l_.input(false, e_, n);
    l_.wait_for(id);
    auto& q = l_.payload_[1 - e_];
    std::copy(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(n), data);
    q.erase(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(n));
  }

  std::size_t available() const override {
    Engine e = l_.main_;
    e.advance_before(now_ps() + 1);
    return e.available(e_);
  }
  const sc_core::sc_event& data_arrived_event() const override { return arrived_; }

  sc_core::sc_event arrived_;

 private:
  struct queue {
    std::uint64_t next = 0, serving = 0;
    sc_core::sc_event turn;
  };
  struct ticket {
    explicit ticket(queue& q) : q_(q) {
      const auto mine = q_.next++;
      while (q_.serving != mine) sc_core::wait(q_.turn);
    }
    ~ticket() {
      ++q_.serving;
      q_.turn.notify(sc_core::SC_ZERO_TIME);
    }
    queue& q_;
  };
  engine_link& l_;
  unsigned e_;
  queue send_q_, recv_q_;
};

template <class Engine>
engine_link<Engine>::engine_link(const sc_core::sc_module_name& nm, const link_params& p,
                                 const link_timing& t)
    : sc_core::sc_module(nm),
      p_(p),
      t_(t),
      main_(make_engine<Engine>(t, p)),
      shadow_(main_),
      character_(p.level == fidelity::character) {
  ends_[0] = std::make_unique<end_port>(*this, 0);
  ends_[1] = std::make_unique<end_port>(*this, 1);
  if (character_) {
    SC_HAS_PROCESS(engine_link);
    SC_THREAD(stepper);
  }
  if (p.trace)
    for (unsigned d = 0; d < 2; ++d)
      trace::trace_service::instance().add(
          *busy_[d], std::string(sc_core::sc_module::name()) + ".busy" + std::to_string(d));
}

template <class Engine>
engine_link<Engine>::~engine_link() = default;

template <class Engine>
std::uint64_t engine_link<Engine>::input(bool is_send, unsigned end, std::uint64_t n) {
  const std::uint64_t now = now_ps();
  main_.prepare_input(now);
  const std::uint64_t id = next_id_++;
  auto w = std::make_unique<waiter>();
  w->dir = is_send ? end : 1 - end;
  waiters_.emplace(id, std::move(w));
  step_output out;
  if (is_send)
    main_.add_send(end, id, n, now);
  else
    main_.add_receive(end, id, n, now, out);
  handle(out, now, true);
  if (character_) {
    shadow_ = main_;
    stepper_wake_.notify(sc_core::SC_ZERO_TIME);
  } else {
    forecast();
  }
  return id;
}

template <class Engine>
void engine_link<Engine>::wait_for(std::uint64_t id) {
  auto it = waiters_.find(id);
  while (!it->second->done) {
    sc_core::wait(it->second->ev);
    if (!character_) it->second->done = true;  // forecast events fire only when final
  }
  ++events_[it->second->dir];
  waiters_.erase(it);
}

// Completions at `now` found while applying an input need no wait at all.
template <class Engine>
void engine_link<Engine>::handle(const step_output& out, std::uint64_t now, bool immediate) {
  for (const auto& c : out.done) {
    auto it = waiters_.find(c.id);
    if (it == waiters_.end() || it->second->done) continue;
    if (immediate || character_) {
      it->second->done = true;
      it->second->ev.notify(sc_core::SC_ZERO_TIME);
    }
  }
  for (unsigned e : out.buffered) ends_[e]->arrived_.notify(sc_core::SC_ZERO_TIME);
  (void)now;
}

template <class Engine>
void engine_link<Engine>::forecast() {
  const std::uint64_t now = now_ps();
  Engine f = main_;
  std::unordered_map<std::uint64_t, std::uint64_t> when;
  std::uint64_t first_buffered[2] = {never, never};
  run_engine(f, never, true, [&](std::uint64_t t, const step_output& o) {
    for (const auto& c : o.done) when.emplace(c.id, c.t);
    for (unsigned e : o.buffered) first_buffered[e] = std::min(first_buffered[e], t);
  });
  for (auto& [id, w] : waiters_) {
    if (w->done) continue;
    w->ev.cancel();
    auto it = when.find(id);
    if (it != when.end()) w->ev.notify(ps(it->second - now));
  }
  for (unsigned e = 0; e < 2; ++e) {
    if (first_buffered[e] != never) ends_[e]->arrived_.notify(ps(first_buffered[e] - now));
  }
}

template <class Engine>
void engine_link<Engine>::stepper() {
  step_output o;
  for (;;) {
    std::uint64_t now = now_ps();
    std::uint64_t t = shadow_.next_time();
    for (unsigned w = 0; w < 2; ++w) t = std::min(t, busy_clear_[w]);
    if (t == never) {
      sc_core::wait(stepper_wake_);
    } else if (t > now) {
      sc_core::wait(ps(t - now), stepper_wake_);
    }
    now = now_ps();
    unsigned ev_dir = 0;
    while (shadow_.next_time() == now) {
      o.done.clear();
      o.buffered.clear();
      o.wire_started.clear();
      shadow_.process(now, o);
      handle(o, now, false);
      for (unsigned w : o.wire_started) {
        busy_[w]->write(true);
        busy_clear_[w] = shadow_.busy_until(w);
        ev_dir = w;
      }
    }
    for (unsigned w = 0; w < 2; ++w) {
      if (busy_clear_[w] <= now) {
        busy_[w]->write(false);
        busy_clear_[w] = never;
      }
    }
    ++events_[ev_dir];
  }
}

template <class Engine>
direction_stats engine_link<Engine>::stats(unsigned dir) const {
  Engine e = main_;
  e.advance_before(now_ps() + 1);
  direction_stats s = e.stats(dir & 1u);
  s.kernel_events = events_[dir & 1u];
  return s;
}

template <class Engine>
void engine_link<Engine>::inject_parity_error(unsigned, std::uint64_t) {
  throw std::logic_error("inject_parity_error: only the bit fidelity has wires");
}

template <class Engine>
void engine_link<Engine>::cut_wire(unsigned, const sc_core::sc_time&) {
  throw std::logic_error("cut_wire: only the bit fidelity has wires");
}

template class engine_link<os_engine>;
template class engine_link<ds_engine>;

}  // namespace transray::hw::link
