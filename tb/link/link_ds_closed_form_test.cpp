// The DS engine's one-way jumps (ds_engine::one_way_jump, used by forecast, advance_before
// and prepare_input at the message fidelity) against the same engine stepping every
// event (reference mode: no jump, no period skipping).
// The calls are played by tb/link/call_script.h; each input is applied as engine_link
// applies it (prepare_input with the notices due at that instant, the call, a forecast on
// a copy).  Both engines see the same calls at the same times only as long as they agree,
// so any difference in a completion time, a notice, a statistic or the buffered bytes
// shows up.  Copies of the engine are also advanced to probe instants in the middle of
// runs (advance_before with a limit inside a jump) and their statistics compared.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "call_script.h"
#include "link/ds_engine.h"

using namespace transray::hw::link;

namespace {

using test::call;
struct script {
  std::vector<call> q[2][2];  // [end][0 = send, 1 = receive]
  std::vector<std::uint64_t> probes;  // instants at which a copy is advanced and compared
};

struct setup {
  link_timing tm;
  link_params p;
};

std::string describe(const direction_stats& s) {
  std::ostringstream o;
  o << "bytes " << s.bytes << " messages " << s.messages << " busy " << s.busy_ps << " data "
    << s.data_chars << " fcts " << s.fcts << " eops " << s.eops << " stalls " << s.credit_stalls
    << " last " << s.last_delivery_ps;
  return o.str();
}

std::string state(const ds_engine& e) {
  return describe(e.stats(0)) + " / " + describe(e.stats(1)) + " / available " +
         std::to_string(e.available(0)) + " " + std::to_string(e.available(1)) + " / next " +
         std::to_string(e.next_time()) + " busy " + std::to_string(e.busy_until(0)) + " " +
         std::to_string(e.busy_until(1));
}

struct outcome {
  std::vector<std::uint64_t> done[2][2];  // completion times, per script entry
  std::vector<std::string> trail;         // state, notices and forecasts at every call
  std::vector<std::string> probes;        // state of copies advanced to the probe instants
  std::string final_state;
  std::uint64_t closed_form_chars = 0;
};

outcome play(const setup& su, const script& sc, bool reference) {
  ds_engine e(su.tm, su.p);
  e.set_reference(reference);
  ds_engine f = e;
  outcome o;
  std::size_t next_probe = 0;
  forecast_sink sink;
  test::play_calls(
      sc.q, o.done, 200000,
      [&](unsigned end, unsigned k, std::uint64_t t, std::uint64_t id, std::uint64_t n, step_output& out) {
        unsigned buffered_now = 0;
        e.prepare_input(t, buffered_now);  // as engine_link's message fidelity does
        o.trail.push_back(std::to_string(t) + ": " + state(e) + " / due now " + std::to_string(buffered_now));
        test::apply_call(e, end, k, t, id, n, out);
      },
      [&](test::call_slots& s) {
        test::forecast_copy(e, f, sink, s);
        std::ostringstream n;
        n << " notices " << sink.first_buffered[0] << " " << sink.first_buffered[1] << " forecast";
        for (auto& row : s)
          for (auto& sl : row)
            if (sl.busy && !sl.immediate) n << " " << sl.done_at;
        o.trail.back() += n.str();
      },
      [&](std::uint64_t t) {  // probes before t: a copy advanced there (a limit inside a run)
        for (; next_probe < sc.probes.size() && sc.probes[next_probe] < t; ++next_probe) {
          ds_engine c = e;
          c.advance_before(sc.probes[next_probe] + 1);
          o.probes.push_back(std::to_string(sc.probes[next_probe]) + ": " + state(c));
        }
      });
  e.advance_before(never);
  o.final_state = state(e);
  // The main engine's count only: each forecast runs on a copy of e (test::forecast_copy),
  // which starts from e's count, so adding the copy's would count characters twice.
  o.closed_form_chars = e.closed_form_chars();
  return o;
}

// Returns the characters the fast engine jumped.
std::uint64_t compare(const setup& su, const script& sc, const std::string& what) {
  const outcome fo = play(su, sc, false), r = play(su, sc, true);
  for (unsigned end = 0; end < 2; ++end)
    for (unsigned k = 0; k < 2; ++k) {
      BOOST_TEST(fo.done[end][k].size() == sc.q[end][k].size(), what << " end " << end << " kind " << k << ": unfinished calls");
      BOOST_TEST(fo.done[end][k] == r.done[end][k], what << " end " << end << " kind " << k);
    }
  BOOST_TEST(fo.final_state == r.final_state, what << ": final state");
  BOOST_TEST(fo.trail == r.trail, what << ": state along the way");
  for (std::size_t i = 0; i < std::min(fo.trail.size(), r.trail.size()); ++i)
    if (fo.trail[i] != r.trail[i]) {
      BOOST_TEST_MESSAGE("first difference:\n  fast " << fo.trail[i] << "\n  ref  " << r.trail[i]);
      break;
    }
  BOOST_TEST(fo.probes == r.probes, what << ": probes");
  for (std::size_t i = 0; i < std::min(fo.probes.size(), r.probes.size()); ++i)
    if (fo.probes[i] != r.probes[i]) {
      BOOST_TEST_MESSAGE("first probe difference:\n  fast " << fo.probes[i] << "\n  ref  " << r.probes[i]);
      break;
    }
  BOOST_TEST(r.closed_form_chars == 0u);
  if (fo.trail != r.trail || fo.probes != r.probes || fo.final_state != r.final_state) {
    std::ostringstream o;  // the script, to replay it as a scripted case
    for (unsigned end = 0; end < 2; ++end)
      for (unsigned k = 0; k < 2; ++k) {
        o << "\n  end " << end << (k ? " receives" : " sends") << ":";
        for (const auto& c : sc.q[end][k]) o << " {" << c.delay << ", " << c.n << "}";
      }
    o << "\n  probes:";
    for (auto t : sc.probes) o << " " << t;
    BOOST_TEST_MESSAGE(what << " script:" << o.str());
  }
  return fo.closed_form_chars;
}

setup make(std::uint64_t bit_ps, std::uint64_t prop, unsigned fcts = 7, bool eop = true) {
  setup s;
  s.tm.bit_ps = bit_ps;
  s.tm.prop_ps = prop;
  s.p.ds_rx_buffer_fcts = fcts;
  s.p.ds_eop = eop;
  return s;
}

void add_stream(script& sc, unsigned d, const std::vector<std::uint64_t>& sends,
                const std::vector<std::uint64_t>& recvs, std::uint64_t send_delay,
                std::uint64_t recv_delay) {
  for (auto n : sends) sc.q[d][0].push_back({send_delay, n});
  for (auto n : recvs) sc.q[1 - d][1].push_back({recv_delay, n});
}

void probe_every(script& sc, std::uint64_t from, std::uint64_t step, std::uint64_t to) {
  for (std::uint64_t t = from; t < to; t += step) sc.probes.push_back(t);
}

const setup ds100 = make(10'000, 0);  // the machine's 100 Mbit/s DS links

}  // namespace

// Ray frames (8-byte header, 80-byte body) one way, receiver ready; back to back.
BOOST_AUTO_TEST_CASE(ray_frames_one_way) {
  for (std::uint64_t prop : {0ull, 1ull, 35'000ull, 400'000ull}) {
    script sc;
    for (int i = 0; i < 20; ++i) add_stream(sc, 0, {8, 80}, {8, 80}, 0, 0);
    probe_every(sc, 77'777, 333'331, 20'000'000);
    BOOST_TEST(compare(make(10'000, prop), sc, "frames prop " + std::to_string(prop)) > 20u * 60u);
  }
}

// One long message and messages of every size class, one way.
BOOST_AUTO_TEST_CASE(message_sizes) {
  for (std::uint64_t n : {1ull, 2ull, 7ull, 8ull, 9ull, 15ull, 16ull, 17ull, 55ull, 56ull, 57ull,
                          63ull, 64ull, 65ull, 90ull, 500ull, 1999ull, 2000ull}) {
    script sc;
    add_stream(sc, 0, {n, n}, {n, n}, 0, 0);
    probe_every(sc, 12'345, 97'003, 2 * n * 100'000 + 1'000'000);
    compare(ds100, sc, "size " + std::to_string(n));
    script nb = sc;  // no EOPs
    compare(make(10'000, 0, 7, false), nb, "no eop size " + std::to_string(n));
  }
  script big;
  add_stream(big, 1, {2000}, {2000}, 0, 0);
  // A long run: the period skipper takes it until jump_max_chars characters are left to
  // start, and the jump takes those.
  const std::uint64_t jumped = compare(ds100, big, "2000 bytes end 1");
  BOOST_TEST_MESSAGE("2000 bytes: " << jumped << " characters jumped");
  BOOST_TEST(jumped == ds_engine::jump_max_chars);
}

// The receiver is late (posted after the first bytes arrived, or much later), posted
// mid-run, and receives in pieces smaller than the messages.
BOOST_AUTO_TEST_CASE(late_receivers) {
  for (std::uint64_t late : {1ull, 5'000ull, 90'000ull, 600'000ull, 3'333'333ull, 50'000'000ull}) {
    script sc;
    add_stream(sc, 0, {90, 300}, {30, 60, 7, 293}, 0, late);
    probe_every(sc, 1, 211'111, 60'000'000);
    compare(ds100, sc, "late " + std::to_string(late));
    compare(make(10'000, 250'000), sc, "late " + std::to_string(late) + " far");
  }
}

// A message in the reverse direction starts mid-run (and later again): the jump must stop
// where the reverse traffic begins.
BOOST_AUTO_TEST_CASE(reverse_traffic_mid_run) {
  for (std::uint64_t prop : {0ull, 1ull, 35'000ull, 175'000ull}) {
    const setup su = make(10'000, prop);
    for (std::uint64_t start : {1ull, 80'000ull, 2'000'000ull, 5'000'001ull, 5'004'999ull}) {
      script sc;
      add_stream(sc, 0, {500, 90}, {500, 90}, 0, 0);
      add_stream(sc, 1, {90}, {90}, start, 0);
      sc.q[1][0].push_back({300'000, 33});
      sc.q[0][1].push_back({0, 33});
      probe_every(sc, 4'321, 123'457, 12'000'000);
      compare(su, sc, "reverse at " + std::to_string(start) + " prop " + std::to_string(prop));
    }
  }
}

// Back to back with gaps of 0, 1 ps, half a NULL and a character; one-byte messages;
// credit-bound links (a small buffer, a long propagation).
BOOST_AUTO_TEST_CASE(back_to_back_and_credit_bound) {
  for (std::uint64_t gap : {0ull, 1ull, 40'000ull, 100'000ull}) {
    script sc;
    for (int i = 0; i < 10; ++i) add_stream(sc, 0, {1, 2, 90}, {3, 90}, gap, 0);
    probe_every(sc, 3, 55'555, 15'000'000);
    compare(ds100, sc, "gap " + std::to_string(gap));
    compare(make(10'000, 0, 1), sc, "8-char buffer gap " + std::to_string(gap));
    compare(make(10'000, 1'000'000, 2), sc, "credit-bound gap " + std::to_string(gap));
    compare(make(33'333, 333'333, 7), sc, "30 Mbit/s gap " + std::to_string(gap));
  }
}

// Random scripts over random timings, both directions, all kinds of delays.
BOOST_AUTO_TEST_CASE(random_scripts) {
  std::mt19937_64 rng(20261213);
  std::uint64_t fast = 0;
  // TRANSRAY_LINK_TRIALS=N runs more (a longer hunt; the default keeps the case short)
  const char* env = std::getenv("TRANSRAY_LINK_TRIALS");
  const int trials = env ? std::atoi(env) : 300;
  for (int trial = 0; trial < trials; ++trial) {
    const std::uint64_t T = std::vector<std::uint64_t>{5'000, 10'000, 10'000, 33'333, 100'000}[rng() % 5];
    const std::uint64_t prop = std::vector<std::uint64_t>{0, 0, 1, T / 2, 3 * T, 47 * T + 13}[rng() % 6];
    const unsigned fcts = std::vector<unsigned>{1, 2, 7, 7}[rng() % 4];
    const bool eop = rng() % 5 != 0;
    const setup su = make(T, prop, fcts, eop);
    script sc;
    const unsigned dirs = rng() % 3 == 0 ? 1 : 2;
    std::uint64_t span = 0;
    for (unsigned d = 0; d < dirs; ++d) {
      const unsigned calls = 1 + rng() % 5;
      std::uint64_t total = 0;
      for (unsigned i = 0; i < calls; ++i) {
        std::uint64_t n = std::vector<std::uint64_t>{1, 2, 8, 80, 90, 300, 0}[rng() % 7];
        if (n == 0) n = 1 + rng() % 2000;
        const std::uint64_t delay = std::vector<std::uint64_t>{0, 0, 1, T / 2, 40 * T, 500 * T}[rng() % 6];
        sc.q[d][0].push_back({delay, n});
        total += n;
        span += delay + n * 12 * T;
      }
      while (total > 0) {  // receives in other pieces
        const std::uint64_t n = std::min(total, std::vector<std::uint64_t>{1, 7, 90, 1000}[rng() % 4]);
        const std::uint64_t delay = std::vector<std::uint64_t>{0, 0, 1, 13 * T, 300 * T}[rng() % 5];
        sc.q[1 - d][1].push_back({delay, n});
        total -= n;
        span += delay;
      }
    }
    for (int i = 0; i < 8; ++i) sc.probes.push_back(rng() % (span + 1));
    std::sort(sc.probes.begin(), sc.probes.end());
    fast += compare(su, sc, "trial " + std::to_string(trial) + " T " + std::to_string(T) +
                                " prop " + std::to_string(prop) + " fcts " + std::to_string(fcts) +
                                " eop " + std::to_string(eop));
  }
  BOOST_TEST_MESSAGE("random scripts: " << fast << " characters jumped");
  BOOST_TEST(fast > 20000u);  // the jump did take over
}

// Ties, swept: the reverse direction's last character or FCT ending at the instant an FCT
// of the run is queued (the wire's decision sees nothing, the FCT waits a NULL), and an
// FCT crediting the sender at the instant of a character decision (the decision does not
// see it).  Offsets and propagation delays in steps of half a bit, buffers of 1, 2 and 7
// FCTs.
BOOST_AUTO_TEST_CASE(tie_sweep) {
  const std::uint64_t T = 10'000;
  std::uint64_t fast = 0;
  for (unsigned fcts : {1u, 2u, 7u})
    for (std::uint64_t prop = 0; prop <= 40 * T; prop += T / 2) {
      const setup su = make(T, prop, fcts);
      script sc;
      add_stream(sc, 0, {200, 3}, {200, 3}, 0, 0);
      fast += compare(su, sc, "credit sweep fcts " + std::to_string(fcts) + " prop " + std::to_string(prop));
    }
  for (std::uint64_t prop : {std::uint64_t{0}, T / 2, T, 3 * T})
    for (std::uint64_t off = 0; off <= 60 * T; off += T / 2)
      for (std::uint64_t rev : {1ull, 9ull}) {
        const setup su = make(T, prop);
        script sc;
        add_stream(sc, 1, {rev}, {rev}, 0, 0);
        add_stream(sc, 0, {90}, {90}, off, 0);
        fast += compare(su, sc, "reverse tail sweep prop " + std::to_string(prop) + " off " +
                                    std::to_string(off) + " rev " + std::to_string(rev));
      }
  // a receive posted while the stream runs into the buffer: the FCTs it frees go out while
  // the next characters arrive, one of which may queue an FCT as the last one ends
  for (std::uint64_t prop : {std::uint64_t{0}, T / 2, T, 3 * T})
    for (std::uint64_t late = 200 * T; late <= 240 * T; late += T / 2)
      for (std::uint64_t piece : {3ull, 20ull}) {
        const setup su = make(T, prop);
        script sc;
        add_stream(sc, 0, {400}, {piece, 400 - piece}, 0, late);
        fast += compare(su, sc, "late receive sweep prop " + std::to_string(prop) + " late " +
                                    std::to_string(late) + " piece " + std::to_string(piece));
      }
  // two scripts a 30 000-trial random hunt found to reach a tie (an FCT of the run queued
  // at the very instant wire 1-d finished the previous one): only these two, of 30 000,
  // tell `q < e` from `q <= e` in the FCT start rule
  {
    script sc;
    sc.q[0][0] = {{400000, 1}, {5000000, 80}, {0, 2}, {0, 80}, {1, 1}};
    sc.q[0][1] = {{0, 1}, {3000000, 310}};
    sc.q[1][0] = {{5000, 1}, {0, 1}, {0, 8}, {0, 1}, {5000, 300}};
    sc.q[1][1] = {{130000, 1}, {130000, 90}, {0, 73}};
    sc.probes = {3463276, 9235578, 13779289, 16110175, 18368221, 31305864, 33657011, 61383295};
    fast += compare(make(10'000, 30'000), sc, "found tie 1");
  }
  {
    script sc;
    sc.q[0][0] = {{2500, 80}, {2500, 300}, {0, 90}};
    sc.q[0][1] = {{65000, 90}, {1500000, 1}, {0, 90}, {65000, 1000}, {1500000, 576}};
    sc.q[1][0] = {{200000, 80}, {200000, 760}, {0, 300}, {1, 80}, {0, 537}};
    sc.q[1][1] = {{0, 7}, {0, 463}};
    sc.probes = {19010820, 42185942, 46016661, 56950081, 64582288, 80816906, 81516213, 109677842};
    fast += compare(make(5'000, 15'000), sc, "found tie 2");
  }
  BOOST_TEST_MESSAGE("tie sweep: " << fast << " characters jumped");
  BOOST_TEST(fast > 10000u);
}
