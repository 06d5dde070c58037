// Crossbar: hop delay through one and two switches at every fidelity, configuration
// latency, enquire/reset/disconnect, arbitration order and queueing delay, 72-port
// sizing and refusals, traced connection state.  One process per case.
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <random>
#include <chrono>
#include <cstdio>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <unistd.h>

#include <systemc>

#include "common/read_text.h"
#include "link/link_if.h"
#include "switch/crossbar.h"
#include "switch/fabric.h"
#include "trace/trace.h"

using namespace transray::hw;
using sc_core::sc_time;
using sc_core::SC_PS;
using sc_core::SC_NS;
using sc_core::SC_US;

namespace {

sc_time ps(std::uint64_t v) { return sc_time(static_cast<double>(v), SC_PS); }
sc_time now() { return sc_core::sc_time_stamp(); }

link::link_params data_link(link::protocol p, link::fidelity f, std::uint64_t rate) {
  link::link_params lp;
  lp.proto = p;
  lp.level = f;
  lp.rate_bps = rate;
  return lp;
}

std::vector<std::uint8_t> pattern(std::size_t n, unsigned seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(i * 131 + seed * 17 + (i >> 8));
  return v;
}

// One transfer of `n` bytes from tx to rx starting at `start`; records when the sender
// returned, when the receiver had everything, and what arrived.
struct transfer {
  std::vector<std::uint8_t> sent, got;
  sc_time send_done, receive_done;
  void spawn(link::link_end_if& tx, link::link_end_if& rx, std::size_t n, sc_time start,
             unsigned seed) {
    sent = pattern(n, seed);
    got.assign(n, 0);
    sc_core::sc_spawn([this, &tx, start] {
      sc_core::wait(start);
      tx.send(sent.data(), sent.size());
      send_done = now();
    });
    sc_core::sc_spawn([this, &rx] {
      rx.receive(got.data(), got.size());
      receive_done = now();
    });
  }
};

// DS-links send NULLs forever: stop once every transfer has finished at both ends.
void stop_when_done(std::vector<transfer*> ts) {
  sc_core::sc_spawn([ts] {
    for (;;) {
      bool done = true;
      for (const transfer* t : ts)
        done = done && t->send_done != sc_core::SC_ZERO_TIME && t->receive_done != sc_core::SC_ZERO_TIME;
      if (done) break;
      sc_core::wait(sc_time(1, SC_US));
    }
    sc_core::sc_stop();
  });
}

// A chain of `switches` crossbars (4 ports each): device A on switch 0 port 0, device B
// on the last switch's port 1, switch i port 3 trunked to switch i+1 port 2, every
// switch preset so A and B are joined (hops = switches).
struct chain {
  std::vector<std::unique_ptr<xbar::crossbar>> xs;
  std::unique_ptr<xbar::fabric> fab;
  link::link_end_if* a = nullptr;
  link::link_end_if* b = nullptr;

