#pragma once
// Exact timing of an INMOS OS-link pair of wires, as a small discrete-event model.
//
// Wire w is driven by end w.  It carries data packets (11 bits: 1, 1, d0..d7, 0) for
// direction w and acks (2 bits: 1, 0) for direction 1-w; packets never overlap, and at a
// free wire an ack goes before a data packet.  Direction d:
//  - the sender (end d) starts a data packet when it has a byte, no ack outstanding and
//    gap_ps has passed since the previous ack arrived;
//  - the receiver sees the start bit prop_ps later and may start the ack ack_delay_ps
//    after that, once a receive() covers the byte (the byte waits in the 1-byte buffer
//    otherwise); the byte arrives at the end of its stop bit (start + 11 T + prop);
//  - the ack arrives at the sender at its end (start + 2 T + prop); send() finishes when
//    the last byte's ack arrives.
// Events at one instant: arrivals first, then wire decisions (wire 0, then wire 1).
#include "link/engine_common.h"

namespace transray::hw::link {

class os_engine {
 public:
  explicit os_engine(const link_timing& t);

  void add_send(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t);
  void add_receive(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t,
                   step_output& out);
  std::uint64_t next_time() const;
  // Process every event at time t (t must be next_time()).
  void process(std::uint64_t t, step_output& out);
  // Process every event before t (all outputs discarded except statistics).  Steady
  // one-way runs are jumped in closed form (steady_run), others by the cycle_skipper.
  void advance_before(std::uint64_t t);
  // Run to the end with no further input (destroys the state: call it on a copy) and
  // report every completion and each end's first unreceived arrival.  O(1) steps when the
  // transfer settles into a steady one-way run, else event by event (cycle_skipper).
  void forecast(forecast_sink& out);
  // Bring the engine to the point where a call made at time t is applied (decisions at
  // t see calls made at t).
  void prepare_input(std::uint64_t t) { advance_before(t); }
  // The same, from `f`: a copy of this engine that ran forecast() with no input since.
  // Its state at the last instant the forecast processed is this engine's state at that
  // instant (the jumps are exact), so if that instant is before t the state is taken
  // from f (swapped: f is left with this engine's old state) and only the rest is
  // stepped; otherwise this is prepare_input(t).  The same state either way, without
  // stepping the transfer twice (once to forecast it, once to catch up with it).
  void prepare_input_from(os_engine& f, std::uint64_t t);
  // The same in two steps, for a caller that keeps both engines and swaps their roles:
  // whether this engine (a forecast copy, no input since) got past t, and then, on it,
  // become the engine `old` would be after prepare_input(t).
  bool forecast_reaches(std::uint64_t t) const { return forecast_stop_ != never && forecast_stop_ < t; }
  void take_over(const os_engine& old, std::uint64_t t);

  std::size_t available(unsigned end) const;  // bytes buffered at `end`, not received

  // Period skipping (cycle_skipper): window, counters, boundary distances, jump.
  // Every rule reads a counter only as "is this distance zero", so jumps that leave each
  // moving distance at 1 or more are exact (docs/links.md section 5, "Both-way OS runs").
  static constexpr std::uint64_t skip_margin = 1;
  static constexpr std::size_t skip_warmup = 16;  // data starts before the skipper looks
  void skip_key(std::vector<std::int64_t>& k, std::uint64_t now) const;
  void skip_counters(std::vector<std::uint64_t>& c) const;
  void skip_distances(std::vector<std::uint64_t>& d) const;
  void skip_apply(std::uint64_t m, const std::vector<std::uint64_t>& per, std::uint64_t dt);
  direction_stats stats(unsigned dir) const { return d_[dir].st; }
  // Data packets whose events were computed in closed form rather than stepped.
  std::uint64_t closed_form_bytes() const { return closed_form_bytes_; }
  // Data packets jumped by periodic_jump (both-way runs).
  std::uint64_t periodic_bytes() const { return periodic_bytes_; }
  // Periodic jumps made with a period this engine's own probes found, and with one
  // learned on another engine (or earlier on this one, or on a forecast copy of it).
  std::uint64_t detected_jumps() const { return detected_jumps_; }
  std::uint64_t learned_jumps() const { return learned_jumps_; }
  // prepare_input_from calls that took the forecast's state.
  std::uint64_t adoptions() const { return adoptions_; }
  // Reference mode: every event is stepped, no closed form and no period skipping (what
  // the fast paths are tested against, tb/link/link_closed_form_test).
  void set_reference(bool on) { reference_ = on; }
  std::uint64_t busy_until(unsigned w) const { return busy_until_[w]; }

