#include "compare/stats_diff.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "stats_keys.h"

namespace transray::app::compare {

namespace {

using Leaves = std::vector<std::pair<std::string, const nlohmann::json*>>;

void flatten(const nlohmann::json& j, const std::string& key, Leaves& out) {
  auto child = [&key](const std::string& k) { return key.empty() ? k : key + "." + k; };
  if (j.is_object() && !j.empty()) {
    for (auto it = j.begin(); it != j.end(); ++it) flatten(it.value(), child(it.key()), out);
  } else if (j.is_array() && !j.empty()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], child(std::to_string(i)), out);
  } else {
    out.push_back({key, &j});  // a value, or an empty object or array
  }
}

std::string text(const nlohmann::json& j) {
  if (j.is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", j.get<double>());
    return buf;
  }
  if (j.is_string()) return j.get<std::string>();
  return j.dump();
}

}  // namespace

DiffResult diff_stats(const nlohmann::json& a, const nlohmann::json& b, const DiffOptions& o) {
  Leaves la, lb;
  flatten(a, "", la);
  flatten(b, "", lb);
  std::map<std::string, const nlohmann::json*> in_b(lb.begin(), lb.end());
  auto kept = [&o](const std::string& key) {
    const auto matches = [&key](const std::string& g) { return fnmatch(g.c_str(), key.c_str(), 0) == 0; };
    if (!o.host && host_measured(key)) return false;
    if (!o.only.empty() && std::none_of(o.only.begin(), o.only.end(), matches)) return false;
    return std::none_of(o.ignore.begin(), o.ignore.end(), matches);
  };
  DiffResult r;
  auto consider = [&](const std::string& key, const nlohmann::json* x, const nlohmann::json* y) {
    if (!kept(key) || (o.common && !(x && y))) {
      ++r.left_out;
      return;
    }
    ++r.compared;
    if (x && y) {
      if (x->is_number() && y->is_number()) {
        const double u = x->get<double>(), v = y->get<double>();
        const bool same = *x == *y || std::fabs(v - u) <= o.tolerance * std::max(std::fabs(u), std::fabs(v));
        if (!same) r.differences.push_back({key, true, true, text(*x), text(*y), u != 0, u != 0 ? (v - u) / std::fabs(u) : 0});
      } else if (*x != *y) {
        r.differences.push_back({key, true, true, text(*x), text(*y), false, 0});
      }
      return;
    }
    r.differences.push_back({key, x != nullptr, y != nullptr, x ? text(*x) : "", y ? text(*y) : "", false, 0});
  };
  for (const auto& [key, x] : la) {
    const auto it = in_b.find(key);
    consider(key, x, it == in_b.end() ? nullptr : it->second);
    if (it != in_b.end()) in_b.erase(it);
  }
  for (const auto& [key, y] : lb)  // what only B has, in B's order
    if (in_b.count(key)) consider(key, nullptr, y);
  return r;
}

std::string describe(const Difference& d) {
  if (!d.in_b) return d.key + ": only in A (" + d.a + ")";
  if (!d.in_a) return d.key + ": only in B (" + d.b + ")";
  std::string s = d.key + ": " + d.a + " -> " + d.b;
  if (d.relative) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " (%+.3g %%)", 100 * d.change);
    s += buf;
  }
  return s;
}

}  // namespace transray::app::compare