  chain(const std::string& prefix, int switches, const link::link_params& lp,
        double hop_delay_bits = 1.75) {
    std::vector<xbar::crossbar*> raw;
    for (int i = 0; i < switches; ++i) {
      xbar::crossbar_params p;
      p.ports = 4;
      p.hop_delay_bits = hop_delay_bits;
      xs.push_back(std::make_unique<xbar::crossbar>((prefix + "_x" + std::to_string(i)).c_str(), p));
      raw.push_back(xs.back().get());
    }
    xbar::fabric_params fp;
    fp.link = lp;
    fp.pool.assign(switches, 0);
    fp.pool.back() = 1;  // one link, for the one path of length `switches`
    fab = std::make_unique<xbar::fabric>((prefix + "_fabric").c_str(), raw, fp);
    for (int i = 0; i + 1 < switches; ++i) fab->trunk(*xs[i], 3, *xs[i + 1], 2);
    a = &fab->attach(*xs[0], 0, prefix + ".A");
    b = &fab->attach(*xs.back(), 1, prefix + ".B");
    for (int i = 0; i < switches; ++i) {
      const int left = i == 0 ? 0 : 2, right = i + 1 == switches ? 1 : 3;
      xs[i]->preset({xbar::cmd_link_pair, static_cast<std::uint8_t>(left),
                     static_cast<std::uint8_t>(right)});
    }
  }
};

// Through h switches, a transfer must take exactly what a direct link with hops = h
// takes (the fabric composes, it does not store and forward), and one byte arrives
// exactly h hop delays after it would on a direct cable: 11 bit times (OS) / 10 (DS).
void hop_delay_case(link::protocol proto, link::fidelity level, std::uint64_t rate,
                    std::size_t n_long) {
  const link::link_params lp = data_link(proto, level, rate);
  chain one("one", 1, lp), two("two", 2, lp);
  // Direct reference links with hops 0, 1, 2 (same parameters).
  std::vector<std::unique_ptr<link::link_if>> direct;
  for (unsigned h = 0; h <= 2; ++h) {
    link::link_params d = lp;
    d.hops = h;
    d.hop_delay_bits = 1.75;
    direct.push_back(link::make_link("direct" + std::to_string(h), d));
  }
  BOOST_CHECK_EQUAL(one.fab->peer(0), 1);
  unsigned hops = 0;
  BOOST_CHECK_EQUAL(two.fab->peer(1, &hops), 0);
  BOOST_CHECK_EQUAL(hops, 2u);
  transfer t1_short, t1_long, t2_short, t2_long, d_short[3], d_long[3];
  const sc_time later = sc_time(1, sc_core::SC_MS);
  t1_short.spawn(*one.a, *one.b, 1, sc_core::SC_ZERO_TIME, 1);
  t1_long.spawn(*one.b, *one.a, n_long, later, 2);
  t2_short.spawn(*two.a, *two.b, 1, sc_core::SC_ZERO_TIME, 3);
  t2_long.spawn(*two.b, *two.a, n_long, later, 4);
  for (unsigned h = 0; h <= 2; ++h) {
    d_short[h].spawn(direct[h]->end(0), direct[h]->end(1), 1, sc_core::SC_ZERO_TIME, 1);
    d_long[h].spawn(direct[h]->end(1), direct[h]->end(0), n_long, later, 2);
  }
  std::vector<transfer*> all{&t1_short, &t1_long, &t2_short, &t2_long};
  for (unsigned h = 0; h <= 2; ++h) all.insert(all.end(), {&d_short[h], &d_long[h]});
  stop_when_done(all);
  sc_core::sc_start();
  const link::link_timing tm = direct[1]->timing();
  BOOST_TEST_MESSAGE("bit " << tm.bit_ps << " ps, hop " << tm.hop_ps << " ps");
  BOOST_CHECK_EQUAL(tm.hop_ps, static_cast<std::uint64_t>(1.75 * tm.bit_ps + 0.5));
  // Direct OS cable: one 11-bit packet, nothing else.  (A DS-link's first data character
  // waits for the NULL stream's next character boundary, so only the hop difference is
  // independent of the link model there.)
  if (proto == link::protocol::os) BOOST_CHECK(d_short[0].receive_done == ps(11 * tm.bit_ps));
  BOOST_CHECK(t1_short.receive_done == d_short[0].receive_done + ps(tm.hop_ps));
  BOOST_CHECK(t2_short.receive_done == d_short[0].receive_done + ps(2 * tm.hop_ps));
  BOOST_CHECK(t1_short.receive_done == d_short[1].receive_done);
  BOOST_CHECK(t2_short.receive_done == d_short[2].receive_done);
  BOOST_CHECK(t1_short.send_done == d_short[1].send_done);
  BOOST_CHECK(t2_short.send_done == d_short[2].send_done);
  // Long transfers: identical to the direct link with the same hop count, both ends.
  BOOST_CHECK(t1_long.receive_done == d_long[1].receive_done);
  BOOST_CHECK(t1_long.send_done == d_long[1].send_done);
  BOOST_CHECK(t2_long.receive_done == d_long[2].receive_done);
  BOOST_CHECK(t2_long.send_done == d_long[2].send_done);
  BOOST_CHECK(t1_long.got == t1_long.sent);
  BOOST_CHECK(t2_long.got == t2_long.sent);
  BOOST_CHECK(t2_short.got == t2_short.sent);
  // Hops cost time on long OS transfers too (acks cross the switches).
  if (proto == link::protocol::os) BOOST_CHECK(t2_long.receive_done > d_long[0].receive_done);
  const double secs0 = (d_long[0].receive_done - later).to_seconds();
  const double secs1 = (t1_long.receive_done - later).to_seconds();
  const double secs2 = (t2_long.receive_done - later).to_seconds();
  std::printf("hop_delay %s/%s %llu bit/s, %zu bytes: direct %.3f MB/s, 1 switch %.3f MB/s, "
              "2 switches %.3f MB/s; 1-byte latency %.1f / %.1f / %.1f ns\n",
              link::to_string(proto), link::to_string(level),
              static_cast<unsigned long long>(rate), n_long, n_long / secs0 / 1e6,
              n_long / secs1 / 1e6, n_long / secs2 / 1e6,
              d_short[0].receive_done.to_seconds() * 1e9, t1_short.receive_done.to_seconds() * 1e9,
              t2_short.receive_done.to_seconds() * 1e9);
}

// Configuration-link arithmetic for an OS-link at message level, independent of the link
// model: byte k starts every max(11, ack_delay + 2 + gap) bit times (the sender waits for
// each byte's ack, sent ack_delay after the start bit); the switch has the last of n
// bytes 11 bit times after its start, and applies it `settle` later.
sc_time config_latency(const link::link_params& cfg, unsigned n, sc_time settle) {
  const link::link_timing t = link::derive_timing(cfg);
  const std::uint64_t period = std::max<std::uint64_t>(11 * t.bit_ps, t.ack_delay_ps + 2 * t.bit_ps + t.gap_ps);
  return ps((n - 1) * period + 11 * t.bit_ps) + settle;
}
sc_time enquire_latency(const link::link_params& cfg, sc_time settle) {
  const link::link_timing t = link::derive_timing(cfg);
  return config_latency(cfg, 2, settle) + ps(11 * t.bit_ps);
}

}  // namespace

