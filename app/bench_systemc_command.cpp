// `transray bench-systemc [--events N] [--pending K]`: the host cost of SystemC's own event
// scheme on this machine, the floor under every model built on it.  Three phases, each
// with K other timed events pending far ahead (a machine of many processes keeps its
// timed-event heap that full), one JSON object:
//   timed_method_ns   a method process re-notifying itself 10 ns ahead (one timed event);
//   timed_thread_ns   two threads waking each other 10 ns ahead (a timed event and a
//                     thread switch), per wake-up;
//   delta_thread_ns   the same with SC_ZERO_TIME notifications (a delta cycle, no heap).
// A simulated machine that models each link message as at least one timed event and a
// process wake-up cannot run faster than (link messages) x timed_thread_ns of host time;
// docs/machine.md uses it to bound the host-time target.
#include <chrono>
#include <cstdint>
#include <iostream>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <systemc>

#include "command.h"

namespace {

using namespace sc_core;

struct Floor : sc_module {
  std::uint64_t n = 0, method_steps = 0, thread_wakes = 0, delta_wakes = 0;
  sc_event tick, ping, pong, dping, dpong, go_threads, go_delta;
  std::vector<std::unique_ptr<sc_event>> background;
  SC_HAS_PROCESS(Floor);
  explicit Floor(const sc_module_name& nm) : sc_module(nm) {
    SC_METHOD(step);
    sensitive << tick;
    dont_initialize();
    SC_THREAD(pinger);
    SC_THREAD(ponger);
    SC_THREAD(dpinger);
    SC_THREAD(dponger);
  }
  void step() {
    if (++method_steps < n) tick.notify(10, SC_NS);
  }
  void pinger() {
    wait(go_threads);
    for (std::uint64_t i = 0; i < n / 2; ++i) {
      ping.notify(10, SC_NS);
      wait(pong);
      ++thread_wakes;
    }
  }
  void ponger() {
    for (;;) {
      wait(ping);
      ++thread_wakes;
      pong.notify(10, SC_NS);
    }
  }
  void dpinger() {
    wait(go_delta);
    for (std::uint64_t i = 0; i < n / 2; ++i) {
      dping.notify(SC_ZERO_TIME);
      wait(dpong);
      ++delta_wakes;
    }
  }
  void dponger() {
    for (;;) {
      wait(dping);
      ++delta_wakes;
      dpong.notify(SC_ZERO_TIME);
    }
  }
};

int run_bench_systemc(int argc, char** argv) {
  CLI::App app{"Host cost of SystemC's timed events, thread switches and delta cycles", argv[0]};
  std::uint64_t events = 2000000;
  std::uint64_t pending = 8192;
  app.add_option("--events", events, "events per phase")->check(CLI::Range(std::uint64_t{2}, std::uint64_t{1} << 32));
  app.add_option("--pending", pending, "other timed events pending during the measurement")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 24));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  Floor f("floor");
  f.n = events;
  using clock = std::chrono::steady_clock;
  sc_start(SC_ZERO_TIME);  // elaborate and park the threads
  // The pending events, spread over a far future the phases never reach.
  for (std::uint64_t k = 0; k < pending; ++k) {
    f.background.push_back(std::make_unique<sc_event>());
    f.background.back()->notify(sc_time(1000.0 + static_cast<double>(k), SC_SEC));
  }
  // Each phase runs just past its own last event (n events 10 ns apart).
  const sc_time span(10.0 * static_cast<double>(events) + 100.0, SC_NS);
  auto phase = [&span](auto&& kick) {
    const auto t0 = clock::now();
    kick();
    sc_start(span);
    return std::chrono::duration<double>(clock::now() - t0).count();
  };
  const double tm = phase([&] { f.tick.notify(10, SC_NS); });
  const double tt = phase([&] { f.go_threads.notify(SC_ZERO_TIME); });
  const double td = phase([&] { f.go_delta.notify(SC_ZERO_TIME); });
  nlohmann::json j;
  j["events"] = events;
  j["pending"] = pending;
  j["timed_method_ns"] = 1e9 * tm / static_cast<double>(f.method_steps);
  j["timed_thread_ns"] = 1e9 * tt / static_cast<double>(f.thread_wakes);
  j["delta_thread_ns"] = 1e9 * td / static_cast<double>(f.delta_wakes);
  j["method_steps"] = f.method_steps;
  j["thread_wakes"] = f.thread_wakes;
  j["delta_wakes"] = f.delta_wakes;
  std::cout << j.dump(2) << "\n";
  return 0;
}

const transray::app::RegisterCommand reg{"bench-systemc", "host cost of SystemC events and thread switches (JSON)",
                                         &run_bench_systemc};
}  // namespace
