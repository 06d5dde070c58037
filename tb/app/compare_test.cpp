// `transray compare`'s key-by-key difference of two stats documents (app/compare).
#define BOOST_TEST_MODULE app_compare
#include <boost/test/unit_test.hpp>

#include <nlohmann/json.hpp>

#include "compare/stats_diff.h"

using namespace transray::app::compare;
using nlohmann::json;

namespace {
std::vector<std::string> lines(const DiffResult& r) {
  std::vector<std::string> v;
  for (const auto& d : r.differences) v.push_back(describe(d));
  return v;
}
const json doc = json::parse(R"({
  "simulated_seconds": 0.25, "rays": {"eye": 64, "shadow": 10}, "host_seconds": 1.5,
  "build": {"commit": "abc"}, "workers": [{"busy_seconds": 0.1, "id": 0}, {"busy_seconds": 0.2, "id": 1}],
  "links": {"busiest": "link_0", "each": []}, "precision": "float"})");
}  // namespace

BOOST_AUTO_TEST_CASE(a_document_equals_itself_and_host_keys_are_left_out) {
  json other = doc;
  other["host_seconds"] = 2.5;
  other["build"]["commit"] = "def";
  const auto r = diff_stats(doc, other, {});
  BOOST_TEST(r.differences.empty());
  BOOST_TEST(r.left_out == 2u);
  BOOST_TEST(r.compared == 10u);  // 12 values (an empty array is one) less the two host keys
  DiffOptions host;
  host.host = true;
  BOOST_TEST((lines(diff_stats(doc, other, host)) ==
              std::vector<std::string>{"build.commit: abc -> def", "host_seconds: 1.5 -> 2.5 (+66.7 %)"}));
}

// In the documents' key order: nlohmann's, alphabetical, as the stats files are written.
BOOST_AUTO_TEST_CASE(each_changed_value_in_key_order) {
  json other = doc;
  other["workers"][1]["busy_seconds"] = 0.3;
  other["rays"]["shadow"] = 0;
  other["precision"] = "double";
  BOOST_TEST((lines(diff_stats(doc, other, {})) ==
              std::vector<std::string>{"precision: float -> double", "rays.shadow: 10 -> 0 (-100 %)",
                                       "workers.1.busy_seconds: 0.2 -> 0.3 (+50 %)"}));
  // From zero there is no relative change to give.
  BOOST_TEST((lines(diff_stats(other, doc, {}))[1] == "rays.shadow: 0 -> 10"));
}

BOOST_AUTO_TEST_CASE(ignored_globs_reach_into_arrays) {
  json other = doc;
  other["workers"][0]["busy_seconds"] = 9;
  other["workers"][1]["busy_seconds"] = 9;
  DiffOptions o;
  o.ignore = {"workers.*.busy_seconds"};
  const auto r = diff_stats(doc, other, o);
  BOOST_TEST(r.differences.empty());
  BOOST_TEST(r.left_out == 4u);  // the two host keys and the two ignored values
  o.ignore = {"workers.0.*"};
  BOOST_TEST((lines(diff_stats(doc, other, o)) == std::vector<std::string>{"workers.1.busy_seconds: 0.2 -> 9 (+4.4e+03 %)"}));
}

// --only: just the keys its globs match (the ray counters of a machine against native,
// say), and --ignore still applies within them.
BOOST_AUTO_TEST_CASE(only_the_keys_asked_for) {
  json other = doc;
  other["simulated_seconds"] = 1;
  other["rays"]["shadow"] = 11;
  other["precision"] = "double";
  DiffOptions o;
  o.only = {"rays.*", "precision"};
  const auto r = diff_stats(doc, other, o);
  BOOST_TEST((lines(r) == std::vector<std::string>{"precision: float -> double", "rays.shadow: 10 -> 11 (+10 %)"}));
  BOOST_TEST(r.compared == 3u);
  o.ignore = {"precision"};
  BOOST_TEST((lines(diff_stats(doc, other, o)) == std::vector<std::string>{"rays.shadow: 10 -> 11 (+10 %)"}));
}

BOOST_AUTO_TEST_CASE(a_tolerance_for_numbers) {
  json other = doc;
  other["simulated_seconds"] = 0.2501;
  DiffOptions o;
  BOOST_TEST(diff_stats(doc, other, o).differences.size() == 1u);
  o.tolerance = 1e-3;  // 0.0001 of 0.2501 is 4e-4
  BOOST_TEST(diff_stats(doc, other, o).differences.empty());
  o.tolerance = 1e-4;
  BOOST_TEST(diff_stats(doc, other, o).differences.size() == 1u);
  other["simulated_seconds"] = 0.25;  // an integer and a float that are equal are equal
  other["rays"]["eye"] = 64.0;
  BOOST_TEST(diff_stats(doc, other, {}).differences.empty());
}

BOOST_AUTO_TEST_CASE(keys_in_one_document_only) {
  json other = doc;
  other["rays"].erase("shadow");
  other["workers"][1]["control_seconds"] = 0;
  other["links"]["each"] = json::array({json{{"bytes", 5}}});
  // A's keys in its order, then those only B has in B's.
  const auto v = lines(diff_stats(doc, other, {}));
  BOOST_TEST((v == std::vector<std::string>{"links.each: only in A ([])", "rays.shadow: only in A (10)",
                                            "links.each.0.bytes: only in B (5)",
                                            "workers.1.control_seconds: only in B (0)"}));
  DiffOptions o;
  o.common = true;
  const auto r = diff_stats(doc, other, o);
  BOOST_TEST(r.differences.empty());
  BOOST_TEST(r.left_out == 2u + 4u);
}