BOOST_AUTO_TEST_CASE(hop_delay_os_message) {
  hop_delay_case(link::protocol::os, link::fidelity::message, 20'000'000, 1000);
}
BOOST_AUTO_TEST_CASE(hop_delay_os_character) {
  hop_delay_case(link::protocol::os, link::fidelity::character, 20'000'000, 300);
}
BOOST_AUTO_TEST_CASE(hop_delay_os_bit) {
  hop_delay_case(link::protocol::os, link::fidelity::bit, 10'000'000, 64);
}
BOOST_AUTO_TEST_CASE(hop_delay_ds_message) {
  hop_delay_case(link::protocol::ds, link::fidelity::message, 100'000'000, 1000);
}
BOOST_AUTO_TEST_CASE(hop_delay_ds_bit) {
  hop_delay_case(link::protocol::ds, link::fidelity::bit, 100'000'000, 64);
}

// connect at t = 0; a sender already waiting on the unconnected port gets through as
// soon as the setting takes effect: config latency + one byte + one hop.
BOOST_AUTO_TEST_CASE(reconfiguration_latency) {
  xbar::crossbar_params p;
  p.ports = 8;
  xbar::crossbar x("xbar", p);
  xbar::fabric_params fp;
  fp.link = data_link(link::protocol::os, link::fidelity::message, 20'000'000);
  xbar::fabric fab("fabric", {&x}, fp);
  link::link_end_if& a = fab.attach(x, 2, "A");
  link::link_end_if& b = fab.attach(x, 5, "B");
  const sc_time expect_connect = config_latency(p.config_link, 3, p.settle);
  const sc_time expect_enquire = enquire_latency(p.config_link, p.settle);
  sc_time connected, enquired, disconnected;
  int enquire_reply = -2;
  transfer t;
  t.spawn(a, b, 1, sc_core::SC_ZERO_TIME, 9);
  sc_core::sc_spawn([&] {
    x.link_pair(0, 2, 5);
    connected = now();
    const sc_time t0 = now();
    enquire_reply = x.enquire(0, 5);
    enquired = now() - t0;
    const sc_time t1 = now();
    x.disconnect_output(0, 5);
    disconnected = now() - t1;
  });
  sc_core::sc_start();
  BOOST_TEST_MESSAGE("connect " << connected << ", enquire " << enquired);
  BOOST_CHECK(connected == expect_connect);  // 3.4 us of bytes + 0.2 us settle at 10 Mbit/s
  BOOST_CHECK(connected == sc_time(3.6, SC_US));
  BOOST_CHECK(enquired == expect_enquire);
  BOOST_CHECK_EQUAL(enquire_reply, 2);
  BOOST_CHECK(disconnected == config_latency(p.config_link, 2, p.settle));
  const link::link_timing dt = link::derive_timing(fp.link);
  BOOST_CHECK(t.receive_done == connected + ps(11 * dt.bit_ps + dt.hop_ps));
  BOOST_CHECK(t.got == t.sent);
  BOOST_CHECK_EQUAL(fab.stats().waits_for_path, 2u);  // the sender and the receiver
  BOOST_CHECK_EQUAL(fab.peer(0), -1);                 // disconnected at the end
  std::printf("reconfiguration: connect %.3f us, enquire %.3f us, disconnect_output %.3f us "
              "(config link %llu bit/s, settle %.3f us)\n",
              connected.to_seconds() * 1e6, enquired.to_seconds() * 1e6,
              disconnected.to_seconds() * 1e6,
              static_cast<unsigned long long>(p.config_link.rate_bps), p.settle.to_seconds() * 1e6);
}