 private:
  struct dir_state {
    // sender, end d
    ring<request, 2> sends;  // at most one call per end at a time (the ends serialise)
    std::uint64_t submitted = 0, started = 0, acked = 0;
    bool awaiting_ack = false;
    std::uint64_t next_data_ok = 0;  // gap after the last ack
    std::uint64_t avail_since = 0;   // when started < submitted last became true
    std::uint64_t ack_arrival = never;
    // data packets in flight on wire d (times at the receiver)
    ring<std::uint64_t, 4> seen_q, arrive_q;
    // receiver, end 1-d
    ring<request, 2> recvs;
    std::uint64_t requested = 0, arrived = 0, consumed = 0;
    std::uint64_t seen = 0, acks_sent = 0;
    std::uint64_t t_seen = never;        // start-bit time of the byte awaiting its ack
    std::uint64_t ack_ready_at = never;  // when that ack may start (never: not covered)
    direction_stats st;
  };

  // A steady one-way run (docs/links.md, "closed form"): direction d's data packet k
  // started at s_k = now, the reverse direction is quiescent (no packet, ack or decision
  // pending, and none can arise without a new call), and every packet up to `last`
  // starts P after the previous one.
  struct run {
    unsigned d;
    std::uint64_t k, last, s_k, P;
    std::uint64_t s(std::uint64_t j) const { return s_k + (j - k) * P; }
  };
  bool steady_run(std::uint64_t now, run& r) const;
  // Both-way (or any other) steady traffic: at each data-packet start on wire w, compare
  // the window (skip_key) with the one at the previous data start on w; if it repeats,
  // the engine is periodic with that period and whole periods are jumped exactly
  // (skip_apply), bounded by `limit` and the boundary margins like the cycle_skipper.
  // Returns true if it jumped.
  bool periodic_jump(std::uint64_t now, std::uint64_t limit);
  // periodic_jump's first resort: a period another engine of this thread with the same
  // timing found from the same window (see period_book in os_engine.cpp); and its record.
  bool learned_jump(const std::int64_t (&q)[6], std::uint64_t now, std::uint64_t limit);
  void learn(const std::int64_t (&q)[6], std::uint64_t now, std::uint64_t dt,
             const small_vec<std::uint64_t, 24>& then);
  // Where direction d's st.last_delivery_ps sits in counters() (11 a direction, last).
  static constexpr std::size_t last_delivery_counter(unsigned d) { return 11 * d + 10; }
  void forget_probes() {
    for (auto& w : probe_)
      for (auto& p : w) p.valid = p.quick_valid = false;
  }
  bool steady_run_dir(unsigned d, std::uint64_t now, run& r) const;
  // advance_before's work after process(now): a steady jump, a periodic one, the skipper.
  void after_process(std::uint64_t now, std::uint64_t t, cycle_skipper<os_engine>& sk);
  // Move to the state just after packet j (k < j <= last) started.
  void jump(const run& r, std::uint64_t j);
  // With start bits seen at the packet start: the instant of the run's last event, and
  // the state after it (advance_before past the run's end, without stepping its tail).
  std::uint64_t run_end(const run& r) const;
  void finish_run(const run& r);
  void run_until(const run& r, std::uint64_t now, std::uint64_t t);

