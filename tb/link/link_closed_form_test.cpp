// The OS engine's closed-form runs (os_engine::forecast / advance_before, used by the
// message fidelity) against the same engine stepping every event (reference mode).
// The calls are played by tb/link/call_script.h, applied as engine_link applies them;
// both engines see the same calls at the same times only as long as they agree, so any
// difference in a completion time or a statistic shows up.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "call_script.h"
#include "link/os_engine.h"

using namespace transray::hw::link;

namespace {

using test::call;
struct script {
  std::vector<call> q[2][2];  // [end][0 = send, 1 = receive]
};
std::string describe(const direction_stats& s);

struct outcome {
  std::vector<std::uint64_t> done[2][2];  // completion times, per script entry
  std::vector<std::string> trail;         // statistics and buffered bytes at every call
  direction_stats st[2];
  std::uint64_t closed_form_bytes = 0, periodic_bytes = 0, adoptions = 0, learned_jumps = 0;
  std::uint64_t detected_jumps = 0;  // periodic jumps: the engine's and its forecast copies'
};

// adopt: catch up from the last forecast's copy when no input came since, as engine_link
// does (os_engine::prepare_input_from).
outcome play(const link_timing& tm, const script& sc, bool reference, bool adopt = false) {
  os_engine e(tm);
  os_engine f(tm);
  bool fresh = false;
  e.set_reference(reference);
  outcome o;
  forecast_sink sink;
  test::play_calls(
      sc.q, o.done, 100000,
      [&](unsigned end, unsigned k, std::uint64_t t, std::uint64_t id, std::uint64_t n, step_output& out) {
        if (fresh) e.prepare_input_from(f, t);
        else e.prepare_input(t);
        fresh = false;
        o.trail.push_back(std::to_string(t) + ": " + describe(e.stats(0)) + " / " + describe(e.stats(1)) +
                          " / available " + std::to_string(e.available(0)) + " " + std::to_string(e.available(1)));
        test::apply_call(e, end, k, t, id, n, out);
      },
      [&](test::call_slots& s) {
        test::forecast_copy(e, f, sink, s);
        fresh = adopt;
        // the forecast copy's own jumps (the engine's are added at the end)
        o.detected_jumps += f.detected_jumps() - e.detected_jumps();
        o.learned_jumps += f.learned_jumps() - e.learned_jumps();
      },
      [](std::uint64_t) {});
  e.advance_before(never);
  for (unsigned d = 0; d < 2; ++d) o.st[d] = e.stats(d);
  o.closed_form_bytes = e.closed_form_bytes();
  o.periodic_bytes = e.periodic_bytes();
  o.adoptions = e.adoptions();
  o.learned_jumps += e.learned_jumps();
  o.detected_jumps += e.detected_jumps();
  return o;
}

link_timing timing(std::uint64_t bit_ps, std::uint64_t prop, double ack_bits, double gap_bits) {
  link_timing t;
  t.bit_ps = bit_ps;
  t.prop_ps = prop;
  t.ack_delay_ps = static_cast<std::uint64_t>(ack_bits * bit_ps + 0.5);
  t.gap_ps = static_cast<std::uint64_t>(gap_bits * bit_ps + 0.5);
  return t;
}

std::string describe(const direction_stats& s) {
  std::ostringstream o;
  o << "bytes " << s.bytes << " messages " << s.messages << " busy " << s.busy_ps << " data "
    << s.data_chars << " acks " << s.acks << " last " << s.last_delivery_ps;
  return o.str();
}

// Data packets the fast runs jumped by periodic_jump (both-way runs), over all compare()s.
std::uint64_t periodic_total = 0;
// Catch-ups that took a forecast's state instead of stepping, over all compare()s.
std::uint64_t adoption_total = 0;
// Periodic jumps made with a period learned earlier (os_engine::learned_jump), over all
// compare()s; and the learned and detected jumps of the last compare's fast run.
std::uint64_t learned_total = 0, last_learned = 0, last_detected = 0;

// Returns the closed-form bytes of the fast run.
std::uint64_t compare(const link_timing& tm, const script& sc, const std::string& what) {
  const outcome fast = play(tm, sc, false), r = play(tm, sc, true);
  const outcome adopted = play(tm, sc, false, true);
  for (const outcome* fp : {&fast, &adopted}) {
    const outcome& f = *fp;
    const std::string how = what + (fp == &fast ? " (fast)" : " (fast, catching up from forecasts)");
    for (unsigned end = 0; end < 2; ++end)
      for (unsigned k = 0; k < 2; ++k) {
        BOOST_TEST(f.done[end][k].size() == sc.q[end][k].size(), how << " end " << end << " kind " << k << ": unfinished calls");
        BOOST_TEST(f.done[end][k] == r.done[end][k], how << " end " << end << " kind " << k);
      }
    for (unsigned d = 0; d < 2; ++d)
      BOOST_TEST(describe(f.st[d]) == describe(r.st[d]), how << " dir " << d);
    BOOST_TEST(f.trail == r.trail, how << ": statistics along the way");
    for (std::size_t i = 0; i < std::min(f.trail.size(), r.trail.size()); ++i)
      if (f.trail[i] != r.trail[i]) {
        BOOST_TEST_MESSAGE("first difference:\n  fast " << f.trail[i] << "\n  ref  " << r.trail[i]);
        break;
      }
  }
  const outcome& f = fast;
  adoption_total += adopted.adoptions;
  BOOST_TEST(fast.adoptions == 0u);
  BOOST_TEST(r.closed_form_bytes == 0u);
  BOOST_TEST(r.periodic_bytes == 0u);
  BOOST_TEST(r.learned_jumps == 0u);
  periodic_total += f.periodic_bytes;
  learned_total += f.learned_jumps;
  last_learned = f.learned_jumps;
  last_detected = f.detected_jumps;
  return f.closed_form_bytes;
}

// Same total both ways per direction, split into calls of the given sizes.
void add_stream(script& sc, unsigned d, const std::vector<std::uint64_t>& sends,
                const std::vector<std::uint64_t>& recvs, std::uint64_t send_delay,
                std::uint64_t recv_delay) {
  for (auto n : sends) sc.q[d][0].push_back({send_delay, n});
  for (auto n : recvs) sc.q[1 - d][1].push_back({recv_delay, n});
}

const link_timing os20 = timing(50'000, 0, 5.5, 4.0);  // supernode64's links

}  // namespace

// A ray frame: 8-byte header then 80-byte body, receiver ready; back to back.
BOOST_AUTO_TEST_CASE(ray_frames_one_way) {
  script sc;
  for (int i = 0; i < 20; ++i) add_stream(sc, 0, {8, 80}, {8, 80}, 0, 0);
  BOOST_TEST(compare(os20, sc, "frames") > 20u * 60u);
}

// The reverse direction starts mid-message (and again later), both hop counts.
BOOST_AUTO_TEST_CASE(reverse_traffic_mid_message) {
  for (std::uint64_t prop : {0ull, 87'500ull, 175'000ull}) {
    const link_timing tm = timing(50'000, prop, 5.5, 4.0);
    for (std::uint64_t start : {1ull, 2'000'000ull, 20'000'000ull, 20'012'345ull}) {
      script sc;
      add_stream(sc, 0, {200, 90}, {200, 90}, 0, 0);
      add_stream(sc, 1, {90}, {90}, start, 0);
      sc.q[1][0].push_back({3'000'000, 33});
      sc.q[0][1].push_back({0, 33});
      compare(tm, sc, "reverse at " + std::to_string(start) + " prop " + std::to_string(prop));
    }
  }
}

// The receiver is late (its receive comes while the first byte waits, or much later),
// and receives in pieces smaller than the messages.
BOOST_AUTO_TEST_CASE(late_receiver) {
  for (std::uint64_t late : {1ull, 300'000ull, 600'000ull, 50'000'000ull}) {
    script sc;
    add_stream(sc, 0, {90, 90}, {30, 60, 90}, 0, late);
    BOOST_TEST(compare(os20, sc, "late " + std::to_string(late)) > 0u);
  }
}

// Back to back with gaps of 0, 1 ps and a whole period between messages; one-byte
// messages; non-integer ratios between the period and the wire time.
BOOST_AUTO_TEST_CASE(back_to_back_and_short) {
  for (std::uint64_t gap : {0ull, 1ull, 575'000ull}) {
    script sc;
    for (int i = 0; i < 10; ++i) add_stream(sc, 0, {1, 2, 90}, {3, 90}, gap, 0);
    compare(os20, sc, "gap " + std::to_string(gap));
    compare(timing(100'000, 3, 2.0, 0.0), sc, "wire-bound gap " + std::to_string(gap));
  }
}

// Random scripts over random timings, both directions, all kinds of delays.
BOOST_AUTO_TEST_CASE(random_scripts) {
  std::mt19937_64 rng(20261213);
  std::uint64_t fast = 0;
  adoption_total = 0;
  learned_total = 0;
  // TRANSRAY_LINK_TRIALS=N runs more (a longer hunt; the default keeps the case short)
  const char* env = std::getenv("TRANSRAY_LINK_TRIALS");
  const int trials = env ? std::atoi(env) : 300;
  for (int trial = 0; trial < trials; ++trial) {
    const std::uint64_t T = std::uniform_int_distribution<std::uint64_t>(1, 4)(rng) * 50'000;
    const std::uint64_t prop = std::vector<std::uint64_t>{0, 1, 87'500, 3 * T}[rng() % 4];
    const double ack = std::vector<double>{0.0, 2.0, 5.5, 9.0}[rng() % 4];
    const double gap = std::vector<double>{0.0, 4.0, 6.5}[rng() % 3];
    const link_timing tm = timing(T, prop, ack, gap);
    script sc;
    const unsigned dirs = rng() % 3 == 0 ? 1 : 2;
    for (unsigned d = 0; d < dirs; ++d) {
      const unsigned calls = 1 + rng() % 5;
      std::uint64_t total = 0;
      for (unsigned i = 0; i < calls; ++i) {
        const std::uint64_t n = std::vector<std::uint64_t>{1, 2, 8, 80, 90, 300}[rng() % 6];
        const std::uint64_t delay = std::vector<std::uint64_t>{0, 0, 1, T / 2, 40 * T, 500 * T}[rng() % 6];
        sc.q[d][0].push_back({delay, n});
        total += n;
      }
      while (total > 0) {  // receives in other pieces
        const std::uint64_t n = std::min(total, std::vector<std::uint64_t>{1, 7, 90, 1000}[rng() % 4]);
        const std::uint64_t delay = std::vector<std::uint64_t>{0, 0, 1, 13 * T, 300 * T}[rng() % 5];
        sc.q[1 - d][1].push_back({delay, n});
        total -= n;
      }
    }
    fast += compare(tm, sc, "trial " + std::to_string(trial) + " T " + std::to_string(T) + " prop " + std::to_string(prop) + " ack " + std::to_string(ack) + " gap " + std::to_string(gap));
  }
  BOOST_TEST(fast > 10000u);  // the closed form did take over
  BOOST_TEST(adoption_total > 100u, "catch-ups from a forecast: " << adoption_total);
  BOOST_TEST(learned_total > 10u, "jumps with a learned period: " << learned_total);
  BOOST_TEST_MESSAGE("random scripts: jumps with a learned period " << learned_total);
}

// Both directions streaming at once (data one way while acks and data flow the other):
// every pair of message lengths 1..N and 8/80/90 (a ray frame's header and body), end 1
// starting at offsets on and off the bit grid (before, at and after end 0), with 0, 1 ps
// and 1.75 / 3.5 bit propagation, and back-to-back frames both ways.  The periodic jump
// must take over (else the test would pass by stepping).
BOOST_AUTO_TEST_CASE(both_ways_offsets_and_lengths) {
  periodic_total = 0;
  learned_total = 0;
  std::vector<std::uint64_t> lengths;
  for (std::uint64_t n = 1; n <= 12; ++n) lengths.push_back(n);
  for (std::uint64_t n : {8u, 80u, 90u, 200u}) lengths.push_back(n);
  for (std::uint64_t prop : {0ull, 1ull, 87'500ull, 175'000ull}) {
    const link_timing tm = timing(50'000, prop, 5.5, 4.0);
    for (std::uint64_t a : lengths)
      for (std::uint64_t b : {1ull, 2ull, 7ull, 8ull, 80ull, 90ull, 200ull})
        for (std::uint64_t off : {0ull, 1ull, 25'000ull, 574'999ull, 2'000'000ull, 13'312'345ull}) {
          script sc;
          add_stream(sc, 0, {a}, {a}, 0, 0);
          add_stream(sc, 1, {b}, {b}, off, 0);
          compare(tm, sc, "both ways " + std::to_string(a) + "/" + std::to_string(b) + " at " +
                              std::to_string(off) + " prop " + std::to_string(prop));
        }
    script frames;  // ray frames both ways, end 1 a third of a byte behind
    for (int i = 0; i < 10; ++i) {
      add_stream(frames, 0, {8, 80}, {8, 80}, 0, 0);
      add_stream(frames, 1, {8, 80}, {8, 80}, i == 0 ? 191'234 : 0, 0);
    }
    compare(tm, frames, "frames both ways prop " + std::to_string(prop));
  }
  // other timings: wire-bound (P = 11T), no gap, a long ack delay, a slow link
  for (const link_timing& tm : {timing(100'000, 3, 2.0, 0.0), timing(50'000, 0, 9.0, 6.5),
                                timing(200'000, 600'000, 5.5, 4.0), timing(50'000, 87'500, 0.0, 4.0)})
    for (std::uint64_t a : {1ull, 5ull, 90ull, 300ull})
      for (std::uint64_t off : {0ull, 1ull, 333'333ull, 5'000'000ull}) {
        script sc;
        add_stream(sc, 0, {a, 90}, {a, 90}, 0, 0);
        add_stream(sc, 1, {90, a}, {90, a}, off, 1);
        compare(tm, sc, "timing bit " + std::to_string(tm.bit_ps) + " both ways " +
                            std::to_string(a) + " at " + std::to_string(off));
      }
  BOOST_TEST(periodic_total > 10000u);
  BOOST_TEST(learned_total > 1000u, "jumps with a learned period: " << learned_total);
  BOOST_TEST_MESSAGE("both ways: jumps with a learned period " << learned_total);
}

// A run's tail in closed form (os_engine::finish_run): a one-way run that ends on a packet
// no receive covers, with an ack delay longer than a packet (15 bits), so the receive for
// the rest can come after the packet arrived but before its ack could start; the moment
// the packet's start bit was seen (t_seen) then sets the ack, and the rest of the
// transfer.  The second receive is swept across that window in quarter bits.
BOOST_AUTO_TEST_CASE(run_tail_with_a_long_ack_delay) {
  const link_timing tm = timing(50'000, 0, 15.0, 4.0);
  for (std::uint64_t delay = 0; delay <= 40 * 50'000; delay += 12'500) {
    script sc;
    sc.q[0][0].push_back({0, 20});
    sc.q[1][1].push_back({0, 8});
    sc.q[1][1].push_back({delay, 12});
    compare(tm, sc, "second receive " + std::to_string(delay) + " ps after the first");
  }
}

// A period found on one engine is jumped by another with the same timing from the same
// window, with the outcome of stepping (compare checks it against the reference engine):
// two ray frames crossing.  The timing is this test's own, so the first engine (or its
// forecast copies) must find the period with its probes; the second needs none.
BOOST_AUTO_TEST_CASE(learned_periods_carry_over) {
  const link_timing tm = timing(60'000, 0, 5.5, 4.0);
  script sc;
  add_stream(sc, 0, {8, 80}, {8, 80}, 0, 0);
  add_stream(sc, 1, {8, 80}, {8, 80}, 77'777, 0);
  compare(tm, sc, "first engine");
  const std::uint64_t first_detected = last_detected, first_learned = last_learned;
  compare(tm, sc, "second engine");
  BOOST_TEST_MESSAGE("jumps detected / learned: first engine " << first_detected << " / " << first_learned
                     << ", second " << last_detected << " / " << last_learned);
  BOOST_TEST(first_detected > 0u);
  BOOST_TEST(last_detected == 0u);
  BOOST_TEST(last_learned > 0u);
}
