// T800 hard channels over the link helper's link models: the link DMA engines, their
// concurrency with the CPU, ALT on a link, and the quantum's effect across processors.
#include <boost/test/unit_test.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <algorithm>
#include <functional>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"
#include "rt/kernel_costs.h"
#include "runtime/native_machine.h"
#include "t800/t800.h"

using namespace transray;
using namespace transray::hw;
using namespace transray::hw::t800;
using runtime::Context;
using runtime::Guard;
using runtime::Priority;

namespace {
constexpr std::uint64_t us = 1'000'000;
constexpr std::uint64_t cyc = 50'000;

link::link_params os20(link::fidelity f = link::fidelity::message) {
  link::link_params p;
  p.proto = link::protocol::os;
  p.level = f;
  p.rate_bps = 20'000'000;
  return p;
}
Params with_quantum(std::uint64_t q) {
  Params p;
  p.quantum_ps = q;
  return p;
}

// A plain SC_THREAD for reference transfers straight over a link.
struct Thread : sc_core::sc_module {
  SC_HAS_PROCESS(Thread);
  std::function<void()> f;
  Thread(sc_core::sc_module_name n, std::function<void()> fn) : sc_module(n), f(std::move(fn)) { SC_THREAD(run); }
  void run() { f(); }
};

// A link of each fidelity (message, character, bit) and protocol (OS at 20 Mbit/s, DS at
// 100 Mbit/s), pair j = 3 * protocol + fidelity, each between T800s a(j) on link la and
// b(j) on link lb.
struct FidelityPairs {
  static constexpr int count = 6;
  std::vector<std::unique_ptr<link::link_if>> links;
  std::vector<std::unique_ptr<T800>> ws;
  FidelityPairs(const std::string& prefix, unsigned la, unsigned lb) {
    for (int j = 0; j < count; ++j) {
      link::link_params lp = os20(fidelity(j));
      lp.proto = j < 3 ? link::protocol::os : link::protocol::ds;
      if (lp.proto == link::protocol::ds) lp.rate_bps = 100'000'000;
      links.push_back(link::make_link(prefix + "lk" + std::to_string(j), lp));
      ws.push_back(std::make_unique<T800>((prefix + "a" + std::to_string(j)).c_str(), with_quantum(10 * us)));
      ws.push_back(std::make_unique<T800>((prefix + "b" + std::to_string(j)).c_str(), with_quantum(10 * us)));
      a(j).bind_link(la, links[j]->end(0));
      b(j).bind_link(lb, links[j]->end(1));
    }
  }
  T800& a(int j) { return *ws[2 * j]; }
  T800& b(int j) { return *ws[2 * j + 1]; }
  static const char* name(int j) { return j < 3 ? "os" : "ds"; }
  static link::fidelity fidelity(int j) {
    const link::fidelity fs[] = {link::fidelity::message, link::fidelity::character, link::fidelity::bit};
    return fs[j % 3];
  }
};

std::vector<std::uint8_t> pattern(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(i * 7 + 3);
  return v;
}
}  // namespace

