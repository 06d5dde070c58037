#pragma once
// The render options only the simulated machine takes, each with one value.  A native
// render refuses them (render_machine.cpp, machine_only_option) rather than ignore them;
// a sweep's native reference run drops them (app/sweep/plan.cpp, with --arch and
// --progress).  One list, so a new machine option cannot be missed by either.
namespace transray::hw::platform {

inline constexpr const char* machine_only_options[] = {
    "--set",        "--grid",       "--strategy", "--routers",  "--link",         "--link-rate",
    "--fidelity",   "--vcd",        "--trace",    "--time-limit", "--stall-limit", "--timeline",
    "--timeline-svg", "--timeline-step", "--timeline-links", "--network-svg"};

}  // namespace transray::hw::platform
