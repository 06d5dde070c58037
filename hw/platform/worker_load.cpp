#include "platform/worker_load.h"

#include <cstdio>

namespace transray::hw::platform {

WorkerLoad worker_load(const MachineReport& r) {
  WorkerLoad l;
  const std::size_t n = r.run.workers.size();
  if (n == 0) return l;
  std::uint64_t busy_sum = 0, rays_sum = 0;
  for (std::size_t w = 0; w < n; ++w) {
    const std::uint64_t busy = r.worker_trace_ps[w], rays = r.run.workers[w].rays_processed;
    if (busy > l.busy_max_ps) {
      l.busy_max_ps = busy;
      l.busiest_worker = w;
    }
    if (rays > l.rays_max) l.rays_max = rays;
    busy_sum += busy;
    rays_sum += rays;
  }
  l.busy_mean_ps = static_cast<double>(busy_sum) / static_cast<double>(n);
  l.rays_mean = static_cast<double>(rays_sum) / static_cast<double>(n);
  return l;
}

std::string worker_load_text(const WorkerLoad& l) {
  char b[160];
  std::snprintf(b, sizeof b, "busiest worker: w%zu, %.2fx the mean ray work (%.4f s against %.4f s)", l.busiest_worker,
                l.busy_max_over_mean(), static_cast<double>(l.busy_max_ps) * 1e-12, l.busy_mean_ps * 1e-12);
  return b;
}

}  // namespace transray::hw::platform
