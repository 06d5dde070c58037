// T800 model testbenches: scheduler, cost model, decoupling.  One ctest entry a case
// (SystemC elaborates once per process).
#define SC_INCLUDE_DYNAMIC_PROCESSES  // sc_spawn (busy_signal_edges watches a signal)
#include <boost/test/unit_test.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>

#include <unistd.h>

#include <filesystem>
#include <functional>

#include "rt/kernel_costs.h"
#include "t800/t800.h"
#include "trace/trace.h"

using namespace transray;
using namespace transray::hw::t800;
using runtime::Context;
using runtime::Guard;
using runtime::Priority;
using rt::Op;
using rt::OpCounts;

namespace {
constexpr std::uint64_t us = 1'000'000;  // ps
constexpr std::uint64_t cyc = 50'000;    // ps per cycle at 20 MHz

Params quiet(std::uint64_t quantum_ps = 100 * us) {
  Params p;
  p.quantum_ps = quantum_ps;
  return p;
}

// The world outside the CPUs under test: runs `f` as a SystemC thread (it waits, then
// spawns processes into them from outside, as a link event would ready one).
struct Stim : sc_core::sc_module {
  SC_HAS_PROCESS(Stim);
  std::function<void()> f;
  Stim(sc_core::sc_module_name nm, std::function<void()> fn) : sc_module(nm), f(std::move(fn)) { SC_THREAD(run); }
  void run() { f(); }
};
}  // namespace

BOOST_AUTO_TEST_CASE(clock_periods) {
  Params p;
  BOOST_TEST(cycle_ps(p) == 50000u);
  p.clock_mhz = 25;
  BOOST_TEST(cycle_ps(p) == 40000u);
  p.clock_mhz = 30;
  BOOST_TEST(cycle_ps(p) == 33333u);
  p.cycle_ps = 12345;
  BOOST_TEST(cycle_ps(p) == 12345u);
  p.clock_mhz = 0;
  p.cycle_ps = 0;
  BOOST_CHECK_THROW(validate(p), std::invalid_argument);
  // A 30 MHz part really runs 1000 cycles in 33.333 us.
  Params q = quiet();
  q.clock_mhz = 30;
  T800 w("w", q);
  std::uint64_t t = 0;
  w.processor().spawn(Priority::low, "p", [&](Context& c) {
    const std::uint64_t t0 = c.now_ps();
    c.charge_cycles(1000);
    t = c.now_ps() - t0;
  });
  sc_core::sc_start();
  BOOST_TEST(t == 1000u * 33333u);
}

// The CPU's busy signal (traced as "<t800>.cpu.busy"): rises when a process starts,
// falls when the CPU idles, at the CPU's own times (its local time equals SystemC time
// at both edges).
BOOST_AUTO_TEST_CASE(busy_signal_edges) {
  namespace fs = std::filesystem;
  const fs::path vcd = fs::temp_directory_path() / ("t800_busy_" + std::to_string(::getpid()) + ".vcd");
  auto& trace = hw::trace::trace_service::instance();
  trace.open(vcd.string(), "w.cpu.busy");
  T800 w("w", quiet());
  const Params& P = w.params();
  auto* sig = dynamic_cast<sc_core::sc_signal<bool>*>(sc_core::sc_find_object("w.cpu.busy"));
  BOOST_REQUIRE(sig);
  std::vector<std::pair<std::uint64_t, bool>> edges;
  sc_core::sc_spawn_options o;
  o.spawn_method();
  o.set_sensitivity(&sig->value_changed_event());
  o.dont_initialize();
  sc_core::sc_spawn([&] { edges.push_back({sc_core::sc_time_stamp().value(), sig->read()}); }, "watch", &o);
  std::uint64_t ran_until = 0, woke = 0, ended = 0;
  const runtime::Ticks deadline = 1000;  // high-priority ticks: 1 us each
  w.processor().spawn(Priority::high, "p", [&](Context& c) {
    c.charge_cycles(1000);
    ran_until = c.now_ps();
    c.wait_until(deadline);
    woke = c.now_ps();
    c.charge_cycles(500);
    ended = c.now_ps();
  });
  sc_core::sc_start();
  trace.close();
  const std::uint64_t cyc = cycle_ps(P);
  BOOST_REQUIRE(edges.size() == 4u);
  BOOST_TEST((edges[0] == std::pair<std::uint64_t, bool>{0, true}));
  BOOST_TEST(!edges[1].second);
  BOOST_TEST(edges[1].first >= ran_until);  // the timer wait instruction, then idle
  BOOST_TEST(edges[1].first <= ran_until + 200 * cyc);
  BOOST_TEST((edges[2] == std::pair<std::uint64_t, bool>{deadline * 1'000'000, true}));
  BOOST_TEST(woke > edges[2].first);  // the resume is charged after the CPU wakes
  BOOST_TEST(!edges[3].second);
  BOOST_TEST(edges[3].first >= ended);
  BOOST_TEST(edges[3].first <= ended + 200 * cyc);
  BOOST_TEST(fs::file_size(vcd) > 0u);
  fs::remove(vcd);
}

