#pragma once
// The balance of the workers' ray work over a frame (the stats' worker_load, the render
// summary's third line): the busiest worker's busy time (its stepping process's CPU
// time, the stats' workers[].busy_seconds) against the mean, and the same for the rays
// each processed.  1 is perfect balance; the frame cannot end before the busiest
// worker's work is done.
#include <cstddef>
#include <cstdint>
#include <string>

#include "platform/machine.h"

namespace transray::hw::platform {

struct WorkerLoad {
  std::uint64_t busy_max_ps = 0;
  double busy_mean_ps = 0;
  std::size_t busiest_worker = 0;  // the first with busy_max_ps
  std::uint64_t rays_max = 0;
  double rays_mean = 0;
  double busy_max_over_mean() const { return busy_mean_ps > 0 ? static_cast<double>(busy_max_ps) / busy_mean_ps : 0.0; }
};

WorkerLoad worker_load(const MachineReport& r);

// "busiest worker: w7, 2.77x the mean ray work (0.5420 s against 0.1952 s)".
std::string worker_load_text(const WorkerLoad& l);

}  // namespace transray::hw::platform
