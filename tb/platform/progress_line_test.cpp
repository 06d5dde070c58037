#define BOOST_TEST_MODULE platform_progress_line
#include <boost/test/unit_test.hpp>

#include "platform/progress_line.h"

using transray::hw::platform::clock_text;
using transray::hw::platform::progress_line;

BOOST_AUTO_TEST_CASE(clock_text_minutes_and_hours) {
  BOOST_TEST(clock_text(0) == "0:00");
  BOOST_TEST(clock_text(42.9) == "0:42");
  BOOST_TEST(clock_text(490) == "8:10");
  BOOST_TEST(clock_text(3599.5) == "59:59");
  BOOST_TEST(clock_text(3600) == "1:00:00");
  BOOST_TEST(clock_text(37 * 3600 + 5 * 60 + 7) == "37:05:07");
  BOOST_TEST(clock_text(-3) == "0:00");
}

// A tenth of the pixels in 10 s of host time: 90 s left at that rate; the bar a tenth full.
BOOST_AUTO_TEST_CASE(time_left_at_the_rate_so_far) {
  const std::string l = progress_line(100, 1000, 0.012345, 10.0);
  BOOST_TEST(l == "[###                           ]    12.345 ms simulated, 100/1000 pixels, host 0:10, about 1:30 left");
}

// No estimate before a hundredth of the pixels or two seconds of host time, none at the end.
BOOST_AUTO_TEST_CASE(no_estimate_too_early_or_at_the_end) {
  BOOST_TEST(progress_line(9, 1000, 0.001, 100.0).find("left") == std::string::npos);
  BOOST_TEST(progress_line(10, 1000, 0.001, 100.0).find("about 2:45:00 left") != std::string::npos);
  BOOST_TEST(progress_line(500, 1000, 0.001, 1.9).find("left") == std::string::npos);
  BOOST_TEST(progress_line(0, 1000, 0.0, 5.0).find("left") == std::string::npos);
  const std::string done = progress_line(1000, 1000, 0.5, 61.0);
  BOOST_TEST(done == "[##############################]   500.000 ms simulated, 1000/1000 pixels, host 1:01");
}
