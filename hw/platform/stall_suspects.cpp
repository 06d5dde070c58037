#include "platform/stall_suspects.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <utility>

namespace transray::hw::platform {

std::vector<std::string> busy_high_processes(const std::vector<t800::ProcessTime>& then, std::uint64_t then_ps,
                                             const std::vector<t800::ProcessTime>& now, std::uint64_t now_ps) {
  std::vector<std::pair<double, std::string>> found;
  if (now_ps <= then_ps) return {};
  std::map<std::string, std::vector<std::uint64_t>> before;
  for (const t800::ProcessTime& p : then) before[p.name].push_back(p.busy_ps);
  std::map<std::string, std::size_t> seen;
  for (const t800::ProcessTime& p : now) {
    const std::size_t k = seen[p.name]++;
    const auto b = before.find(p.name);
    const std::uint64_t busy_then = b != before.end() && k < b->second.size() ? b->second[k] : 0;
    if (p.finished || p.priority != runtime::Priority::high || p.busy_ps < busy_then) continue;
    const double share = static_cast<double>(p.busy_ps - busy_then) / static_cast<double>(now_ps - then_ps);
    if (share >= 0.5) found.emplace_back(share, p.name);
  }
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> r;
  for (const auto& [share, name] : found) {
    char pct[32];
    std::snprintf(pct, sizeof pct, " (%.0f %%)", 100 * std::min(share, 1.0));  // a CPU runs ahead a little
    r.push_back(name + pct);
  }
  return r;
}

}  // namespace transray::hw::platform