BOOST_AUTO_TEST_CASE(enquire_reset_disconnect) {
  xbar::crossbar_params p;
  p.ports = 16;
  xbar::crossbar x("xbar", p);
  sc_core::sc_spawn([&] {
    x.connect(0, 3, 12);  // 3 drives 12
    BOOST_CHECK_EQUAL(x.enquire(0, 12), 3);
    BOOST_CHECK_EQUAL(x.enquire(0, 3), -1);  // one-way: 3's own output is not driven
    x.connect(0, 3, 13);                     // fan-out is a legal switch state
    BOOST_CHECK_EQUAL(x.enquire(0, 13), 3);
    x.link_pair(0, 7, 9);
    BOOST_CHECK_EQUAL(x.enquire(0, 7), 9);
    BOOST_CHECK_EQUAL(x.enquire(0, 9), 7);
    x.disconnect_pair(0, 7, 9);
    BOOST_CHECK_EQUAL(x.enquire(0, 7), -1);
    BOOST_CHECK_EQUAL(x.enquire(0, 9), -1);
    x.disconnect_output(0, 13);
    BOOST_CHECK_EQUAL(x.driver_of(13), -1);
    BOOST_CHECK_EQUAL(x.driver_of(12), 3);
    x.link_pair(0, 0, 15);
    x.reset(0);
    for (int o = 0; o < 16; ++o) BOOST_CHECK_EQUAL(x.driver_of(o), -1);
    BOOST_CHECK_EQUAL(x.enquire(0, 12), -1);
    // Several commands in one request, replies in order.
    const auto r = x.configure(0, {xbar::cmd_link_pair, 1, 2, xbar::cmd_enquire, 1,
                                   xbar::cmd_connect, 4, 1, xbar::cmd_enquire, 1});
    BOOST_CHECK(r == (std::vector<std::uint8_t>{2, 4}));
  });
  sc_core::sc_start();
  BOOST_CHECK_EQUAL(x.stats().refused, 0u);
  BOOST_CHECK_EQUAL(x.stats().commands, 19u);
}

// Three requesters, each one connect (3.6 us of configuration-link time).
static void arbitration_case(xbar::arbitration policy, const std::vector<double>& start_us,
                             const std::vector<int>& expected_order) {
  xbar::crossbar_params p;
  p.ports = 8;
  p.policy = policy;
  p.requesters = 3;
  xbar::crossbar x("xbar", p);
  const sc_time s = config_latency(p.config_link, 3, p.settle);
  std::vector<int> order;
  std::vector<sc_time> done(3), asked(3);
  for (int r = 0; r < 3; ++r)
    sc_core::sc_spawn([&, r] {
      sc_core::wait(sc_time(start_us[r], SC_US));
      asked[r] = now();
      x.connect(r, r, 4 + r);
      done[r] = now();
      order.push_back(r);
    });
  sc_core::sc_start();
  BOOST_CHECK(order == expected_order);
  // Served back to back from the first arrival: the k-th served finishes at first + k*S.
  const sc_time first = asked[expected_order[0]];
  sc_time total_wait;
  for (int k = 0; k < 3; ++k) {
    const int r = expected_order[k];
    BOOST_CHECK(done[r] == first + s * static_cast<double>(k + 1));
    total_wait += (first + s * static_cast<double>(k)) - asked[r];
  }
  const auto& st = x.arbitration_stats();
  BOOST_CHECK_EQUAL(st.requests, 3u);
  BOOST_CHECK_EQUAL(st.queued, 2u);
  BOOST_CHECK(st.total_wait == total_wait);
  for (int r = 0; r < 3; ++r) BOOST_CHECK_EQUAL(x.driver_of(4 + r), r);
  std::printf("arbitration %s: order %d %d %d, service %.3f us each, total queueing %.3f us\n",
              xbar::to_string(policy), order[0], order[1], order[2], s.to_seconds() * 1e6,
              st.total_wait.to_seconds() * 1e6);
}

BOOST_AUTO_TEST_CASE(arbitration_simultaneous) {
  // All at t = 0: both policies serve by requester id.
  arbitration_case(xbar::arbitration::fifo, {0, 0, 0}, {0, 1, 2});
}
BOOST_AUTO_TEST_CASE(arbitration_fifo) {
  arbitration_case(xbar::arbitration::fifo, {2, 1, 0}, {2, 1, 0});
}
BOOST_AUTO_TEST_CASE(arbitration_fixed_priority) {
  arbitration_case(xbar::arbitration::fixed_priority, {2, 1, 0}, {2, 0, 1});
}

