#pragma once
// `transray render SCENE --arch CONFIG [overrides]`: the simulated machine behind the
// render command.  app/render_command.cpp adds these options next to the renderer's and
// hands over when --arch is given (and --native is not).
#include <string>
#include <vector>

#include "platform/config.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace CLI {
class App;
}

namespace transray::hw::platform {

struct MachineOptions {
  std::string arch;                 // --arch FILE
  std::vector<Override> overrides;  // --set and the shorthands, in command-line order
  std::string vcd_file, trace_patterns;
  std::string progress = "auto";    // --progress auto|on|off
  double time_limit = 3600;         // --time-limit SECONDS of simulated time
  double stall_limit = 10;          // --stall-limit SECONDS of simulated time without progress
  std::string timeline_csv, timeline_svg;  // --timeline FILE.csv, --timeline-svg FILE.svg
  std::string timeline_links;              // --timeline-links FILE.csv
  std::string network_svg;                 // --network-svg FILE.svg
  double timeline_step = 0;                // --timeline-step SECONDS (bin width); 0: not given, 1 ms
};

void add_machine_options(CLI::App& app, MachineOptions& m);
// Just the overrides (--set and the shorthands), in command-line order: `transray machine`.
void add_override_options(CLI::App& app, std::vector<Override>& overrides);
// The first option given on the command line that only the simulated machine uses
// (machine_options.h), or "" if none: a native render
// refuses them rather than ignore them (a sweep over --grid without --arch would
// otherwise table the same native frame at every point).
std::string machine_only_option(const CLI::App& app, const MachineOptions& m);

// Loads and validates the machine (refusals: message on stderr, return 2), renders,
// writes the PNG and the stats (1 if they cannot be written), prints a summary line.
int render_on_machine(const scene::Scene& scene, const render::RenderSettings& settings, const MachineOptions& m);

}  // namespace transray::hw::platform
