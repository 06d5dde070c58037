#include "platform/efficiency_breakdown.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>

namespace transray::hw::platform {

EfficiencyBreakdown efficiency_breakdown(const MachineReport& r) {
  const std::uint64_t T = r.simulated_ps;
  std::uint64_t before = 0, computing = 0, other = 0, idle = 0, after = 0;
  const auto since = [](std::uint64_t at_last, std::uint64_t at_first) { return at_last - std::min(at_last, at_first); };
  for (const fw::WorkerStats& ws : r.run.workers) {
    const bool stepped = ws.rays_processed > 0;
    const std::uint64_t first = stepped ? std::min(ws.first_step_ps, T) : T;
    const std::uint64_t last = stepped ? std::min(std::max(ws.last_step_ps, first), T) : T;
    before += first;
    after += T - last;
    if (!stepped) continue;
    const std::uint64_t span = last - first;
    // The stepping process's CPU in the span, but for its control-register polls (the
    // farm's), which are other work.
    const std::uint64_t c = std::min(span, since(since(ws.cpu_at_last_step_ps, ws.cpu_at_first_step_ps),
                                                 since(ws.control_at_last_step_ps, ws.control_at_first_step_ps)));
    const std::uint64_t i = std::min(span - c, since(ws.idle_at_last_step_ps, ws.idle_at_first_step_ps));
    computing += c;
    idle += i;
    other += span - c - i;
  }
  EfficiencyBreakdown b;
  const double whole = static_cast<double>(T) * static_cast<double>(r.run.workers.size());
  if (whole <= 0) return b;
  b.before_first_step = static_cast<double>(before) / whole;
  b.computing = static_cast<double>(computing) / whole;
  b.other_processes = static_cast<double>(other) / whole;
  b.idle_between_steps = static_cast<double>(idle) / whole;
  b.after_last_step = static_cast<double>(after) / whole;
  return b;
}

std::string breakdown_text(const EfficiencyBreakdown& b) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "workers' time: before first step %.1f %%, computing %.1f %%, other processes %.1f %%, "
                "idle between steps %.1f %%, after last step %.1f %%",
                100 * b.before_first_step, 100 * b.computing, 100 * b.other_processes, 100 * b.idle_between_steps,
                100 * b.after_last_step);
  return buf;
}

}  // namespace transray::hw::platform
