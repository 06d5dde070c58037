#pragma once
// Where the workers' time went: workers x simulated time, [0, simulated] on each worker,
// in five shares that add up to 1 (the stats' efficiency_breakdown, the render summary):
//   before_first_step   start-up, until the worker's first kernel step began;
//   computing           its stepping process (compute, or farm) within its span of steps,
//                       but for the farm process's own polls of its control registers:
//                       parallel_efficiency but for that process's cycles outside the
//                       span;
//   other_processes     within the span, its CPU running anything else (the mux, link
//                       input and output, LBU transfers, display replies, switches, the
//                       farm's polls);
//   idle_between_steps  within the span, its CPU idle (waiting for rays);
//   after_last_step     after its last step ended (out of work while others went on,
//                       and the frame's end being seen).
// A worker that never stepped waited all along (before_first_step).  From the firmware's
// record of each worker's span (fw::WorkerStats first/last_step_ps and the processor's
// idle and the stepping process's CPU time at both ends).
#include <string>

#include "platform/machine.h"

namespace transray::hw::platform {

struct EfficiencyBreakdown {
  double before_first_step = 0, computing = 0, other_processes = 0, idle_between_steps = 0, after_last_step = 0;
};

EfficiencyBreakdown efficiency_breakdown(const MachineReport& r);

// "workers' time: before first step 0.0 %, computing 65.9 %, ..." (the render summary's
// second line, the utilisation SVG's subtitle).
std::string breakdown_text(const EfficiencyBreakdown& b);

}  // namespace transray::hw::platform