  std::uint64_t data_ready(unsigned d) const;
  std::uint64_t decision_time(unsigned w) const;
  void consume(unsigned d, std::uint64_t t, step_output& out);
  void cover(unsigned d);
  void see_start_bit(unsigned d, std::uint64_t t);  // the receiver sees a start bit at t

  using key_buf = small_vec<std::int64_t, 96>;
  using count_buf = small_vec<std::uint64_t, 24>;
  // The flags and the cheap part share the first cache line (alignas: the line starts
  // with the probe), so copying an engine whose probes hold no snapshot, as every
  // forecast does, touches one line per probe.
  struct alignas(64) probe {
    bool valid = false;        // key, c, d hold a full snapshot
    bool quick_valid = false;  // quick holds the cheap part
    std::uint64_t t = 0;
    std::int64_t quick[6] = {};  // cheap part of the window, at the last data start
    key_buf key;
    count_buf c, d;
    probe() = default;
    probe(const probe& o) { *this = o; }
    // The snapshot only when it is valid (every input forgets the probes, and the engine
    // is copied for every forecast): nothing reads key, c or d unless valid.
    // The same for the cheap part (a forecast copies the engine just after an input,
    // which forgot every probe: then nothing but the two flags is copied).
    probe& operator=(const probe& o) {
      valid = o.valid;
      quick_valid = o.quick_valid;
      if (quick_valid) std::copy(o.quick, o.quick + 6, quick);
      if (valid) {
        t = o.t;
        key = o.key;
        c = o.c;
        d = o.d;
      }
      return *this;
    }
  };
  void quick_key(std::int64_t (&q)[6], std::uint64_t now) const;
  bool data_started(std::uint64_t now) const;  // a data packet started on a wire at now
  bool data_start_at(std::uint64_t now) const;  // the wire test of the three fast paths
  template <class K>
  void window(K& k, std::uint64_t now) const;
  template <class C>
  void counters(C& c) const;
  template <class D>
  void distances(D& d) const;

  link_timing tm_;
  // No propagation delay and a non-zero ack delay (every link of the shipped machines):
  // a start bit is seen at the instant its packet starts, and no decision at that instant
  // can depend on it (its ack can start ack_delay_ps later at the earliest; the wire
  // decisions of the instant read no other part of it), so the wire decision sees it
  // itself instead of queueing it for a second pass over the instant.  The same state
  // after process() either way; only the seen_q entry and the pass are saved.
  bool seen_at_start_;
  std::uint64_t timing_hash_;  // the timing's part of a period_book hash
  dir_state d_[2];
  // The state at the last probe_depth data starts on each wire (periodic_jump), a ring
  // whose next slot is probe_next_[w]: both-way streams often repeat only every second
  // data start (the two wires' packets and acks alternate in two phases), which one
  // probe per wire never saw.
  static constexpr unsigned probe_depth = 2;
  probe probe_[2][probe_depth];
  unsigned probe_next_[2] = {0, 0};
  // Working storage of process/periodic_jump: not state, so a copy of the engine (made
  // for every forecast) leaves it out.
  struct scratch_space {
    step_output tmp;
    key_buf key;
    count_buf c, dist, then;
    std::vector<std::uint64_t> per;
    scratch_space() = default;
    scratch_space(const scratch_space&) {}
    scratch_space& operator=(const scratch_space&) { return *this; }
  };
  mutable scratch_space w_;
  std::uint64_t periodic_bytes_ = 0;
  std::uint64_t detected_jumps_ = 0, learned_jumps_ = 0;
  std::uint64_t busy_until_[2] = {0, 0};
  std::uint64_t closed_form_bytes_ = 0;
  bool reference_ = false;
  // forecast(): the last instant it processed (never: none), and whether it returned at
  // a steady run (its state is then just after process(forecast_stop_), before the jump).
  std::uint64_t forecast_stop_ = never;
  std::uint64_t adoptions_ = 0;
  bool forecast_steady_ = false;
  run forecast_run_{};  // the steady run it returned at (forecast_steady_)

};

}  // namespace transray::hw::link