// A high process woken by its timer pre-empts a CPU-bound low one at once (timers are
// local to the CPU, so this does not wait for a quantum boundary).
BOOST_AUTO_TEST_CASE(high_preempts_low) {
  T800 w("w", quiet());
  const Params& P = w.params();
  std::uint64_t h_start = 0, h_end = 0, l_end = 0;
  std::vector<std::uint64_t> l_chunks;  // end time of each low chunk
  w.processor().spawn(Priority::low, "l", [&](Context& c) {
    for (int i = 0; i < 400; ++i) {  // 400 x 100 cycles = 2 ms
      c.charge_cycles(100);
      l_chunks.push_back(c.now_ps());
    }
    l_end = c.now_ps();
  });
  w.processor().spawn(Priority::high, "h", [&](Context& c) {
    c.wait_until(500);  // 500 us
    h_start = c.now_ps();
    c.charge_cycles(1000);
    h_end = c.now_ps();
  });
  sc_core::sc_start();
  const auto st = w.stats();
  // h blocks first (switch from idle + tin), l starts; at 500 us l is inside a chunk;
  // the chunk ends past 500 us, the timer is seen there, h pre-empts.
  BOOST_TEST(h_start >= 500 * us);
  BOOST_TEST(h_start <= 500 * us + (100 + P.preempt_cycles) * cyc);
  BOOST_TEST(h_end - h_start == 1000 * cyc);
  // No low chunk ends inside h's run: the low process was not running.
  for (std::uint64_t t : l_chunks) BOOST_TEST((t <= h_start || t > h_end));
  // Low finishes 1000 cycles + switch costs later than it would have alone.
  const std::uint64_t alone = (P.switch_cycles + P.timer_wait_cycles + P.switch_cycles + 400 * 100) * cyc;
  BOOST_TEST(l_end == alone + (1000 + P.preempt_cycles + P.resume_cycles) * cyc);
  BOOST_TEST(st.preemptions == 1u);
  BOOST_TEST(st.high_ps == (P.switch_cycles + P.timer_wait_cycles + P.preempt_cycles + 1000) * cyc);
  BOOST_TEST(st.busy_ps == st.high_ps + st.low_ps);
  const auto times = w.process_times();
  BOOST_REQUIRE(times.size() == 2u);
  BOOST_TEST(times[0].name == "w.l");
  BOOST_TEST(times[0].busy_ps == st.low_ps);
  BOOST_TEST(times[1].busy_ps == st.high_ps);
  BOOST_TEST(times[1].finished);
}

// High priority is never timesliced: two CPU-bound high processes run one after the
// other, each until it ends or blocks.
BOOST_AUTO_TEST_CASE(high_runs_until_it_blocks) {
  T800 w("w", quiet());
  std::vector<std::pair<int, std::uint64_t>> log;
  for (int id = 0; id < 2; ++id) {
    w.processor().spawn(Priority::high, "h" + std::to_string(id), [&, id](Context& c) {
      for (int i = 0; i < 100; ++i) {  // 100 x 1000 cycles = 5 ms, beyond two timeslices
        c.charge_cycles(1000);
        log.push_back({id, c.now_ps()});
      }
      c.wait_until(c.timer() + 100);  // block: the other one may run now
      log.push_back({id, c.now_ps()});
    });
  }
  sc_core::sc_start();
  BOOST_REQUIRE(log.size() == 202u);
  for (int i = 0; i < 100; ++i) BOOST_TEST(log[i].first == 0);
  for (int i = 100; i < 200; ++i) BOOST_TEST(log[i].first == 1);
  BOOST_TEST(w.stats().timeslices == 0u);
  BOOST_TEST(w.stats().preemptions == 0u);
}

// Two CPU-bound low processes alternate every two timeslice periods: 2 x 1024 us
// (t414pc.html: "descheduled at first j/lend after two timeslices").
BOOST_AUTO_TEST_CASE(timeslicing) {
  T800 w("w", quiet());
  const Params& P = w.params();
  int last = -1;
  std::vector<std::uint64_t> switches;
  for (int id = 0; id < 2; ++id) {
    w.processor().spawn(Priority::low, "l" + std::to_string(id), [&, id](Context& c) {
      for (int i = 0; i < 20000; ++i) {  // 20000 x 10 cycles = 10 ms each
        if (last != id) {
          switches.push_back(c.now_ps());
          last = id;
        }
        c.charge_cycles(10);
      }
    });
  }
  sc_core::sc_start();
  BOOST_REQUIRE(switches.size() >= 8u);
  std::printf("timeslice switches (us):");
  for (auto t : switches) std::printf(" %.3f", t / 1e6);
  std::printf("\n");
  // Each slice ends at the first 10-cycle chunk boundary at or after a 1024 us tick,
  // two ticks after it started; the next process starts switch_cycles later.
  // (The last switch is l0 ending, not a timeslice.)
  for (std::size_t i = 1; i + 2 < switches.size(); ++i) {
    const std::uint64_t slice = switches[i + 1] - switches[i];
    BOOST_TEST(slice >= 2048 * us - 10 * cyc);
    BOOST_TEST(slice <= 2048 * us + (10 + P.switch_cycles) * cyc);
  }
  BOOST_TEST(switches[1] >= 2048 * us);
  BOOST_TEST(switches[1] <= 2048 * us + (10 + P.switch_cycles) * cyc);
  BOOST_TEST(w.stats().timeslices == switches.size() - 2);
}

// Reader (high) waits first; the writer (low) arrives, copies, and the reader pre-empts
// it.  Times follow the cycle rules exactly (docs/t800.md, soft channels).
BOOST_AUTO_TEST_CASE(soft_rendezvous_timing) {
  T800 w("w", quiet());
  const Params& P = w.params();
  runtime::Channel& ch = w.processor().make_channel("c");
  char got[17] = {};
  std::uint64_t r_done = 0, w_done = 0;
  w.processor().spawn(Priority::low, "writer", [&](Context& c) {
    c.out(ch, "0123456789abcdef", 16);
    w_done = c.now_ps();
  });
  w.processor().spawn(Priority::high, "reader", [&](Context& c) {
    c.in(ch, got, 16);
    r_done = c.now_ps();
  });
  sc_core::sc_start();
  BOOST_TEST(std::string(got) == "0123456789abcdef");
  const std::uint64_t copy = 4 * copy_word_cycles(P);  // 16 bytes = 4 words
  BOOST_TEST(copy == 24u);                             // 2 x (3 + 0) cycles a word
  // idle->reader switch, reader's in, reader->writer switch, writer's out, copy, pre-empt.
  const std::uint64_t r = P.switch_cycles + P.chan_cycles + P.switch_cycles + P.chan_cycles + copy + P.preempt_cycles;
  BOOST_TEST(r_done == r * cyc);
  BOOST_TEST(w_done == (r + P.resume_cycles) * cyc);  // resumes when the reader ends
  BOOST_TEST(w.stats().soft_messages == 1u);
  BOOST_TEST(w.stats().soft_bytes == 16u);
}