// The seed's rejected scheme: a connection per ray.  k workers ask at the same instant for
// connect + disconnect (two requests each); the configuration link serialises them.
BOOST_AUTO_TEST_CASE(per_ray_bottleneck) {
  const int k = 16;
  xbar::crossbar_params p;
  p.ports = 72;
  p.requesters = k;
  p.config_link.rate_bps = 20'000'000;
  xbar::crossbar x("xbar", p);
  for (int r = 0; r < k; ++r)
    sc_core::sc_spawn([&, r] {
      x.link_pair(r, 2 * r, 2 * r + 1);
      x.disconnect_pair(r, 2 * r, 2 * r + 1);
    });
  sc_core::sc_start();
  const auto& st = x.arbitration_stats();
  BOOST_CHECK_EQUAL(st.requests, static_cast<std::uint64_t>(2 * k));
  const sc_time c = config_latency(p.config_link, 3, p.settle);
  BOOST_CHECK(now() == c * static_cast<double>(2 * k));
  std::printf("per-ray reconfiguration, %d simultaneous requesters, config link 20 Mbit/s: "
              "%.3f us per command, all done after %.3f us, mean queueing %.3f us, max %.3f us, "
              "%llu of %llu requests queued\n",
              k, c.to_seconds() * 1e6, now().to_seconds() * 1e6,
              st.total_wait.to_seconds() * 1e6 / st.requests, st.max_wait.to_seconds() * 1e6,
              static_cast<unsigned long long>(st.queued),
              static_cast<unsigned long long>(st.requests));
}

BOOST_AUTO_TEST_CASE(ports_72_and_out_of_range) {
  xbar::crossbar x("xbar");  // default: the Supernode's 72
  BOOST_CHECK_EQUAL(x.ports(), 72);
  BOOST_CHECK_THROW(xbar::crossbar("too_big", [] {
                      xbar::crossbar_params p;
                      p.ports = 256;
                      return p;
                    }()),
                    std::invalid_argument);
  BOOST_CHECK_THROW(xbar::crossbar("empty", [] {
                      xbar::crossbar_params p;
                      p.ports = 0;
                      return p;
                    }()),
                    std::invalid_argument);
  std::string msg_out, msg_bytes, msg_in;
  sc_core::sc_spawn([&] {
    x.link_pair(0, 0, 71);
    BOOST_CHECK_EQUAL(x.enquire(0, 71), 0);
    BOOST_CHECK_EQUAL(x.enquire(0, 0), 71);
    const sc_time t0 = now();
    try {
      x.connect(0, 0, 72);
    } catch (const std::out_of_range& e) {
      msg_out = e.what();
    }
    try {
      x.connect(0, -1, 3);
    } catch (const std::out_of_range& e) {
      msg_in = e.what();
    }
    try {
      x.configure(0, {xbar::cmd_link_pair, 1, 2, xbar::cmd_connect, 0, 200});
    } catch (const std::invalid_argument& e) {
      msg_bytes = e.what();
    }
    BOOST_CHECK_THROW(x.configure(0, {3}), std::invalid_argument);         // unknown opcode
    BOOST_CHECK_THROW(x.configure(0, {0, 1}), std::invalid_argument);      // truncated
    BOOST_CHECK_THROW(x.enquire(0, 100), std::out_of_range);
    BOOST_CHECK(now() == t0);  // refused before anything was sent
    BOOST_CHECK_EQUAL(x.driver_of(1), -1);  // the valid first command was not applied
  });
  sc_core::sc_start();
  BOOST_TEST_MESSAGE(msg_out << " | " << msg_in << " | " << msg_bytes);
  BOOST_CHECK_EQUAL(msg_out, "xbar: connect: output 72 out of range 0..71");
  BOOST_CHECK_EQUAL(msg_in, "xbar: connect: input -1 out of range 0..71");
  BOOST_CHECK_EQUAL(msg_bytes, "xbar: byte 3: connect: output 200 out of range 0..71");
  BOOST_CHECK_THROW(x.driver_of(72), std::out_of_range);
}

// Firmware drives the configuration link itself: good bytes take effect, a bad one is
// refused (counted, warned), an enquire of a bad port answers "unconnected".
BOOST_AUTO_TEST_CASE(config_link_raw_bytes) {
  sc_core::sc_report_handler::set_actions("transray/switch/crossbar", sc_core::SC_WARNING,
                                          sc_core::SC_DO_NOTHING);
  xbar::crossbar_params p;
  p.ports = 8;
  xbar::crossbar x("xbar", p);
  std::uint8_t reply[2] = {0, 0};
  sc_core::sc_spawn([&] {
    link::link_end_if& e = x.config_end();
    const std::uint8_t cmds[] = {xbar::cmd_connect, 1, 6,  // good
                                 3,                        // unknown opcode
                                 xbar::cmd_connect, 9, 2,  // input 9 of 8 ports
                                 xbar::cmd_enquire, 6};
    e.send(cmds, sizeof cmds);
    e.receive(reply, 1);
    const std::uint8_t bad_enquire[] = {xbar::cmd_enquire, 40};
    e.send(bad_enquire, 2);
    e.receive(reply + 1, 1);
  });
  sc_core::sc_start();
  BOOST_CHECK_EQUAL(x.driver_of(6), 1);
  BOOST_CHECK_EQUAL(x.driver_of(2), -1);
  BOOST_CHECK_EQUAL(reply[0], 1);
  BOOST_CHECK_EQUAL(reply[1], xbar::enquire_unconnected);
  BOOST_CHECK_EQUAL(x.stats().refused, 3u);
  BOOST_CHECK_EQUAL(x.stats().commands, 2u);
  BOOST_CHECK(x.stats().last_error.find("output 40 out of range 0..7") != std::string::npos);
}

