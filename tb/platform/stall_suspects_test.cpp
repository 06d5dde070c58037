#define BOOST_TEST_MODULE platform_stall_suspects
#include <boost/test/unit_test.hpp>

#include "platform/stall_suspects.h"

using transray::hw::platform::busy_high_processes;
using transray::hw::t800::ProcessTime;
using transray::runtime::Priority;

namespace {
constexpr std::uint64_t ms = 1'000'000'000;  // ps
}

// Over a window of 10 ms: a high process busy 10 ms (100 %) and one busy 6 ms are named,
// busiest first; one busy 4 ms, a low one busy all along and a finished one are not.
BOOST_AUTO_TEST_CASE(names_the_busy_high_processes_busiest_first) {
  const std::vector<ProcessTime> then = {{"w0.control", Priority::high, 5 * ms, false},
                                         {"w0.mux", Priority::high, 1 * ms, false},
                                         {"w0.kernel", Priority::low, 0, false},
                                         {"w1.control", Priority::high, 2 * ms, false},
                                         {"w1.done", Priority::high, 0, false}};
  const std::vector<ProcessTime> now = {{"w0.control", Priority::high, 11 * ms, false},
                                        {"w0.mux", Priority::high, 5 * ms, false},
                                        {"w0.kernel", Priority::low, 10 * ms, false},
                                        {"w1.control", Priority::high, 12 * ms, false},
                                        {"w1.done", Priority::high, 10 * ms, true}};
  const auto r = busy_high_processes(then, 20 * ms, now, 30 * ms);
  BOOST_REQUIRE_EQUAL(r.size(), 2u);
  BOOST_TEST(r[0] == "w1.control (100 %)");
  BOOST_TEST(r[1] == "w0.control (60 %)");
}

// A process spawned during the window (here on the first worker, so every later entry
// moves one place) is not compared with its neighbour's old time: matched by name, the
// poller is still named and the newcomer counts from 0.
BOOST_AUTO_TEST_CASE(processes_spawned_since_are_matched_by_name) {
  const std::vector<ProcessTime> then = {{"w0.control", Priority::high, 1 * ms, false},
                                         {"w1.control", Priority::high, 40 * ms, false}};
  const std::vector<ProcessTime> now = {{"w0.control", Priority::high, 1 * ms, false},
                                        {"w0.lbu", Priority::high, 1 * ms, false},
                                        {"w1.control", Priority::high, 50 * ms, false}};
  const auto r = busy_high_processes(then, 0, now, 10 * ms);
  BOOST_REQUIRE_EQUAL(r.size(), 1u);
  BOOST_TEST(r[0] == "w1.control (100 %)");
}

// Two processes of one name (a name reused after one finished): the k-th with the k-th.
BOOST_AUTO_TEST_CASE(repeated_names_pair_in_order) {
  const std::vector<ProcessTime> then = {{"w0.give", Priority::high, 3 * ms, true},
                                         {"w0.give", Priority::high, 0, false}};
  const std::vector<ProcessTime> now = {{"w0.give", Priority::high, 3 * ms, true},
                                        {"w0.give", Priority::high, 8 * ms, false}};
  const auto r = busy_high_processes(then, 0, now, 10 * ms);
  BOOST_REQUIRE_EQUAL(r.size(), 1u);
  BOOST_TEST(r[0] == "w0.give (80 %)");
  BOOST_TEST(busy_high_processes(then, 10 * ms, now, 10 * ms).empty());  // no window
}