BOOST_AUTO_TEST_CASE(soft_rendezvous_writer_first) {
  T800 w("w", quiet());
  const Params& P = w.params();
  runtime::Channel& ch = w.processor().make_channel("c");
  std::uint64_t r_done = 0, w_done = 0, v = 0;
  w.processor().spawn(Priority::low, "writer", [&](Context& c) {
    const std::uint64_t x = 0x1122334455667788ull;
    c.out(ch, x);
    w_done = c.now_ps();
  });
  w.processor().spawn(Priority::low, "reader", [&](Context& c) {
    c.charge_cycles(500);  // arrives late
    c.in(ch, v);
    r_done = c.now_ps();
  });
  sc_core::sc_start();
  BOOST_TEST(v == 0x1122334455667788ull);
  const std::uint64_t copy = 2 * copy_word_cycles(P);
  const std::uint64_t r = P.switch_cycles + P.chan_cycles + P.switch_cycles + 500 + P.chan_cycles + copy;
  BOOST_TEST(r_done == r * cyc);
  // The writer was readied by the copy and runs when the reader ends.
  BOOST_TEST(w_done == (r + P.switch_cycles) * cyc);
}

BOOST_AUTO_TEST_CASE(alt_with_timeout) {
  T800 w("w", quiet());
  const Params& P = w.params();
  runtime::Channel& a = w.processor().make_channel("a");
  runtime::Channel& b = w.processor().make_channel("b");
  std::vector<std::pair<std::size_t, std::uint64_t>> picks;
  int va = 0, vb = 0;
  w.processor().spawn(Priority::high, "alter", [&](Context& c) {
    // 1: nothing ready -> the timeout at 1000 us.
    std::size_t i = c.alt({Guard::input(a), Guard::input(b), Guard::timeout(1000)});
    picks.push_back({i, c.now_ps()});
    // 2: wait for a writer; b's writer arrives first at 3000 us.
    i = c.alt({Guard::input(a), Guard::input(b), Guard::timeout(c.timer() + 10'000)});
    picks.push_back({i, c.now_ps()});
    c.in(b, vb);
    // 3: by 5000 us both writers wait: lowest index (a) wins.
    c.wait_until(5000);
    i = c.alt({Guard::input(b, false), Guard::input(a), Guard::input(b)});
    picks.push_back({i, c.now_ps()});
    c.in(a, va);
  });
  w.processor().spawn(Priority::low, "wb", [&](Context& c) {
    c.wait_until(3000 / 64 + 1);  // low ticks: 3008 us
    c.out(b, 2);
  });
  w.processor().spawn(Priority::low, "wa", [&](Context& c) {
    c.wait_until(4000 / 64);  // 3968 us
    c.out(a, 1);
  });
  sc_core::sc_start();
  BOOST_REQUIRE(picks.size() == 3u);
  BOOST_TEST(picks[0].first == 2u);
  BOOST_TEST(picks[0].second >= 1000 * us);
  BOOST_TEST(picks[0].second <= 1000 * us + (P.switch_cycles + P.chan_cycles) * cyc);
  BOOST_TEST(picks[1].first == 1u);
  BOOST_TEST(picks[1].second >= 3008 * us);
  BOOST_TEST(picks[1].second <= 3008 * us + 100 * cyc);
  BOOST_TEST(vb == 2);
  BOOST_TEST(picks[2].first == 1u);
  BOOST_TEST(va == 1);
}

// N loads from on-chip RAM cost N cycles; from external memory N x (3 + wait states).
BOOST_AUTO_TEST_CASE(memory_cost) {
  Params p = quiet();
  p.wait_states = 2;
  T800 w("w", p);
  constexpr std::uint64_t N = 10000;
  std::uint64_t on_chip = 0, external = 0, on_chip_db = 0, external_db = 0;
  w.processor().spawn(Priority::low, "m", [&](Context& c) {
    OpCounts local, db;
    local[Op::local_load] = N;
    db[Op::db_load] = N;
    std::uint64_t t0 = c.now_ps();
    c.charge(local);
    on_chip = c.now_ps() - t0;
    t0 = c.now_ps();
    c.charge(db);
    external = c.now_ps() - t0;
    c.set_precision(runtime::Precision::double_length);  // a real is 2 words
    t0 = c.now_ps();
    c.charge(local);
    on_chip_db = c.now_ps() - t0;
    t0 = c.now_ps();
    c.charge(db);
    external_db = c.now_ps() - t0;
  });
  sc_core::sc_start();
  BOOST_TEST(on_chip == N * cyc);
  BOOST_TEST(external == N * (3 + 2) * cyc);
  BOOST_TEST(on_chip_db == 2 * N * cyc);
  BOOST_TEST(external_db == 2 * N * (3 + 2) * cyc);
  std::printf("%llu loads: on-chip %.1f us, external (2 wait states) %.1f us\n",
              static_cast<unsigned long long>(N), on_chip / 1e6, external / 1e6);
  BOOST_TEST(w.stats().op_cycles[static_cast<int>(Op::db_load)] == 3 * N * 5);
}

// A process's locals cost what its workspace's memory costs: on-chip (1 cycle a word)
// while the workspaces spawned before it left room, else external (3 + wait states);
// with no on-chip RAM (on_chip_bytes 0) every workspace is external.
BOOST_AUTO_TEST_CASE(workspace_placement_prices_locals) {
  Params p = quiet();
  p.wait_states = 2;
  p.on_chip_bytes = 1024;  // 112 reserved: room for the first 800-byte workspace only
  T800 w("w", p);
  constexpr std::uint64_t N = 10000;
  std::uint64_t first = 0, second = 0, third = 0, first_store = 0, second_store = 0;
  auto body = [](std::uint64_t* load, std::uint64_t* store) {
    return [load, store](Context& c) {
      OpCounts o;
      o[Op::local_load] = N;
      std::uint64_t t0 = c.now_ps();
      c.charge(o);
      *load = c.now_ps() - t0;
      if (!store) return;
      OpCounts st;
      st[Op::local_store] = N;
      c.set_precision(runtime::Precision::double_length);
      t0 = c.now_ps();
      c.charge(st);
      *store = c.now_ps() - t0;
    };
  };
  // High priority: each runs its charges without being timesliced.
  w.processor().spawn(Priority::high, "on", body(&first, &first_store), 800);
  w.processor().spawn(Priority::high, "off", body(&second, &second_store), 800);
  w.processor().spawn(Priority::high, "small", body(&third, nullptr), 100);  // 112 + 800 + 100 fits
  BOOST_TEST(w.processor().memory(runtime::Memory::on_chip).used == 1012u);
  BOOST_TEST(w.processor().memory(runtime::Memory::external).used == 800u);
  sc_core::sc_start();
  BOOST_TEST(first == N * cyc);
  BOOST_TEST(first_store == 2 * N * cyc);
  BOOST_TEST(second == N * (3 + 2) * cyc);
  BOOST_TEST(second_store == 2 * N * (3 + 2) * cyc);
  BOOST_TEST(third == N * cyc);
  BOOST_TEST(w.stats().external_workspaces == 1u);
  BOOST_TEST(w.processor().memory(runtime::Memory::on_chip).used == runtime::default_reserved_on_chip_bytes);
  BOOST_TEST(w.processor().memory(runtime::Memory::on_chip).peak == 1012u);
}

BOOST_AUTO_TEST_CASE(no_on_chip_ram_puts_every_workspace_external) {
  Params p = quiet();
  p.on_chip_bytes = 0;  // the DisableIntRAM pin
  T800 w("w", p);
  constexpr std::uint64_t N = 10000;
  std::uint64_t t = 0;
  w.processor().spawn(Priority::high, "m", [&](Context& c) {
    OpCounts o;
    o[Op::local_load] = N;
    const std::uint64_t t0 = c.now_ps();
    c.charge(o);
    t = c.now_ps() - t0;
  });
  sc_core::sc_start();
  BOOST_TEST(t == N * (3 + p.wait_states) * cyc);
  BOOST_TEST(w.processor().memory(runtime::Memory::on_chip).peak == 0u);
  BOOST_TEST(w.stats().external_workspaces == 1u);
}

namespace {
// A ray's work in a small scene: 8 spheres and 8 triangles tested (one hit each),
// the boxes of 4 cells, the hit's normal and point, and one spawned ray's origin.
OpCounts typical_mix() {
  using namespace rt::cost;
  return prepare_ray + sphere_ray_setup * 8 + sphere_miss * 7 + sphere_hit + triangle_miss * 7 +
         triangle_hit + box_hit * 4 + sphere_normal + sphere_hit_point + offset_origin;
}
std::uint64_t flops(const OpCounts& m) { return m[Op::fp_add] + m[Op::fp_mul] + m[Op::fp_div] + m[Op::fp_sqrt]; }
}  // namespace

// The same op mix in single and double length: double costs what the table says more.
BOOST_AUTO_TEST_CASE(precision_cost) {
  T800 w("w", quiet());
  const OpCounts mix = typical_mix();
  std::uint64_t t_sn = 0, t_db = 0;
  w.processor().spawn(Priority::low, "m", [&](Context& c) {
    std::uint64_t t0 = c.now_ps();
    c.charge(mix);
    t_sn = c.now_ps() - t0;
    c.set_precision(runtime::Precision::double_length);
    t0 = c.now_ps();
    c.charge(mix);
    t_db = c.now_ps() - t0;
  });
  sc_core::sc_start();
  const CycleTable t = cycle_table(w.params());
  BOOST_TEST(t_sn == price(t, mix, runtime::Precision::single_length) * cyc);
  BOOST_TEST(t_db == price(t, mix, runtime::Precision::double_length) * cyc);
  BOOST_TEST(t_db > t_sn);
  std::printf("typical mix: single %.2f us, double %.2f us (x%.3f)\n", t_sn / 1e6, t_db / 1e6,
              static_cast<double>(t_db) / t_sn);
}

// The default table lands a ray-tracing mix near the sustained 1.5 Mflops of a T800-20
// (transputer.net gallery), i.e. about 13 cycles a flop.
BOOST_AUTO_TEST_CASE(calibration_mix) {
  const Params p;
  const CycleTable t = cycle_table(p);
  const OpCounts mix = typical_mix();
  const double c_sn = static_cast<double>(price(t, mix, runtime::Precision::single_length)) / flops(mix);
  const double c_db = static_cast<double>(price(t, mix, runtime::Precision::double_length)) / flops(mix);
  std::printf("typical mix: %llu flops; %.2f cycles/flop single (%.2f Mflops @20 MHz), %.2f double (%.2f)\n",
              static_cast<unsigned long long>(flops(mix)), c_sn, 20.0 / c_sn, c_db, 20.0 / c_db);
  BOOST_TEST(c_sn > 12.8);  // 1.56 Mflops
  BOOST_TEST(c_sn < 13.8);  // 1.45 Mflops
  BOOST_TEST(c_db > c_sn);
}

// The same workload on T800s that differ only in their quantum, with and without
// rewind_preemption.  A pre-emption caused from outside the CPU (a high process started
// by another SystemC thread) is exact with rewind (the clock is wound back to the
// event) and at most one quantum late without; the order of events within the
// pre-empted CPU moves by at most one quantum's worth of its work.
BOOST_AUTO_TEST_CASE(quantum_effect) {
  const std::uint64_t quanta[] = {0, 1 * us, 10 * us, 100 * us, 1000 * us};
  constexpr int nq = 5, n = 2 * nq;  // [0, nq): plain quantum; [nq, n): rewind
  std::vector<std::unique_ptr<T800>> ws;
  std::vector<std::vector<std::string>> logs(n);
  std::vector<std::uint64_t> h_start(n), l_end(n);
  for (int k = 0; k < n; ++k) {
    Params p = quiet(quanta[k % nq]);
    p.rewind_preemption = k >= nq;
    ws.push_back(std::make_unique<T800>(("w" + std::to_string(k)).c_str(), p));
    ws[k]->processor().spawn(Priority::low, "l", [&, k](Context& c) {
      for (int i = 0; i < 300; ++i) {
        c.charge_cycles(200);
        logs[k].push_back("l" + std::to_string(i));
      }
      l_end[k] = c.now_ps();
    });
  }
  const std::uint64_t t_ext = 1234567890;  // ps: an external event at 1234.56789 us
  Stim stim("stim", [&] {
    sc_core::wait(sc_core::sc_time::from_value(t_ext));
    for (int k = 0; k < n; ++k)
      ws[k]->processor().spawn(Priority::high, "h", [&, k](Context& c) {
        h_start[k] = c.now_ps();
        logs[k].push_back("h");
        c.charge_cycles(100);
      });
  });
  sc_core::sc_start();
  const std::uint64_t preempt = ws[0]->params().preempt_cycles * cyc;
  for (int k = 0; k < n; ++k) {
    BOOST_TEST(logs[k].size() == 301u);
    const std::uint64_t q = quanta[k % nq];
    std::printf("quantum %7.1f us, rewind %d: h started %.3f us after the event, l ended at %.3f us\n", q / 1e6,
                k >= nq, (h_start[k] - t_ext) / 1e6, l_end[k] / 1e6);
    if (k >= nq) {
      BOOST_TEST(h_start[k] == t_ext + preempt);  // exact
    } else {
      // Seen at the first chunk end at or after the quantum boundary (quantum 0: after
      // the event), plus the pre-emption.
      const std::uint64_t boundary = q ? (t_ext / q + 1) * q : t_ext;
      BOOST_TEST(h_start[k] >= t_ext + preempt);
      BOOST_TEST(h_start[k] <= boundary + 200 * cyc + preempt);
    }
    // Total work is the same, so the low process ends at the same time.
    BOOST_TEST(l_end[k] == l_end[0]);
    const auto st = ws[k]->stats();
    BOOST_TEST(st.busy_ps + st.idle_ps == ws[k]->local_time_ps());
    // Switch costs count to the process switched to: low gets idle->l and the resume.
    BOOST_TEST(st.high_ps == 100 * cyc + preempt);
    BOOST_TEST(st.low_ps == l_end[k] - 100 * cyc - preempt);
  }
  // The interleaving point in the log moves by at most a quantum of chunks.
  const auto pos0 = std::find(logs[0].begin(), logs[0].end(), "h") - logs[0].begin();
  for (int k = 1; k < n; ++k) {
    const auto posk = std::find(logs[k].begin(), logs[k].end(), "h") - logs[k].begin();
    const long max_shift = static_cast<long>(quanta[k % nq] / (200 * cyc)) + 1;
    BOOST_TEST(posk >= pos0);
    BOOST_TEST(posk - pos0 <= max_shift);
  }
}

// An outside event while the CPU runs ahead through its own scheduling points: a low
// process (10 us charges) hands each result to a high one over a soft channel, so the CPU
// switches low -> high -> low every 10.4 us without a quantum sync.  A high process
// spawned from outside at t is, on the hardware, running 19 cycles (the pre-emption)
// after t.  Before the fifteenth session the CPU chose the low process again after each
// high one without looking at SystemC, and the rewind at the next quantum sync could go
// back only to the low process's last start: the new process started up to a quantum
// late.  Now the CPU catches up before it picks a low process: late by at most the
// low process's current charge and one high run, at any quantum.  With
// sync_on_communication the low process catches up before its own output too, and the
// start is exact.
BOOST_AUTO_TEST_CASE(outside_event_between_own_scheduling_points) {
  const std::uint64_t quanta[] = {1 * us, 100 * us, 1000 * us};
  constexpr int nq = 3, n = 2 * nq;  // [0, nq): default; [nq, n): sync_on_communication
  std::vector<std::unique_ptr<T800>> ws;
  std::vector<std::uint64_t> h_start(n), l_end(n);
  std::vector<int> h_after(n, -1);  // results handed over before the new process ran
  std::vector<int> handed(n, 0);
  for (int k = 0; k < n; ++k) {
    Params p = quiet(quanta[k % nq]);
    p.sync_on_communication = k >= nq;
    ws.push_back(std::make_unique<T800>(("w" + std::to_string(k)).c_str(), p));
    runtime::Channel& ch = ws[k]->processor().make_channel("results");
    ws[k]->processor().spawn(Priority::low, "compute", [&, k, chp = &ch](Context& c) {
      for (int i = 0; i < 100; ++i) {
        c.charge_cycles(200);
        c.out(*chp, &i, sizeof i);
      }
      l_end[k] = c.now_ps();
    });
    ws[k]->processor().spawn(Priority::high, "mux", [&, k, chp = &ch](Context& c) {
      for (;;) {
        int v = 0;
        c.in(*chp, &v, sizeof v);
        ++handed[k];
        c.charge_cycles(5);
      }
    });
  }
  const std::uint64_t t_ext = 333333333;  // ps: an outside event at 333.333 us
  Stim stim("stim", [&] {
    sc_core::wait(sc_core::sc_time::from_value(t_ext));
    for (int k = 0; k < n; ++k)
      ws[k]->processor().spawn(Priority::high, "h", [&, k](Context& c) {
        h_start[k] = c.now_ps();
        h_after[k] = handed[k];
        c.charge_cycles(100);
      });
  });
  sc_core::sc_start();
  const Params& P = ws[0]->params();
  const std::uint64_t preempt = P.preempt_cycles * cyc;
  // One low charge, the hand-over (two channel instructions, one word copied), the high
  // process's run and the switches around it.
  const std::uint64_t bound =
      (200 + 2 * P.chan_cycles + copy_word_cycles(P) + 5 + 2 * P.switch_cycles) * cyc + preempt;
  for (int k = 0; k < n; ++k) {
    std::printf("quantum %7.1f us, sync_on_communication %d: h started %.3f us after the event, after %d results; "
                "compute ended at %.3f us\n",
                quanta[k % nq] / 1e6, k >= nq, (h_start[k] - t_ext) / 1e6, h_after[k], l_end[k] / 1e6);
    BOOST_TEST(handed[k] == 100);
    BOOST_TEST(h_start[k] >= t_ext + preempt);
    if (k >= nq) {
      // Exact: the same start, order and end as with a 1 us quantum (a sync in every
      // charge), at every quantum.
      BOOST_TEST(h_start[k] == t_ext + preempt);
      BOOST_TEST(h_after[k] == h_after[0]);
      BOOST_TEST(l_end[k] == l_end[0]);
    } else {
      BOOST_TEST(h_start[k] <= t_ext + bound);
    }
  }
  BOOST_TEST(h_start[0] == t_ext + preempt);  // the 1 us quantum syncs inside each charge
}

// Context::synchronise (used before a control-bus register access): SystemC time is
// brought up to the process's own, so what the access touches is seen at that instant;
// without it SystemC lags a CPU that runs ahead by up to a quantum.  For a low process a
// high one readied from outside inside the wait pre-empts it there, exactly.
BOOST_AUTO_TEST_CASE(synchronise_brings_systemc_time_to_the_process) {
  T800 w("w", quiet(1000 * us));
  std::uint64_t before_sc = 0, before_local = 0, after_sc = 0, after_local = 0, h_start = 0;
  w.processor().spawn(Priority::low, "l", [&](Context& c) {
    c.charge_cycles(5000);  // 250 us, inside the first quantum: no sync of its own
    before_sc = sc_core::sc_time_stamp().value();
    before_local = c.now_ps();
    c.synchronise();
    after_sc = sc_core::sc_time_stamp().value();
    after_local = c.now_ps();
  });
  Stim stim("stim", [&] {
    sc_core::wait(sc_core::sc_time::from_value(100 * us));
    w.processor().spawn(Priority::high, "h", [&](Context& c) {
      h_start = c.now_ps();
      c.charge_cycles(100);
    });
  });
  sc_core::sc_start();
  const Params& P = w.params();
  BOOST_TEST(before_sc == 0u);  // ran ahead
  BOOST_TEST(before_local == (P.switch_cycles + 5000) * cyc);
  BOOST_TEST(after_sc == after_local);  // caught up
  BOOST_TEST(h_start == 100 * us + P.preempt_cycles * cyc);  // pre-empted inside the wait, exactly
  BOOST_TEST(after_local == before_local + (100 + P.preempt_cycles + P.resume_cycles) * cyc);
}

// A low process whose charges (1 ms) are longer than the gaps between outside events
// (a high process spawned every 50 us).  Each pre-emption is exact, and the low process
// resumes with the work it charged beyond it as a debt.  What the low process does between
// charges (here: note the time) must not be seen by a later high process more than a
// quantum and a charge ahead of that process's own time.  Before the debt was waited out
// on resuming, each rewind started from the last one's debt: the low process ran ever
// further ahead and the high processes saw its notes up to 19 ms early.
BOOST_AUTO_TEST_CASE(rewinds_do_not_compound) {
  constexpr std::uint64_t quantum = 100 * us, charge = 20000;  // cycles: 1 ms
  T800 w("w", quiet(quantum));
  std::vector<std::uint64_t> notes;  // the low process's time after each charge
  std::uint64_t l_end = 0;
  w.processor().spawn(Priority::low, "l", [&](Context& c) {
    for (int i = 0; i < 20; ++i) {
      c.charge_cycles(charge);
      notes.push_back(c.now_ps());
    }
    l_end = c.now_ps();
  });
  struct Seen {
    std::uint64_t spawned, started, newest_note;
  };
  std::vector<Seen> seen;
  constexpr int highs = 300;  // 15 ms of them, every 50 us from 25 us
  Stim stim("stim", [&] {
    sc_core::wait(sc_core::sc_time::from_value(25 * us));
    for (int i = 0; i < highs; ++i) {
      const std::uint64_t at = sc_core::sc_time_stamp().value();
      w.processor().spawn(Priority::high, "h" + std::to_string(i), [&, at](Context& c) {
        seen.push_back({at, c.now_ps(), notes.empty() ? 0 : notes.back()});
        c.charge_cycles(100);
      });
      sc_core::wait(sc_core::sc_time::from_value(50 * us));
    }
  });
  sc_core::sc_start();
  BOOST_REQUIRE_EQUAL(seen.size(), static_cast<std::size_t>(highs));
  const std::uint64_t preempt = w.params().preempt_cycles * cyc;
  std::uint64_t worst_early = 0, worst_late = 0;
  for (const Seen& s : seen) {
    worst_late = std::max(worst_late, s.started - s.spawned - preempt);
    if (s.newest_note > s.started) worst_early = std::max(worst_early, s.newest_note - s.started);
  }
  std::printf("rewinds: newest low note seen up to %.3f us ahead of the high process, high start up to %.3f us late\n",
              worst_early / 1e6, worst_late / 1e6);
  BOOST_TEST(worst_early <= quantum + charge * cyc);
  for (const Seen& s : seen) BOOST_TEST(s.started >= s.spawned + preempt);
  // Every pre-emption and the low process's end are where the hardware has them.
  const Params& P = w.params();
  BOOST_TEST(l_end == (P.switch_cycles + 20 * charge) * cyc + highs * (P.preempt_cycles + 100 + P.resume_cycles) * cyc);
  const auto st = w.stats();
  BOOST_TEST(st.busy_ps + st.idle_ps == w.local_time_ps());
  BOOST_TEST(st.preemptions == static_cast<std::uint64_t>(highs));
}

// The utilisation timeline (record_utilisation) of the same rewinding CPU: the bins add
// up to the busy times, no bin holds more than its width (a rewind's cut-off work is
// placed where the low process resumes, not over the high process that pre-empted it),
// the CPU is busy every ps until the low process ends, and each 50 us bin holds exactly
// one high process with its pre-emption switch.
BOOST_AUTO_TEST_CASE(utilisation_follows_rewinds) {
  constexpr std::uint64_t quantum = 100 * us, charge = 20000, bin = 50 * us;
  T800 w("w", quiet(quantum));
  w.record_utilisation(bin);
  std::uint64_t l_end = 0;
  w.processor().spawn(Priority::low, "l", [&](Context& c) {
    for (int i = 0; i < 20; ++i) c.charge_cycles(charge);
    l_end = c.now_ps();
  });
  constexpr int highs = 300;
  Stim stim("stim", [&] {
    sc_core::wait(sc_core::sc_time::from_value(25 * us));
    for (int i = 0; i < highs; ++i) {
      w.processor().spawn(Priority::high, "h" + std::to_string(i), [](Context& c) { c.charge_cycles(100); });
      sc_core::wait(sc_core::sc_time::from_value(50 * us));
    }
  });
  sc_core::sc_start();
  const auto st = w.stats();
  BOOST_REQUIRE(st.preemptions == static_cast<std::uint64_t>(highs));
  const UtilisationTimeline u = w.utilisation();
  BOOST_TEST(u.bin_ps() == bin);
  BOOST_TEST(u.total_ps(Priority::high) == st.high_ps);
  BOOST_TEST(u.total_ps(Priority::low) == st.low_ps);
  const std::uint64_t high_each = (w.params().preempt_cycles + 100) * cyc;
  std::size_t over = 0, gaps = 0, wrong_high = 0;
  for (std::size_t b = 0; b < u.bins(); ++b) {
    const std::uint64_t busy = u.busy_ps(b, Priority::high) + u.busy_ps(b, Priority::low);
    over += busy > bin;
    if ((b + 1) * bin <= l_end) gaps += busy != bin;
    if (b < static_cast<std::size_t>(highs)) wrong_high += u.busy_ps(b, Priority::high) != high_each;
  }
  BOOST_TEST(over == 0u);
  BOOST_TEST(gaps == 0u);
  BOOST_TEST(wrong_high == 0u);
  BOOST_TEST(u.bins() == (l_end - 1) / bin + 1);
}

// UtilisationTimeline on its own: segments spread over bins, a cut taken back, and past
// max_bins the width doubles with every ps kept.
BOOST_AUTO_TEST_CASE(utilisation_bins_and_widening) {
  UtilisationTimeline u(10);
  u.add(5, 27, Priority::low);  // 5 + 10 + 7
  BOOST_TEST(u.bins() == 3u);
  BOOST_TEST(u.busy_ps(0, Priority::low) == 5u);
  BOOST_TEST(u.busy_ps(1, Priority::low) == 10u);
  BOOST_TEST(u.busy_ps(2, Priority::low) == 7u);
  u.remove(18, 27, Priority::low);
  BOOST_TEST(u.busy_ps(1, Priority::low) == 8u);
  BOOST_TEST(u.busy_ps(2, Priority::low) == 0u);
  u.add(18, 20, Priority::high);
  BOOST_TEST(u.busy_ps(1, Priority::high) == 2u);
  const std::uint64_t far = 10 * UtilisationTimeline::max_bins * 3;  // needs 4x wider bins
  u.add(far - 40, far, Priority::high);
  BOOST_TEST(u.bin_ps() == 40u);
  BOOST_TEST(u.bins() <= UtilisationTimeline::max_bins);
  BOOST_TEST(u.total_ps(Priority::low) == 13u);
  BOOST_TEST(u.total_ps(Priority::high) == 42u);
  BOOST_TEST(u.busy_ps(0, Priority::low) == 13u);  // [0, 40): 5 + 8
  UtilisationTimeline v(10);
  v.add(0, 100, Priority::low);
  v.coarsen_to(40);
  BOOST_TEST(v.busy_ps(0, Priority::low) == 40u);
  BOOST_TEST(v.busy_ps(2, Priority::low) == 20u);
  BOOST_CHECK_THROW(v.coarsen_to(60), std::invalid_argument);
  BOOST_CHECK_THROW(UtilisationTimeline(0), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(memory_is_finite) {
  Params p = quiet();
  p.external_bytes = 100000;
  T800 w("w9", p);
  std::string what;
  w.processor().spawn(Priority::low, "db", [&](Context& c) {
    void* a = c.allocate(60000);
    try {
      c.allocate(50000);
    } catch (const runtime::OutOfMemory& e) {
      what = e.what();
    }
    c.deallocate(a);
    // The bytes below MemStart and this process's workspace are on-chip already.
    c.allocate(4096 - runtime::default_reserved_on_chip_bytes - runtime::default_workspace_bytes, runtime::Memory::on_chip);
    c.allocate(1, runtime::Memory::on_chip);  // on-chip is full: not caught
  });
  sc_core::sc_start();
  BOOST_TEST(what == "w9: external memory exhausted: asked for 50000 bytes with 60000 of 100000 in use");
  BOOST_CHECK_THROW(w.rethrow_failure(), runtime::OutOfMemory);
  BOOST_TEST(w.processor().memory(runtime::Memory::external).peak == 60000u);
}

BOOST_AUTO_TEST_CASE(firmware_error_stops_simulation) {
  T800 w("w", quiet());
  runtime::Channel& ch = w.processor().make_channel("c");
  bool later = false;
  w.processor().spawn(Priority::low, "a", [&](Context& c) { c.out(ch, 1); });
  w.processor().spawn(Priority::low, "b", [&](Context& c) {
    char x;
    c.in(ch, &x, 1);  // size mismatch
  });
  w.processor().spawn(Priority::low, "c", [&](Context& c) {
    c.wait_until(1000);
    later = true;
  });
  sc_core::sc_start();
  BOOST_CHECK_THROW(w.rethrow_failure(), runtime::RuntimeError);
  BOOST_TEST(!later);
  try {
    w.rethrow_failure();
  } catch (const std::exception& e) {
    BOOST_TEST(std::string(e.what()) == "w.b: channel 'w.c' size mismatch: out 4 bytes, in 1 bytes");
  }
}

// Host speed of the model's hot paths (figures only; no host-time assertion).
BOOST_AUTO_TEST_CASE(host_speed) {
  const char* q = std::getenv("T800_QUANTUM_US");
  T800 w("w", quiet((q ? std::strtoull(q, nullptr, 10) : 100) * us));
  runtime::Channel& ping = w.processor().make_channel("ping");
  runtime::Channel& pong = w.processor().make_channel("pong");
  constexpr int charges = 2'000'000, messages = 200'000;
  const OpCounts small = rt::cost::sphere_miss;  // ~250 cycles: one intersection test
  double t_charge = 0, t_msg = 0;
  std::uint64_t sim_charge = 0;
  w.processor().spawn(Priority::low, "cpu", [&](Context& c) {
    auto h0 = std::chrono::steady_clock::now();
    for (int i = 0; i < charges; ++i) c.charge(small);
    t_charge = std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
    sim_charge = c.now_ps();
    h0 = std::chrono::steady_clock::now();
    for (int i = 0; i < messages; ++i) {
      c.out(ping, i);
      int v;
      c.in(pong, v);
      if (v != i) throw std::runtime_error("echo out of order");
    }
    t_msg = std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
    c.out(ping, -1);
  });
  w.processor().spawn(Priority::high, "echo", [&](Context& c) {
    for (;;) {
      int v;
      c.in(ping, v);
      if (v < 0) break;
      c.out(pong, v);
    }
  });
  sc_core::sc_start();
  const auto st = w.stats();
  BOOST_TEST(st.ops[Op::fp_mul] == charges * small[Op::fp_mul]);
  BOOST_TEST(st.soft_messages == 2u * messages + 1);
  std::printf("charge(): %.1f ns host each (%.0f simulated us per host s at quantum 100 us)\n",
              t_charge / charges * 1e9, sim_charge / 1e6 / t_charge);
  std::printf("soft rendezvous with a process switch: %.0f ns host per message (%llu switches)\n",
              t_msg / (2.0 * messages) * 1e9, static_cast<unsigned long long>(st.context_switches));
}

// Many processes on one T800: 500 writers (half high, half low) fan in through one ALT.
BOOST_AUTO_TEST_CASE(many_processes) {
  constexpr int n = 500;
  Params p = quiet();
  p.stack_bytes = 64 << 10;
  T800 w("w", p);
  std::vector<runtime::Channel*> chans;
  for (int i = 0; i < n; ++i) chans.push_back(&w.processor().make_channel("c" + std::to_string(i)));
  long sum = 0;
  for (int i = 0; i < n; ++i)
    w.processor().spawn(i % 2 ? Priority::high : Priority::low, "w" + std::to_string(i), [&, i](Context& c) {
      c.charge_cycles(10 * (i % 7));
      c.out(*chans[i], i);
    });
  w.processor().spawn(Priority::low, "sink", [&](Context& c) {
    std::vector<Guard> g;
    for (auto* ch : chans) g.push_back(Guard::input(*ch));
    for (int k = 0; k < n; ++k) {
      const std::size_t i = c.alt(g.data(), g.size());
      int v;
      c.in(*chans[i], v);
      g[i].enabled = false;
      sum += v;
    }
  });
  sc_core::sc_start();
  w.rethrow_failure();
  BOOST_TEST(sum == static_cast<long>(n) * (n - 1) / 2);
  BOOST_TEST(w.stats().processes_finished == static_cast<std::uint64_t>(n + 1));
  BOOST_TEST(w.unfinished().empty());
}

// Three low processes share the CPU round-robin; a high process spawned by a low one
// runs at once (pre-emption at the spawn).
BOOST_AUTO_TEST_CASE(round_robin_and_spawn_preemption) {
  T800 w("w", quiet());
  std::vector<int> order;
  int last = -1;
  for (int id = 0; id < 3; ++id)
    w.processor().spawn(Priority::low, "l" + std::to_string(id), [&, id](Context& c) {
      for (int i = 0; i < 3000; ++i) {  // 3000 x 100 cycles = 15 ms
        if (last != id) order.push_back(last = id);
        c.charge_cycles(100);
      }
    });
  std::uint64_t spawned_at = 0, started_at = 0;
  w.processor().spawn(Priority::low, "parent", [&](Context& c) {
    c.wait_until(1);  // 64 us: behind the three in the queue
    spawned_at = c.now_ps();
    c.spawn(Priority::high, "child", [&](Context& cc) { started_at = cc.now_ps(); });
  });
  sc_core::sc_start();
  // l0 l1 l2 parent(blocks at once) ... then l0 l1 l2 l0 ...: strict rotation.
  BOOST_REQUIRE(order.size() >= 6u);
  for (std::size_t i = 0; i < 6; ++i) BOOST_TEST(order[i] == static_cast<int>(i % 3));
  BOOST_TEST(started_at == spawned_at + w.params().preempt_cycles * cyc);
}

// The platform may start firmware between runs (sc_start(duration) then sc_start()).
BOOST_AUTO_TEST_CASE(spawn_between_runs) {
  T800 w("w", quiet());
  std::uint64_t first = 0, second = 0;
  w.processor().spawn(Priority::low, "a", [&](Context& c) { first = c.now_ps(); });
  sc_core::sc_start(sc_core::sc_time(1, sc_core::SC_MS));
  w.processor().spawn(Priority::low, "b", [&](Context& c) {
    c.charge_cycles(10);
    second = c.now_ps();
  });
  sc_core::sc_start();
  BOOST_TEST(first == w.params().switch_cycles * cyc);
  BOOST_TEST(second == 1000 * us + (w.params().switch_cycles + 10) * cyc);
  BOOST_TEST(w.unfinished().empty());
}
