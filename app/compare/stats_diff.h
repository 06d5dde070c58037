#pragma once
// `transray compare`: two statistics documents (render --stats) key by key.  Every leaf
// value gets a dotted key, array elements their index ("workers.3.busy_seconds",
// "links.each.17.utilisation_a_to_b"), so one glob names a column of an array
// ("workers.*.busy_seconds").  The differences come in A's key order (nlohmann's:
// alphabetical, as the stats files are written), then the keys only B has, in B's.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace transray::app::compare {

struct DiffOptions {
  std::vector<std::string> only;    // if any: compare just the keys these globs match
  std::vector<std::string> ignore;  // globs of dotted keys left out (fnmatch: * matches dots too)
  bool host = false;                // also compare the host-measured keys (app::host_measured)
  double tolerance = 0;             // numbers within this relative difference are equal
  bool common = false;              // leave out the keys only one document has
};

struct Difference {
  std::string key;
  bool in_a = true, in_b = true;  // false: the key is only in the other document
  std::string a, b;               // the values as text
  bool relative = false;          // both are numbers and a != 0: `change` is (b - a) / |a|
  double change = 0;
};

struct DiffResult {
  std::size_t compared = 0;      // keys compared (in either document, not left out)
  std::size_t left_out = 0;      // keys left out: host-measured, not --only, ignored, or (common) in one only
  std::vector<Difference> differences;
};

DiffResult diff_stats(const nlohmann::json& a, const nlohmann::json& b, const DiffOptions& options);

// "key: A -> B (+1.23 %)", "key: only in A (V)", "key: only in B (V)".
std::string describe(const Difference& d);

}  // namespace transray::app::compare