// Connection state is registered with the trace service as <crossbar>.out<N>.
BOOST_AUTO_TEST_CASE(trace_signals) {
  xbar::crossbar_params p;
  p.ports = 16;
  xbar::crossbar x("xbar", p);
  const auto names = trace::trace_service::instance().registered_names();
  BOOST_CHECK(std::find(names.begin(), names.end(), "xbar.out12") != names.end());
  BOOST_CHECK(std::find(names.begin(), names.end(), "xbar.out15") != names.end());
  x.preset({xbar::cmd_connect, 4, 12});
  int at_start = -2, after = -2;
  sc_core::sc_spawn([&] {
    sc_core::wait(sc_core::SC_ZERO_TIME);
    at_start = x.output_signal(12).read();
    x.connect(0, 9, 12);
    sc_core::wait(sc_core::SC_ZERO_TIME);
    after = x.output_signal(12).read();
  });
  sc_core::sc_start();
  BOOST_CHECK_EQUAL(at_start, 4);
  BOOST_CHECK_EQUAL(after, 9);
  BOOST_CHECK_EQUAL(x.output_signal(0).read(), -1);
}

// The load-balancing use: the Supernode-sized switch with 64 workers attached; the master
// joins worker 5 to worker 40, worker 5 sends a 10 KB region database (seed: "usually not
// exceed 10 Kbytes ... transferred on a transputer link in only a few milliseconds"), the
// master removes the connection.  The transfer must take exactly what a direct one-hop
// link takes once the connection exists.
BOOST_AUTO_TEST_CASE(load_balancing_transfer) {
  xbar::crossbar_params p;
  p.config_link.rate_bps = 20'000'000;
  xbar::crossbar x("lbu_xbar", p);
  xbar::fabric_params fp;
  fp.link = data_link(link::protocol::os, link::fidelity::message, 20'000'000);
  xbar::fabric fab("lbu_fabric", {&x}, fp);
  std::vector<link::link_end_if*> w;
  for (int i = 0; i < 64; ++i) w.push_back(&fab.attach(x, i, "worker" + std::to_string(i)));
  link::link_params d = fp.link;
  d.hops = 1;
  auto direct = link::make_link("direct", d);
  const std::size_t n = 10 * 1024;
  transfer db, ref;
  db.spawn(*w[5], *w[40], n, sc_core::SC_ZERO_TIME, 5);
  sc_time connected, removed;
  sc_core::sc_spawn([&] {
    x.link_pair(0, 5, 40);
    connected = now();
    ref.spawn(direct->end(0), direct->end(1), n, sc_core::SC_ZERO_TIME, 5);
    while (db.receive_done == sc_core::SC_ZERO_TIME) sc_core::wait(sc_time(10, SC_US));
    x.disconnect_pair(0, 5, 40);
    removed = now();
  });
  sc_core::sc_start();
  BOOST_CHECK(db.got == db.sent);
  BOOST_CHECK(connected == config_latency(p.config_link, 3, p.settle));
  BOOST_CHECK(db.receive_done - connected == ref.receive_done - connected);
  BOOST_CHECK(db.send_done - connected == ref.send_done - connected);
  BOOST_CHECK_EQUAL(fab.peer(fab.attachment(x, 5)), -1);
  BOOST_CHECK_EQUAL(fab.stats().paths_established, 1u);
  BOOST_CHECK_EQUAL(fab.stats().paths_removed, 1u);
  std::printf("load balancing: connect %.3f us, 10 KB database through the switch in %.3f ms "
              "(%.3f MB/s), connection removed at %.3f ms\n",
              connected.to_seconds() * 1e6, (db.receive_done - connected).to_seconds() * 1e3,
              n / (db.receive_done - connected).to_seconds() / 1e6, removed.to_seconds() * 1e3);
}

