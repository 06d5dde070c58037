// Schedule perturbation (hw/sched): off, it leaves SystemC's order of same-instant
// processes alone; on, it changes that order.  (Without the second, a perturbed run of the
// whole machine that agrees with the plain one would prove nothing:
// tb/platform/schedule_perturbation_test.sh.)
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <boost/test/unit_test.hpp>

#include <string>
#include <vector>

#include <systemc>

#include "sched/schedule_perturbation.h"

using namespace transray::hw;

namespace {

constexpr int kProcesses = 8;
constexpr int kRounds = 40;

using Orders = std::vector<std::string>;

// One phase: kProcesses threads wake every 10 ns, all at the same instants, and note
// themselves when they run (the order of each round).  Even ones wait through
// sched::wait, odd ones on their own event notified through sched::notify.  Each also
// notifies a side event a round, as the models do, so the heap holds more than the
// wake-ups.  SystemC's order changes from round to round with the heap's history, but a
// phase that starts from an empty heap and makes the same calls repeats it exactly.
Orders phase(std::uint64_t seed) {
  sched::set_perturbation_seed(seed);
  Orders rounds(kRounds);
  static sc_core::sc_event side[kProcesses], own[kProcesses];
  sc_core::sc_event done;
  int running = kProcesses;
  for (int p = 0; p < kProcesses; ++p)
    sc_core::sc_spawn(
        [p, &rounds, &running, &done] {
          const sc_core::sc_time step(10, sc_core::SC_NS);
          for (auto& round : rounds) {
            side[p].notify(sc_core::sc_time(5 + p, sc_core::SC_NS));
            if (p % 2 == 0) {
              sched::wait(step);
            } else {
              sched::notify(own[p], step);
              sc_core::wait(own[p]);
            }
            round += static_cast<char>('a' + p);
          }
          if (--running == 0) done.notify();
        },
        ("p" + std::to_string(p)).c_str());
  sc_core::wait(done);
  sc_core::wait(sc_core::sc_time(1, sc_core::SC_US));  // every side notice and dummy has fired
  return rounds;
}

}  // namespace

BOOST_AUTO_TEST_CASE(perturbation_changes_only_the_order) {
  std::vector<Orders> got;
  std::vector<std::uint64_t> counts;
  sc_core::sc_spawn([&] {
    for (std::uint64_t seed : {0u, 0u, 12345u, 0u}) {
      got.push_back(phase(seed));
      counts.push_back(sched::shuffled_wakeups() + sched::dummy_notifications());
    }
  });
  sc_core::sc_start();
  BOOST_REQUIRE_EQUAL(got.size(), 4u);
  for (const Orders& g : got)
    for (const std::string& o : g) BOOST_TEST(o.size() == static_cast<std::size_t>(kProcesses));
  // Off: the same program, the same order, and no dummy notified.
  BOOST_TEST(counts[0] == 0u);
  BOOST_TEST(counts[1] == 0u);
  BOOST_TEST((got[1] == got[0]));
  BOOST_TEST((got[3] == got[0]));
  // On: the same program in another order.
  BOOST_TEST(counts[2] > 0u);
  int differ = 0;
  for (int r = 0; r < kRounds; ++r) differ += got[2][r] != got[0][r];
  BOOST_TEST_MESSAGE(differ << " of " << kRounds << " rounds ran in another order");
  BOOST_TEST(differ >= kRounds / 4);
}
