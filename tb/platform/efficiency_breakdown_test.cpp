// efficiency_breakdown on made-up reports: each share from the firmware's record of the
// workers' spans, exactly (the end-to-end checks in render_machine_cli_test.sh see only
// that the shares add up).
#include <boost/test/unit_test.hpp>

#include "platform/efficiency_breakdown.h"

using transray::hw::platform::efficiency_breakdown;
using transray::hw::platform::MachineReport;

namespace {
// A worker that stepped from `first` to `last` (ps), its stepping process computing
// `cpu` of that span and its processor idle `idle` of it.
transray::fw::WorkerStats stepped(std::uint64_t first, std::uint64_t last, std::uint64_t cpu, std::uint64_t idle) {
  transray::fw::WorkerStats w;
  w.rays_processed = 3;
  w.first_step_ps = first;
  w.last_step_ps = last;
  w.cpu_at_first_step_ps = 7;  // what it had run before its first step
  w.cpu_at_last_step_ps = 7 + cpu;
  w.idle_at_first_step_ps = 5;  // idle before its first step
  w.idle_at_last_step_ps = 5 + idle;
  return w;
}
}  // namespace

// Two workers over a 100 ps frame: one steps 10..90 (50 computing, 20 idle, so 10 other),
// one never steps (all of its frame is before a first step).
BOOST_AUTO_TEST_CASE(shares_from_the_spans) {
  MachineReport r;
  r.simulated_ps = 100;
  r.run.workers = {stepped(10, 90, 50, 20), transray::fw::WorkerStats{}};
  const auto b = efficiency_breakdown(r);
  BOOST_TEST(b.before_first_step == (10 + 100) / 200.0);
  BOOST_TEST(b.computing == 50 / 200.0);
  BOOST_TEST(b.idle_between_steps == 20 / 200.0);
  BOOST_TEST(b.other_processes == 10 / 200.0);
  BOOST_TEST(b.after_last_step == 10 / 200.0);
}

// Times past the frame's end are cut at it, and a span's computing and idle never exceed
// the span (a process's cycles around its steps): the shares still add up to 1.
BOOST_AUTO_TEST_CASE(clamped_to_the_frame_and_the_span) {
  MachineReport r;
  r.simulated_ps = 100;
  r.run.workers = {stepped(20, 130, 70, 30)};  // span 20..100 once cut: 80 ps
  const auto b = efficiency_breakdown(r);
  BOOST_TEST(b.before_first_step == 0.2);
  BOOST_TEST(b.computing == 0.7);
  BOOST_TEST(b.idle_between_steps == 0.1);  // what is left of the span after computing
  BOOST_TEST(b.other_processes == 0.0);
  BOOST_TEST(b.after_last_step == 0.0);
}

// A farm worker's stepping process also polls its control registers: what it polled
// within its span is other work, not computing (before the span it was outside anyway).
BOOST_AUTO_TEST_CASE(control_polls_are_not_computing) {
  MachineReport r;
  r.simulated_ps = 100;
  transray::fw::WorkerStats w = stepped(10, 90, 50, 20);
  w.control_at_first_step_ps = 4;       // polled before its first chunk
  w.control_at_last_step_ps = 4 + 15;   // and 15 ps between chunks
  r.run.workers = {w};
  const auto b = efficiency_breakdown(r);
  BOOST_TEST(b.computing == 0.35);
  BOOST_TEST(b.idle_between_steps == 0.2);
  BOOST_TEST(b.other_processes == 0.25);
  BOOST_TEST(b.before_first_step + b.after_last_step == 0.2);
}

// No frame time or no workers: all shares 0, no division by zero.
BOOST_AUTO_TEST_CASE(empty_report) {
  MachineReport r;
  const auto b = efficiency_breakdown(r);
  BOOST_TEST(b.before_first_step + b.computing + b.other_processes + b.idle_between_steps + b.after_last_step == 0.0);
}