// The hop delay is a crossbar parameter (TN19: 1.6-2 bit times): 2.0 bit times at
// 10 Mbit/s is 200 ns a switch, so one byte through two switches arrives after
// 1100 + 400 ns.  Crossbars of one fabric must agree on it.
BOOST_AUTO_TEST_CASE(hop_delay_parameter) {
  const link::link_params lp = data_link(link::protocol::os, link::fidelity::message, 10'000'000);
  chain c("slow", 2, lp, 2.0);
  transfer t;
  t.spawn(*c.a, *c.b, 1, sc_core::SC_ZERO_TIME, 1);
  xbar::crossbar_params p16, p20;
  p16.ports = p20.ports = 4;
  p16.hop_delay_bits = 1.6;
  p20.hop_delay_bits = 2.0;
  xbar::crossbar x16("x16", p16), x20("x20", p20);
  BOOST_CHECK_THROW(xbar::fabric("mixed", {&x16, &x20}), std::invalid_argument);
  sc_core::sc_start();
  BOOST_CHECK(t.receive_done == sc_time(1500, SC_NS));
  BOOST_CHECK(t.got == t.sent);
}

// --vcd/--trace: the connection state of chosen outputs lands in the VCD under the
// crossbar's hierarchical name, with its changes.
BOOST_AUTO_TEST_CASE(trace_vcd) {
  const std::string file = "/tmp/transray_xbar_trace_" + std::to_string(::getpid()) + ".vcd";
  {
    trace::vcd_session vcd(file, "xbar.out1*");
    xbar::crossbar_params p;
    p.ports = 16;
    xbar::crossbar x("xbar", p);
    sc_core::sc_spawn([&] { x.connect(0, 7, 12); });
    sc_core::sc_start();
    const auto traced = trace::trace_service::instance().traced_names();
    BOOST_CHECK_EQUAL(traced.size(), 7u);  // out1, out10 .. out15
  }
  const std::string text = transray::tb::read_text(file);
  BOOST_REQUIRE(!text.empty());
  std::remove(file.c_str());
  BOOST_CHECK(text.find("out12") != std::string::npos);
  BOOST_CHECK(text.find("out2 ") == std::string::npos);  // not selected
  // out12 goes from -1 to 7 at 3.6 us (binary vectors in the VCD): 3600000 ps.
  BOOST_CHECK(text.find("#3600000") != std::string::npos);
}

// Host cost of the routed path against a direct link (figures, not checks on host time):
// the direct transfer runs first, the same transfer through one switch one second later.
BOOST_AUTO_TEST_CASE(fabric_host_cost) {
  const link::link_params lp = data_link(link::protocol::os, link::fidelity::message, 20'000'000);
  chain c("cost", 1, lp);
  link::link_params d = lp;
  d.hops = 1;
  auto direct = link::make_link("direct", d);
  const std::size_t n = 256 * 1024;
  const sc_time second(1, sc_core::SC_SEC);
  transfer through, ref;
  ref.spawn(direct->end(0), direct->end(1), n, sc_core::SC_ZERO_TIME, 1);
  through.spawn(*c.a, *c.b, n, second, 1);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  sc_core::sc_start(second);
  const auto t1 = clock::now();
  sc_core::sc_start();
  const auto t2 = clock::now();
  BOOST_CHECK(through.receive_done - second == ref.receive_done);
  BOOST_CHECK(through.send_done - second == ref.send_done);
  BOOST_CHECK(through.got == through.sent);
  std::printf("fabric host cost, %zu bytes OS 20 Mbit/s message level (%.3f ms simulated): "
              "direct link %.4f s host, through one switch %.4f s host\n",
              n, ref.receive_done.to_seconds() * 1e3,
              std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count());
}

