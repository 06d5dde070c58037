#pragma once
// Exact timing of an IEEE 1355 DS-link, as a small discrete-event model.
//
// Wire w is driven by end w and carries, in priority order at each character boundary:
// FCTs (4 bits) that end w owes its peer, N-chars of direction w (data 10 bits, EOP 4
// bits; each needs one credit), else NULLs (ESC+FCT, 8 bits).  An idle wire sends NULLs
// back to back from the end of its last character, so a character that becomes ready
// while idle starts at the next NULL boundary.  A character is received when its last
// bit is seen: start + (len - 1) T + prop.  send() finishes at the end of its last
// character (the EOP when ds_eop).  Each receiver has a buffer of 8 * ds_rx_buffer_fcts
// characters; at time 0 all of it is promised to the peer (the initial FCTs), and it
// queues one FCT whenever 8 more characters of room are unpromised.  EOPs are consumed as
// soon as they reach the head of the buffer.
// Events at one instant: wire decisions first (on the state from before the instant),
// then arrivals and calls; so what becomes sendable at t starts at a boundary after t.
//
// One-way runs (docs/links.md, "Closed-form one-way DS runs"): when direction d streams
// and direction 1-d is quiescent (nothing to send, nothing in flight, no FCT owed for
// it), the character times, the FCTs and credit, and the end of each call follow from
// the stream's EOP positions and the FCT rule by arithmetic (O(1) per FCT, no engine
// step), so the engine jumps to the state just after the last character start that is
// before its time limit and has credit (bytes no receive covers wait in the buffer);
// anything else is stepped.  Runs longer than jump_max_chars go to the period skipper
// first.  Exact either way.
#include "link/engine_common.h"

namespace transray::hw::link {

class ds_engine {
 public:
  ds_engine(const link_timing& t, const link_params& p);

  void add_send(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t);
  void add_receive(unsigned end, std::uint64_t id, std::uint64_t n, std::uint64_t t,
                   step_output& out);
  std::uint64_t next_time() const;
  void process(std::uint64_t t, step_output& out);
  void advance_before(std::uint64_t t);
  // Run to the end with no further input (call it on a copy); see os_engine::forecast.
  void forecast(forecast_sink& out);
  // Bring the engine to the point where a call made at time t is applied.
  void prepare_input(std::uint64_t t);
  // The same; bit e of `buffered_now` is set if a byte arrived at end e at t itself with
  // no receive waiting (its data-arrived notice is due now: no forecast reported it when
  // an earlier byte was still waiting, and the call may take that one).
  void prepare_input(std::uint64_t t, unsigned& buffered_now);

  std::size_t available(unsigned end) const;

  // Period skipping (cycle_skipper): window, counters, boundary distances, jump.
  static constexpr std::uint64_t skip_margin = 2 * 8 * 64 + 32;
  static constexpr std::size_t skip_warmup = 64;  // character starts before the skipper looks
  void skip_key(std::vector<std::int64_t>& k, std::uint64_t now) const;
  void skip_counters(std::vector<std::uint64_t>& c) const;
  void skip_distances(std::vector<std::uint64_t>& d) const;
  void skip_apply(std::uint64_t m, const std::vector<std::uint64_t>& per, std::uint64_t dt);
  direction_stats stats(unsigned dir) const { return d_[dir].st; }
  std::uint64_t busy_until(unsigned w) const { return busy_until_[w]; }
  // Characters (data and EOP) whose start the one-way run jumped instead of stepping.
  std::uint64_t closed_form_chars() const { return closed_form_chars_; }
  // Runs longer than this (characters still to start) are left to the period skipper
  // until this many are left (see run): the jump takes a long run's last jump_max_chars.
  static constexpr std::uint64_t jump_max_chars = 1024;
  // Reference mode: every event stepped, no one-way jump and no period skipping (what
  // the fast paths are tested against, tb/link/link_ds_closed_form_test).
  void set_reference(bool on) { reference_ = on; }

 private:
  struct arrival {
    std::uint64_t t;
    bool eop;
  };
  struct dir_state {
    // sender, end d
    ring<request> sends;           // end_pos in characters
    ring<std::uint64_t> eop_tx;    // character indices of EOPs not yet started
    ring<completion> send_done_q;  // send() calls ending with a started character
    std::uint64_t submitted = 0, started = 0, credit = 0;
    bool stalled = false;
    ring<std::uint64_t> fct_arrive_q;  // FCTs for this direction, at the sender
    // characters in flight on wire d
    ring<arrival> arrive_q;
    // receiver, end 1-d
    ring<request> recvs;  // end_pos in bytes
    ring<std::uint64_t> eop_rx;
    std::uint64_t requested = 0, arrived = 0, consumed = 0, bytes_consumed = 0;
    std::uint64_t promised = 0, fct_queued = 0;
    direction_stats st;
  };

  bool sendable(unsigned w) const;
  void wake(std::uint64_t t);
  void consume(unsigned d, std::uint64_t t, step_output& out);
  // Where a jump reports what the instants it jumped produced: completions and bytes
  // arriving with nobody receiving them to a forecast's sink, and whether such a byte
  // arrived at the instant `at` (prepare_input's notices due now).
  struct jump_report {
    forecast_sink* sink = nullptr;
    unsigned* buffered_at = nullptr;
    std::uint64_t at = never;
  };
  // Step every event before `limit` (on_step after each instant), with the one-way jump
  // and the period skipper unless in reference mode.
  template <class F>
  void run(std::uint64_t limit, const jump_report& rep, F&& on_step);
  // After process(now), a character of direction d having started at now: jump a
  // one-way run if there is one (returns whether it jumped).
  bool one_way_jump(unsigned d, std::uint64_t now, std::uint64_t limit, const jump_report& rep);

  struct fct_plan {
    std::uint64_t q, f, r;  // queued at the receiver, started on the wire, credited
  };
  // Working storage of one_way_jump: not state (a copy of the engine leaves it out).
  struct scratch_space {
    std::vector<fct_plan> fcts;
    std::vector<std::uint64_t> eops;
    scratch_space() = default;
    scratch_space(const scratch_space&) {}
    scratch_space& operator=(const scratch_space&) { return *this; }
  };

  link_timing tm_;
  bool eop_;
  std::uint64_t cap_;
  dir_state d_[2];
  std::uint64_t busy_until_[2] = {0, 0};
  std::uint64_t decision_[2] = {never, never};
  std::uint64_t idle_since_[2] = {0, 0};
  std::uint64_t char_start_[2] = {never, never};  // last data/EOP start on each wire
  std::uint64_t closed_form_chars_ = 0;
  bool reference_ = false;
  step_output tmp_;  // reused step buffer
  mutable scratch_space w_;
};

}  // namespace transray::hw::link