// out on w0's link 1 -> in on w1's link 2.  The engines start at the CPUs' local time of
// the instruction and the transfer takes exactly what the link model says: compared
// against the same transfer made directly over an identical link.
// --timeline's link traffic: each transfer's engaged time (start to completion, as
// link_busy_out_ps / link_busy_in_ps count it) lands in the bins it spans.  Three
// messages of 100 bytes with pauses between them, in 50 us bins: the bins add up to the
// counters, each message's time is where the transfer was, and the pauses are empty.
BOOST_AUTO_TEST_CASE(link_engagement_binned) {
  constexpr std::size_t n = 100;
  constexpr std::uint64_t bin = 50 * us;
  auto lk = link::make_link("lk", os20());
  T800 w0("w0", with_quantum(100 * us)), w1("w1", with_quantum(100 * us));
  w0.bind_link(1, lk->end(0));
  w1.bind_link(2, lk->end(1));
  w0.record_utilisation(bin);
  w1.record_utilisation(bin);
  const std::vector<std::uint8_t> src = pattern(n);
  std::vector<std::uint8_t> dst(n);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> sent;  // the sender's view: out() called, returned
  w0.processor().spawn(Priority::low, "tx", [&](Context& c) {
    for (int k = 0; k < 3; ++k) {
      if (k > 0) c.charge_cycles(8000);  // 400 us of work at 20 MHz between messages
      const std::uint64_t t0 = c.now_ps();
      c.out(c.link_out(1), src.data(), n);
      sent.emplace_back(t0, c.now_ps());
    }
  });
  w1.processor().spawn(Priority::low, "rx", [&](Context& c) {
    for (int k = 0; k < 3; ++k) c.in(c.link_in(2), dst.data(), n);
  });
  sc_core::sc_start();
  w0.rethrow_failure();
  w1.rethrow_failure();
  const auto s0 = w0.stats(), s1 = w1.stats();
  const BinnedTime out = w0.link_engagement(1, true), in = w1.link_engagement(2, false);
  BOOST_TEST(out.bin_ps() == bin);
  BOOST_TEST(out.total_ps() == s0.link_busy_out_ps[1]);
  BOOST_TEST(in.total_ps() == s1.link_busy_in_ps[2]);
  BOOST_TEST(w0.link_engagement(1, false).total_ps() == 0u);  // nothing came back
  BOOST_TEST(w0.link_engagement(0, true).total_ps() == 0u);   // an unbound link
  BOOST_REQUIRE_EQUAL(sent.size(), 3u);
  // The three transfers are alike on an idle link (about 57 us: 100 bytes at 11.5 bit
  // times, the last ack's return): each lies inside its out() call, and the bins that
  // call spans hold exactly a third of the counter.
  BOOST_TEST(s0.link_busy_out_ps[1] % 3 == 0u);
  for (const auto& [t0, t1] : sent) {
    std::uint64_t inside = 0;
    for (std::uint64_t b = t0 / bin; b <= (t1 - 1) / bin; ++b) inside += out.busy_ps(b);
    BOOST_TEST(inside == s0.link_busy_out_ps[1] / 3);
    BOOST_TEST(inside > 56'000'000u);
    BOOST_TEST(inside <= t1 - t0);
  }
  for (std::size_t b = 0; b < out.bins(); ++b) {
    BOOST_TEST(out.busy_ps(b) <= bin);
    const std::uint64_t lo = b * bin, hi = lo + bin;
    bool during = false;
    for (const auto& [t0, t1] : sent) during = during || (t0 < hi && lo < t1);
    if (!during) BOOST_TEST(out.busy_ps(b) == 0u, "bin " << b << " outside every message");
  }
  BOOST_CHECK_THROW(w0.link_engagement(4, true), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(hard_channel_transfer) {
  constexpr std::size_t n = 1000;
  auto lk = link::make_link("lk", os20());
  auto ref = link::make_link("ref", os20());
  T800 w0("w0", with_quantum(100 * us)), w1("w1", with_quantum(100 * us));
  w0.bind_link(1, lk->end(0));
  w1.bind_link(2, lk->end(1));
  const Params& P = w0.params();
  const std::vector<std::uint8_t> src = pattern(n);
  std::vector<std::uint8_t> dst(n), ref_dst(n);
  std::uint64_t out_done = 0, in_done = 0, ref_send = 0, ref_recv = 0;
  w0.processor().spawn(Priority::low, "tx", [&](Context& c) {
    c.out(c.link_out(1), src.data(), n);
    out_done = c.now_ps();
  });
  w1.processor().spawn(Priority::low, "rx", [&](Context& c) {
    c.in(c.link_in(2), dst.data(), n);
    in_done = c.now_ps();
  });
  const std::uint64_t start = (P.switch_cycles + P.link_cycles) * cyc;  // local time of the instruction
  Thread ts("ts", [&] {
    sc_core::wait(sc_core::sc_time::from_value(start));
    ref->end(0).send(src.data(), n);
    ref_send = sc_core::sc_time_stamp().value();
  });
  Thread tr("tr", [&] {
    sc_core::wait(sc_core::sc_time::from_value(start));
    ref->end(1).receive(ref_dst.data(), n);
    ref_recv = sc_core::sc_time_stamp().value();
  });
  sc_core::sc_start();
  w0.rethrow_failure();
  w1.rethrow_failure();
  BOOST_TEST(dst == src);
  BOOST_TEST(ref_dst == src);
  // The processes resume switch_cycles after the engines complete (the CPUs were idle).
  BOOST_TEST(in_done == ref_recv + P.switch_cycles * cyc);
  BOOST_TEST(out_done == ref_send + P.switch_cycles * cyc);
  std::printf("1000 bytes over a 20 Mbit/s OS-link: %.3f us (%.3f MB/s)\n", (ref_recv - start) / 1e6,
              n / ((ref_recv - start) / 1e12) / 1e6);
  const auto s0 = w0.stats(), s1 = w1.stats();
  BOOST_TEST(s0.link_bytes_out[1] == n);
  BOOST_TEST(s0.link_messages_out[1] == 1u);
  BOOST_TEST(s1.link_bytes_in[2] == n);
  BOOST_TEST(s1.link_busy_in_ps[2] == ref_recv - start);
  BOOST_TEST(s0.idle_ps > 0u);
}

// The same transfer at every link fidelity and both protocols: the T800 side adds the
// same overheads, so completion times agree wherever the link models agree.
BOOST_AUTO_TEST_CASE(hard_channel_all_fidelities) {
  constexpr std::size_t n = 37;  // odd-sized
  FidelityPairs p("", 0, 3);
  std::vector<std::uint64_t> done(FidelityPairs::count, 0);
  int finished = 0;
  std::vector<std::vector<std::uint8_t>> got(FidelityPairs::count, std::vector<std::uint8_t>(n));
  const std::vector<std::uint8_t> src = pattern(n);
  for (int j = 0; j < FidelityPairs::count; ++j) {
    p.a(j).processor().spawn(Priority::low, "tx", [&](Context& c) { c.out(c.link_out(0), src.data(), n); });
    p.b(j).processor().spawn(Priority::low, "rx", [&, j](Context& c) {
      c.in(c.link_in(3), got[j].data(), n);
      done[j] = c.now_ps();
      if (++finished == FidelityPairs::count) sc_core::sc_stop();  // bit-level DS idles with NULLs forever
    });
  }
  sc_core::sc_start(sc_core::sc_time(1, sc_core::SC_SEC));
  for (int j = 0; j < FidelityPairs::count; ++j) {
    BOOST_TEST(got[j] == src);
    std::printf("%s %-9s: received at %.4f us\n", FidelityPairs::name(j), link::to_string(FidelityPairs::fidelity(j)),
                done[j] / 1e6);
  }
  for (int j : {1, 2}) BOOST_TEST(done[j] == done[0]);
  for (int j : {4, 5}) BOOST_TEST(done[j] == done[3]);
}

// A link carries a byte stream: a frame output at once (header and body) is input in two
// parts, and an input may take the bytes of two outputs.  At every fidelity and both
// protocols the bytes arrive in order, each call is one link message of its end, and the
// last input completes at the same time at every fidelity of a protocol.
BOOST_AUTO_TEST_CASE(hard_channel_is_a_byte_stream) {
  FidelityPairs p("s", 1, 2);
  std::vector<std::uint64_t> done(FidelityPairs::count, 0);
  int finished = 0;
  const std::vector<std::uint8_t> src = pattern(150);
  std::vector<std::vector<std::uint8_t>> got(FidelityPairs::count, std::vector<std::uint8_t>(src.size()));
  for (int j = 0; j < FidelityPairs::count; ++j) {
    p.a(j).processor().spawn(Priority::low, "tx", [&](Context& c) {
      c.out(c.link_out(1), src.data(), 108);  // an 8-byte header and a 100-byte body
      c.out(c.link_out(1), src.data() + 108, 42);
    });
    p.b(j).processor().spawn(Priority::low, "rx", [&, j](Context& c) {
      std::uint8_t* d = got[j].data();
      c.in(c.link_in(2), d, 8);
      c.in(c.link_in(2), d + 8, 100);
      c.in(c.link_in(2), d + 108, 30);  // part of the second output ...
      c.in(c.link_in(2), d + 138, 12);  // ... and its rest
      done[j] = c.now_ps();
      if (++finished == FidelityPairs::count) sc_core::sc_stop();  // bit-level DS idles with NULLs forever
    });
  }
  sc_core::sc_start(sc_core::sc_time(1, sc_core::SC_SEC));
  BOOST_TEST(finished == FidelityPairs::count);
  for (int j = 0; j < FidelityPairs::count; ++j) {
    p.a(j).rethrow_failure();
    p.b(j).rethrow_failure();
    BOOST_TEST(got[j] == src);
    BOOST_TEST(p.a(j).stats().link_messages_out[1] == 2u);
    BOOST_TEST(p.a(j).stats().link_bytes_out[1] == src.size());
    BOOST_TEST(p.b(j).stats().link_messages_in[2] == 4u);
    BOOST_TEST(p.b(j).stats().link_bytes_in[2] == src.size());
  }
  for (int j : {1, 2}) BOOST_TEST(done[j] == done[0]);
  for (int j : {4, 5}) BOOST_TEST(done[j] == done[3]);
}

// The DMA runs concurrently with the CPU: a CPU-bound low process on the sender is not
// slowed by the transfer, and the high-priority outputter pre-empts it when the
// transfer completes: exactly with rewind_preemption, at most one quantum late without
// (and the lateness is reported).
BOOST_AUTO_TEST_CASE(link_dma_concurrent_with_cpu) {
  constexpr std::size_t n = 2000;
  const std::vector<std::uint8_t> src = pattern(n);
  std::vector<std::unique_ptr<link::link_if>> links;
  std::vector<std::unique_ptr<T800>> ws;
  std::uint64_t out_done[2] = {}, in_engine_done[2] = {}, work_done[2] = {};
  std::vector<std::vector<std::uint8_t>> dst(2, std::vector<std::uint8_t>(n));
  for (int r = 0; r < 2; ++r) {
    Params p = with_quantum(20 * us);
    p.rewind_preemption = r == 1;
    links.push_back(link::make_link("lk" + std::to_string(r), os20()));
    ws.push_back(std::make_unique<T800>(("a" + std::to_string(r)).c_str(), p));
    ws.push_back(std::make_unique<T800>(("b" + std::to_string(r)).c_str(), p));
    T800& w0 = *ws[2 * r];
    T800& w1 = *ws[2 * r + 1];
    w0.bind_link(0, links[r]->end(0));
    w1.bind_link(0, links[r]->end(1));
    w0.processor().spawn(Priority::high, "tx", [&, r](Context& c) {
      c.out(c.link_out(0), src.data(), n);
      out_done[r] = c.now_ps();
    });
    w0.processor().spawn(Priority::low, "work", [&, r](Context& c) {
      for (int i = 0; i < 10000; ++i) c.charge_cycles(100);  // 50 ms of work
      work_done[r] = c.now_ps();
    });
    w1.processor().spawn(Priority::low, "rx", [&, r, sw = p.switch_cycles](Context& c) {
      c.in(c.link_in(0), dst[r].data(), n);
      in_engine_done[r] = c.now_ps() - sw * cyc;
    });
  }
  sc_core::sc_start();
  const Params& P = ws[0]->params();
  const std::uint64_t bit = 50'000;  // ps at 20 Mbit/s
  for (int r = 0; r < 2; ++r) {
    BOOST_TEST(dst[r] == src);
    const auto s0 = ws[2 * r]->stats();
    const std::uint64_t send_done = s0.link_busy_out_ps[0] + (P.switch_cycles + P.link_cycles) * cyc;
    BOOST_TEST(s0.preemptions == 1u);
    if (r == 1) {
      BOOST_TEST(out_done[r] == send_done + P.preempt_cycles * cyc);  // exact
      BOOST_TEST(s0.late_preemptions == 0u);
    } else {
      // Noticed at the first quantum boundary at or after completion (at the end of a
      // 100-cycle chunk); the lateness is measured and exposed.
      BOOST_TEST(s0.late_preemptions == 1u);
      BOOST_TEST(s0.late_preemption_max_ps > 0u);
      BOOST_TEST(s0.late_preemption_max_ps <= 20 * us + 100 * cyc);
      BOOST_TEST(out_done[r] == send_done + s0.late_preemption_max_ps + P.preempt_cycles * cyc);
    }
    // Every ps of the CPU's timeline is busy or idle, exactly once (also across a rewind).
    BOOST_TEST(s0.busy_ps + s0.idle_ps == ws[2 * r]->local_time_ps());
    BOOST_TEST(s0.busy_ps == s0.high_ps + s0.low_ps);
    // The work took its 1e6 cycles plus the switches and one pre-emption: no DMA stall.
    const std::uint64_t overhead =
        P.switch_cycles + P.link_cycles + P.switch_cycles + P.preempt_cycles + P.resume_cycles;
    BOOST_TEST(work_done[r] == (1'000'000 + overhead) * cyc);
    // OS-link: the sender completes on the last ack, which the receiver starts 5.5 bit
    // times into the byte; the receiver completes when the byte has fully arrived.
    BOOST_TEST(in_engine_done[r] + 11 * bit >= send_done);
    BOOST_TEST(in_engine_done[r] <= send_done + 11 * bit);
    std::printf("rewind %d: transfer done %.3f us; outputter resumed %.3f us (quantum 20 us)\n", r, send_done / 1e6,
                out_done[r] / 1e6);
  }
}

// Firmware processes are coroutines on the CPU's one SystemC thread, and the running
// process calls sc_core::wait() from its own stack when it synchronises.  A low process
// computes 200 frames deep in its stack, across hundreds of quantum syncs and five
// pre-emptions by a high process that blocks on a link input; everything on its stack
// survives, the high process resumes exactly at each transfer's completion (plus the
// pre-emption), as it does on an idle CPU (plus the switch), and the work ends exactly
// where the cycle sum says.
namespace {
std::uint64_t deep(Context& c, int depth, int chunks) {
  volatile std::uint8_t frame[64];
  for (int i = 0; i < 64; ++i) frame[i] = static_cast<std::uint8_t>(depth * 31 + i);
  std::uint64_t sum = 0;
  if (depth == 0) {
    for (int i = 0; i < chunks; ++i) c.charge_cycles(100);  // syncs and pre-emptions happen here
  } else {
    sum = deep(c, depth - 1, chunks);
  }
  for (int i = 0; i < 64; ++i)
    if (frame[i] != static_cast<std::uint8_t>(depth * 31 + i)) throw std::runtime_error("stack frame clobbered");
  return sum + static_cast<std::uint64_t>(depth);
}
}  // namespace

BOOST_AUTO_TEST_CASE(coroutine_waits_and_link_blocks) {
  constexpr int messages = 5, chunks = 2000, depth = 200;
  constexpr std::size_t n = 64;
  const std::vector<std::uint8_t> src = pattern(n);
  std::vector<std::unique_ptr<link::link_if>> links;
  std::vector<std::unique_ptr<T800>> ws;
  std::uint64_t rx_at[2][messages] = {}, calc_end = 0, calc_sum = 0;
  bool data_ok[2] = {true, true};
  for (int r = 0; r < 2; ++r) {  // r = 1: the receiver's CPU is also computing
    links.push_back(link::make_link("lk" + std::to_string(r), os20()));
    ws.push_back(std::make_unique<T800>(("a" + std::to_string(r)).c_str(), with_quantum(10 * us)));
    ws.push_back(std::make_unique<T800>(("b" + std::to_string(r)).c_str(), with_quantum(10 * us)));
    ws[2 * r]->bind_link(1, links[r]->end(0));
    ws[2 * r + 1]->bind_link(2, links[r]->end(1));
    ws[2 * r]->processor().spawn(Priority::low, "tx", [&](Context& c) {
      for (int k = 0; k < messages; ++k) {
        c.wait_until(static_cast<runtime::Ticks>((k + 1) * 1500 / 64));  // low ticks of 64 us
        c.out(c.link_out(1), src.data(), n);
      }
    });
    ws[2 * r + 1]->processor().spawn(Priority::high, "rx", [&, r](Context& c) {
      std::vector<std::uint8_t> buf(n);
      for (int k = 0; k < messages; ++k) {
        c.in(c.link_in(2), buf.data(), n);
        rx_at[r][k] = c.now_ps();
        if (buf != src) data_ok[r] = false;
      }
    });
    if (r == 1)
      ws[3]->processor().spawn(Priority::low, "calc", [&](Context& c) {
        calc_sum = deep(c, depth, chunks);
        calc_end = c.now_ps();
      });
  }
  sc_core::sc_start();
  for (auto& w : ws) w->rethrow_failure();
  const Params& P = ws[0]->params();
  BOOST_TEST(data_ok[0]);
  BOOST_TEST(data_ok[1]);
  BOOST_TEST(calc_sum == static_cast<std::uint64_t>(depth) * (depth + 1) / 2);
  for (int k = 0; k < messages; ++k) {
    // Same transfer completion in both set-ups: idle CPU switches in, busy one pre-empts.
    BOOST_TEST(rx_at[1][k] - P.preempt_cycles * cyc == rx_at[0][k] - P.switch_cycles * cyc);
    BOOST_TEST(rx_at[1][k] < calc_end);
  }
  const auto st = ws[3]->stats();
  BOOST_TEST(st.preemptions == static_cast<std::uint64_t>(messages));
  BOOST_TEST(st.late_preemptions == 0u);
  // rx: switch + link to post the first in(), then per message the pre-emption and the
  // next in() (none after the last); calc: switch in, the work, a resume per message.
  const std::uint64_t high = P.switch_cycles + P.link_cycles + messages * P.preempt_cycles +
                             (messages - 1) * P.link_cycles;
  const std::uint64_t low = P.switch_cycles + static_cast<std::uint64_t>(chunks) * 100 + messages * P.resume_cycles;
  BOOST_TEST(calc_end == (high + low) * cyc);
  BOOST_TEST(st.high_ps == high * cyc);
  BOOST_TEST(ws[3]->unfinished().empty());
}

// A DS-link buffers up to 56 characters, so a whole second message can be waiting at
// the link when the first in() completes; an ALT right after must see it at once (the
// engine asks the link then), with no further arrival to wake it.
BOOST_AUTO_TEST_CASE(alt_after_buffered_receive) {
  constexpr std::size_t n = 16;
  link::link_params lp = os20();
  lp.proto = link::protocol::ds;
  lp.rate_bps = 100'000'000;
  auto lk = link::make_link("lk", lp);
  T800 w0("w0", with_quantum(10 * us)), w1("w1", with_quantum(10 * us));
  w0.bind_link(0, lk->end(0));
  w1.bind_link(0, lk->end(1));
  const std::vector<std::uint8_t> a = pattern(n);
  std::vector<std::uint8_t> b = pattern(n);
  std::reverse(b.begin(), b.end());
  std::vector<std::uint8_t> got_a(n), got_b(n);
  std::size_t chosen = 99;
  std::uint64_t alt_at = 0, posted_at = 0;
  w0.processor().spawn(Priority::high, "tx", [&](Context& c) {
    c.out(c.link_out(0), a.data(), n);
    c.out(c.link_out(0), b.data(), n);
  });
  w1.processor().spawn(Priority::high, "rx", [&](Context& c) {
    c.wait_until(100);  // us: both messages have arrived and wait in the link's buffer
    posted_at = c.now_ps();
    c.in(c.link_in(0), got_a.data(), n);
    const Guard g[] = {Guard::input(c.link_in(0)), Guard::timeout(c.timer() + 1000)};
    chosen = c.alt(g, 2);
    alt_at = c.now_ps();
    c.in(c.link_in(0), got_b.data(), n);
  });
  sc_core::sc_start();
  w0.rethrow_failure();
  w1.rethrow_failure();
  BOOST_TEST(got_a == a);
  BOOST_TEST(got_b == b);
  BOOST_TEST(chosen == 0u);
  BOOST_TEST(alt_at < posted_at + 10 * us);  // at once, not after the 1000 us timeout
}

// ALT over a link input and a timeout: times out first, then selects the link when the
// first byte arrives, and the following in() completes the message.
BOOST_AUTO_TEST_CASE(alt_on_link) {
  auto lk = link::make_link("lk", os20());
  T800 w0("w0", with_quantum(10 * us)), w1("w1", with_quantum(10 * us));
  w0.bind_link(3, lk->end(0));
  w1.bind_link(1, lk->end(1));
  runtime::Channel& soft = w1.processor().make_channel("never");
  std::vector<std::size_t> picks;
  std::uint64_t picked_at = 0;
  std::uint32_t got = 0;
  w0.processor().spawn(Priority::low, "tx", [&](Context& c) {
    c.wait_until(2000 / 64);  // 1984 us
    const std::uint32_t v = 0xdeadbeef;
    c.out(c.link_out(3), v);
  });
  w1.processor().spawn(Priority::high, "alter", [&](Context& c) {
    runtime::Channel& in = c.link_in(1);
    picks.push_back(c.alt({Guard::input(soft), Guard::input(in), Guard::timeout(500)}));
    picks.push_back(c.alt({Guard::input(soft), Guard::input(in), Guard::timeout(c.timer() + 100'000)}));
    picked_at = c.now_ps();
    c.in(in, got);
  });
  sc_core::sc_start();
  w1.rethrow_failure();
  BOOST_REQUIRE(picks.size() == 2u);
  BOOST_TEST(picks[0] == 2u);
  BOOST_TEST(picks[1] == 1u);
  BOOST_TEST(got == 0xdeadbeefu);
  // The first byte arrives one byte time (11 bits at 50 ns) after the engine starts.
  BOOST_TEST(picked_at > 1984 * us);
  BOOST_TEST(picked_at < 1984 * us + 5 * us);
}

// Ping-pong between two processors whose receivers are busy with low-priority work:
// the same values in the same order for every quantum.  With rewind_preemption every
// quantum gives the same times; without, each round trip is late by at most the two
// processors' quanta.
BOOST_AUTO_TEST_CASE(quantum_effect_over_links) {
  const std::uint64_t quanta[] = {1 * us, 10 * us, 100 * us, 1000 * us};
  constexpr int nq = 4, k = 2 * nq, rounds = 20;  // [0, nq): plain; [nq, k): rewind
  std::vector<std::unique_ptr<link::link_if>> links;
  std::vector<std::unique_ptr<T800>> ws;
  std::vector<std::vector<std::uint32_t>> seen(k);
  std::vector<std::uint64_t> end_time(k);
  for (int j = 0; j < k; ++j) {
    Params p = with_quantum(quanta[j % nq]);
    p.rewind_preemption = j >= nq;
    links.push_back(link::make_link("lk" + std::to_string(j), os20()));
    ws.push_back(std::make_unique<T800>(("a" + std::to_string(j)).c_str(), p));
    ws.push_back(std::make_unique<T800>(("b" + std::to_string(j)).c_str(), p));
    T800& a = *ws[2 * j];
    T800& b = *ws[2 * j + 1];
    a.bind_link(0, links[j]->end(0));
    b.bind_link(0, links[j]->end(1));
    a.processor().spawn(Priority::high, "ping", [&, j](Context& c) {
      std::uint32_t v = 1;
      for (int r = 0; r < rounds; ++r) {
        c.out(c.link_out(0), v);
        c.in(c.link_in(0), v);
        seen[j].push_back(v);
        c.charge_cycles(2000);
      }
      end_time[j] = c.now_ps();
    });
    b.processor().spawn(Priority::high, "pong", [&](Context& c) {
      for (int r = 0; r < rounds; ++r) {
        std::uint32_t v;
        c.in(c.link_in(0), v);
        v = v * 3 + 1;
        c.out(c.link_out(0), v);
      }
    });
    for (T800* w : {&a, &b})
      w->processor().spawn(Priority::low, "busy", [&](Context& c) {
        for (int i = 0; i < 40000; ++i) c.charge_cycles(50);  // 100 ms
      });
  }
  sc_core::sc_start();
  BOOST_TEST(seen[0].size() == static_cast<std::size_t>(rounds));
  for (int j = 0; j < k; ++j) {
    BOOST_TEST(seen[j] == seen[0]);
    const auto sa = ws[2 * j]->stats(), sb = ws[2 * j + 1]->stats();
    const std::uint64_t late = std::max(sa.late_preemption_max_ps, sb.late_preemption_max_ps);
    std::printf("quantum %7.1f us, rewind %d: %d round trips end at %.3f us; late pre-emptions %llu, max %.3f us\n",
                quanta[j % nq] / 1e6, j >= nq, rounds, end_time[j] / 1e6,
                static_cast<unsigned long long>(sa.late_preemptions + sb.late_preemptions), late / 1e6);
    if (j >= nq) {
      BOOST_TEST(end_time[j] == end_time[nq]);
      BOOST_TEST(late == 0u);
    } else {
      BOOST_TEST(late <= quanta[j] + 50 * cyc);
      // Per round: two wake-ups (pong's in, ping's in) each late by up to one quantum.
      BOOST_TEST(end_time[j] >= end_time[nq]);
      BOOST_TEST(end_time[j] <= end_time[nq] + rounds * 2 * (quanta[j] + 50 * cyc + 100 * cyc));
    }
  }
}

// Misuse: an unbound link fails clearly.
BOOST_AUTO_TEST_CASE(unbound_link_is_an_error) {
  T800 w0("w0");
  auto lk = link::make_link("lk", os20());
  BOOST_CHECK_THROW(w0.bind_link(4, lk->end(0)), std::invalid_argument);
  w0.bind_link(1, lk->end(0));
  BOOST_CHECK_THROW(w0.bind_link(1, lk->end(1)), std::invalid_argument);
  BOOST_TEST(w0.link_bound(1));
  BOOST_TEST(!w0.link_bound(2));
  w0.processor().spawn(Priority::low, "tx", [&](Context& c) { c.out(c.link_out(2), 1); });
  sc_core::sc_start();
  BOOST_CHECK_EXCEPTION(w0.rethrow_failure(), runtime::RuntimeError, [](const runtime::RuntimeError& e) {
    return std::string(e.what()) == "w0.tx: 'w0.link2.out': link 2 is not bound";
  });
}

namespace {
// One program, two runtimes: source on p0 -> link -> worker on p1 (a high-priority
// receiver feeding a low-priority worker through a soft channel, ALT with a timer
// heartbeat) -> link -> sink on p2.  Deterministic, so both runs give the same output.
struct Program {
  std::vector<std::uint64_t> out;
  int beats = 0;
  void start(runtime::Processor& p0, runtime::Processor& p1, runtime::Processor& p2) {
    constexpr int n = 200;
    p0.spawn(Priority::low, "source", [](Context& c) {
      for (std::uint64_t i = 1; i <= n; ++i) {
        rt::OpCounts ops;
        ops[rt::Op::int_alu] = 10;
        c.charge(ops);
        c.out(c.link_out(1), i);
        if (i % 50 == 0) c.wait_until(c.timer() + 2000);  // a pause: heartbeats happen
      }
      c.out(c.link_out(1), std::uint64_t{0});
    });
    runtime::Channel& work = p1.make_channel("work");
    p1.spawn(Priority::high, "rx", [&work](Context& c) {
      for (;;) {
        std::uint64_t v;
        c.in(c.link_in(0), v);
        c.out(work, v);
        if (!v) break;
      }
    });
    p1.spawn(Priority::low, "worker", [this, &work](Context& c) {
      runtime::Ticks next = c.timer() + 10;
      for (;;) {
        const std::size_t i = c.alt({Guard::input(work), Guard::timeout(next)});
        if (i == 1) {  // heartbeat: counted, but does not change the data
          ++beats;
          next += 10;
          continue;
        }
        std::uint64_t v;
        c.in(work, v);
        rt::OpCounts ops;
        ops[rt::Op::fp_mul] = 3;
        c.charge(ops);
        const std::uint64_t r = v ? v * v + 1 : 0;
        c.out(c.link_out(2), r);
        if (!v) break;
      }
    });
    p2.spawn(Priority::low, "sink", [this](Context& c) {
      for (;;) {
        std::uint64_t v;
        c.in(c.link_in(3), v);
        if (!v) break;
        out.push_back(v);
      }
    });
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(same_results_as_native) {
  Program native_run, t800_run;
  {
    runtime::NativeMachine m;
    runtime::Processor& p0 = m.add_processor("p0");
    runtime::Processor& p1 = m.add_processor("p1");
    runtime::Processor& p2 = m.add_processor("p2");
    m.connect(p0, 1, p1, 0);
    m.connect(p1, 2, p2, 3);
    native_run.start(p0, p1, p2);
    BOOST_TEST(m.run().finished);
  }
  auto l01 = link::make_link("l01", os20());
  auto l12 = link::make_link("l12", os20());
  T800 p0("p0"), p1("p1"), p2("p2");
  p0.bind_link(1, l01->end(0));
  p1.bind_link(0, l01->end(1));
  p1.bind_link(2, l12->end(0));
  p2.bind_link(3, l12->end(1));
  t800_run.start(p0.processor(), p1.processor(), p2.processor());
  sc_core::sc_start();
  for (T800* w : {&p0, &p1, &p2}) {
    w->rethrow_failure();
    BOOST_TEST(w->unfinished().empty());
  }
  BOOST_TEST(native_run.out.size() == 200u);
  BOOST_TEST(t800_run.out == native_run.out);
  BOOST_TEST(p1.stats().ops[rt::Op::fp_mul] == 3u * 201u);
  BOOST_TEST(t800_run.beats > 0);
  BOOST_TEST(native_run.beats > 0);
  std::printf("T800 run: %.3f ms simulated, %d heartbeats (native: %d, logical time)\n",
              sc_core::sc_time_stamp().to_seconds() * 1e3, t800_run.beats, native_run.beats);
}

namespace {
// A ring of processors passing work items: a high-priority receiver hands each item to
// a low-priority worker (charges 20 sphere tests), which sends it on to the next
// processor.  Same program natively and on T800s: the host-time ratio is the model's
// overhead for a message-and-charge workload.
struct Ring {
  long delivered = 0;
  struct Item {
    std::uint64_t v[8];
  };
  void start(std::vector<runtime::Processor*>& ps, int items_per_node, int hops) {
    const int n = static_cast<int>(ps.size());
    const long through = static_cast<long>(items_per_node) * (hops - 1);  // items arriving here
    for (int i = 0; i < n; ++i) {
      runtime::Processor& p = *ps[i];
      runtime::Channel& req = p.make_channel("req");
      runtime::Channel& give = p.make_channel("give");
      // High-priority buffer: always accepts from the link (so the ring cannot lock up)
      // and gives the worker an item when it asks.
      p.spawn(Priority::high, "rx", [&req, &give, through](Context& c) {
        std::deque<Item> q;
        long received = 0, given = 0;
        while (given < through) {
          const std::size_t k =
              c.alt({Guard::input(c.link_in(0), received < through), Guard::input(req, !q.empty())});
          if (k == 0) {
            Item it;
            c.in(c.link_in(0), it);
            q.push_back(it);
            ++received;
          } else {
            char b;
            c.in(req, &b, 1);
            c.out(give, q.front());
            q.pop_front();
            ++given;
          }
        }
      });
      p.spawn(Priority::low, "worker", [this, &req, &give, items_per_node, hops, through, i](Context& c) {
        long injected = 0, taken = 0;
        while (injected < items_per_node || taken < through) {
          Item it{};
          if (injected < items_per_node) {
            it.v[0] = static_cast<std::uint64_t>(i);
            ++injected;
          } else {
            const char b = 1;
            c.out(req, &b, 1);
            c.in(give, it);
            ++taken;
          }
          c.charge(rt::cost::sphere_miss * 20);
          if (++it.v[1] == static_cast<std::uint64_t>(hops)) {
            ++delivered;
            continue;
          }
          c.out(c.link_out(1), it);
        }
      });
    }
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(machine_host_speed) {
  // Small by default (a test must take seconds); T800_RING_FULL=1 for the 64-node figure.
  const bool full = std::getenv("T800_RING_FULL") != nullptr;
  const int n = full ? 64 : 16, items = full ? 20 : 10, hops = full ? 64 : 16;
  double t_native = 0, t_model = 0;
  long native_delivered = 0;
  {
    runtime::NativeMachine m(runtime::NativeOptions{256 << 10});
    std::vector<runtime::Processor*> ps;
    for (int i = 0; i < n; ++i) ps.push_back(&m.add_processor("n" + std::to_string(i)));
    for (int i = 0; i < n; ++i) m.connect(*ps[i], 1, *ps[(i + 1) % n], 0);
    Ring ring;
    ring.start(ps, items, hops);
    const auto h0 = std::chrono::steady_clock::now();
    BOOST_TEST(m.run().finished);
    t_native = std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
    native_delivered = ring.delivered;
  }
  std::vector<std::unique_ptr<link::link_if>> links;
  std::vector<std::unique_ptr<T800>> ws;
  Params p = with_quantum(100 * us);
  p.stack_bytes = 256 << 10;
  for (int i = 0; i < n; ++i) ws.push_back(std::make_unique<T800>(("w" + std::to_string(i)).c_str(), p));
  for (int i = 0; i < n; ++i) {
    links.push_back(link::make_link("l" + std::to_string(i), os20()));
    ws[i]->bind_link(1, links[i]->end(0));
    ws[(i + 1) % n]->bind_link(0, links[i]->end(1));
  }
  std::vector<runtime::Processor*> ps;
  for (auto& w : ws) ps.push_back(&w->processor());
  Ring ring;
  ring.start(ps, items, hops);
  const auto h0 = std::chrono::steady_clock::now();
  sc_core::sc_start();
  t_model = std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
  for (auto& w : ws) w->rethrow_failure();
  BOOST_TEST(ring.delivered == static_cast<long>(n) * items);
  BOOST_TEST(native_delivered == ring.delivered);
  double busy = 0;
  for (auto& w : ws) busy += w->stats().busy_ps / 1e12;
  const double sim = sc_core::sc_time_stamp().to_seconds();
  std::printf("%d processors, %ld messages of 64 bytes: native %.3f s host, T800 model %.3f s host (x%.1f); "
              "simulated %.3f s, mean CPU utilisation %.0f %%\n",
              n, static_cast<long>(n) * items * hops, t_native, t_model, t_model / t_native, sim, 100 * busy / (n * sim));
}