// A device waiting for input follows its path: B waits for 4 bytes while the switch
// first joins it to A (who sends nothing), then to C, who sends; B gets C's bytes exactly
// when a direct one-hop link would deliver them from the moment of the second connect.
BOOST_AUTO_TEST_CASE(receiver_follows_path) {
  xbar::crossbar_params p;
  p.ports = 8;
  p.config_link.rate_bps = 20'000'000;
  xbar::crossbar x("xbar", p);
  xbar::fabric_params fp;
  fp.link = data_link(link::protocol::os, link::fidelity::message, 20'000'000);
  xbar::fabric fab("fabric", {&x}, fp);
  link::link_end_if& a = fab.attach(x, 0, "A");
  link::link_end_if& b = fab.attach(x, 1, "B");
  link::link_end_if& c = fab.attach(x, 2, "C");
  link::link_params d = fp.link;
  d.hops = 1;
  auto direct = link::make_link("direct", d);
  std::vector<std::uint8_t> got(4, 0);
  const std::vector<std::uint8_t> sent = pattern(4, 7);
  sc_time b_done, c_connected;
  transfer ref;
  sc_core::sc_spawn([&] {
    b.receive(got.data(), got.size());
    b_done = now();
  });
  sc_core::sc_spawn([&] {
    x.link_pair(0, 0, 1);  // A <-> B: B's receive is posted on that path
    BOOST_CHECK_EQUAL(fab.peer(1), 0);
    x.configure(0, {xbar::cmd_disconnect_pair, 0, 1, xbar::cmd_link_pair, 2, 1});
    c_connected = now();
    BOOST_CHECK_EQUAL(fab.peer(1), 2);
    ref.spawn(direct->end(0), direct->end(1), 4, sc_core::SC_ZERO_TIME, 7);
    c.send(sent.data(), sent.size());
  });
  (void)a;
  sc_core::sc_start();
  BOOST_CHECK(got == sent);
  BOOST_CHECK(b_done - c_connected == ref.receive_done - c_connected);
  BOOST_CHECK_EQUAL(fab.stats().paths_established, 2u);
  BOOST_CHECK_EQUAL(fab.stats().paths_removed, 1u);
}

// The seed's per-ray reconfiguration under load (figures): 64 workers, each handing a ray
// on every `interval` on average (exponential, fixed seed), each hand-over one connect and
// one disconnect, 100 us apart (the ray's transfer), on the 72-port switch's 20 Mbit/s
// configuration link.  Printed: configuration-link utilisation and queueing delay.
static void per_ray_load(double mean_interval_s, double run_s) {
  const int workers = 64;
  xbar::crossbar_params p;
  p.requesters = workers;
  p.config_link.rate_bps = 20'000'000;
  xbar::crossbar x("xbar", p);
  std::uint64_t handovers = 0;
  for (int w = 0; w < workers; ++w)
    sc_core::sc_spawn([&, w] {
      std::mt19937_64 rng(1000 + w);
      std::exponential_distribution<double> gap(1.0 / mean_interval_s);
      const int peer = (w + 1 + static_cast<int>(rng() % (workers - 1))) % workers;
      for (;;) {
        const sc_time next(gap(rng), sc_core::SC_SEC);
        if (now() + next > sc_time(run_s, sc_core::SC_SEC)) break;
        sc_core::wait(next);
        x.connect(w, w, peer);
        sc_core::wait(sc_time(100, SC_US));
        x.disconnect_output(w, peer);
        ++handovers;
      }
    });
  sc_core::sc_start();
  const auto& st = x.arbitration_stats();
  BOOST_CHECK_EQUAL(st.requests, 2 * handovers);
  BOOST_CHECK(handovers > 0);
  std::printf("per-ray load: %d workers, a ray every %.2f ms each: %llu hand-overs in %.0f ms, "
              "configuration link busy %.1f %%, %llu of %llu requests queued, mean wait %.3f us, "
              "max %.3f us\n",
              workers, mean_interval_s * 1e3, static_cast<unsigned long long>(handovers),
              run_s * 1e3, 100.0 * st.busy.to_seconds() / now().to_seconds(),
              static_cast<unsigned long long>(st.queued),
              static_cast<unsigned long long>(st.requests),
              st.total_wait.to_seconds() * 1e6 / st.requests, st.max_wait.to_seconds() * 1e6);
}

BOOST_AUTO_TEST_CASE(per_ray_load_10ms) { per_ray_load(10e-3, 0.2); }
BOOST_AUTO_TEST_CASE(per_ray_load_100us) { per_ray_load(100e-6, 0.01); }
BOOST_AUTO_TEST_CASE(per_ray_load_1ms) { per_ray_load(1e-3, 0.05); }

// The configuration link at character and bit fidelity gives the same latencies as at
// message level (the switch's server only sees bytes).
static void config_fidelity_case(link::fidelity f) {
  xbar::crossbar_params p;
  p.ports = 8;
  p.config_link.level = f;
  xbar::crossbar x("xbar", p);
  sc_time connected, enquired;
  int reply = -2;
  sc_core::sc_spawn([&] {
    x.link_pair(0, 2, 5);
    connected = now();
    reply = x.enquire(0, 5);
    enquired = now() - connected;
  });
  sc_core::sc_start();
  BOOST_CHECK(connected == sc_time(3.6, SC_US));
  BOOST_CHECK(enquired == sc_time(3.55, SC_US));
  BOOST_CHECK_EQUAL(reply, 2);
}
BOOST_AUTO_TEST_CASE(config_link_character) { config_fidelity_case(link::fidelity::character); }
BOOST_AUTO_TEST_CASE(config_link_bit) { config_fidelity_case(link::fidelity::bit); }
