#pragma once
// Loads the firmware onto a machine's processors (native or T800 model): one worker
// program per node, the router program on each router transputer, the master, and the
// display if there is one.  The caller has made the processors and wired their links
// by wiring.h (node_ports / grid_links); this spawns the processes.
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/control.h"
#include "firmware/programs.h"
#include "firmware/setup.h"
#include "firmware/wiring.h"
#include "render/film.h"
#include "runtime/native_machine.h"

namespace transray::fw {

struct MachineParams {
  int rows = 1, cols = 1, routers = 2;
  bool torus = true;  // rows and columns closed into rings; false: a mesh
  // The switches each worker has a link to (wiring.h): set by whoever wires the machine.
  // run_native decides its own: the LBU crossbar if native_lbu, no display.
  Attachments attach;
  int buffers_per_class = 4;
  int eye_threshold = 4;
  double worker_poll_seconds = 50e-6;
  double master_poll_seconds = 2e-3;
  std::uint32_t chunk_slots = 16;
  int chunks_ahead = 2;
  double display_poll_seconds = 5e-3;
  DisplayReply display_reply = DisplayReply::pixels;  // what workers answer a display poll with
  std::uint32_t display_max_per_poll = 256;            // slots asked for in one request
  // LBU (used when the deployment has an LBU crossbar: Deployment::lbu_config_link).
  double lbu_disparity = 4;
  std::uint32_t lbu_min_load = 8;
  std::uint32_t lbu_max_transfer_rays = 64;
  std::uint64_t lbu_cache_bytes = 0;  // borrowed blocks a taker keeps (0: bounded by memory only)
  double lbu_settle_seconds = 2e-6;  // the master waits this after a crossbar command
  LbuPairing lbu_pairing = LbuPairing::extremes;
  // network = switched (attach.rays_by_switch; ray_switch.h): the workers' request policy,
  // and whether a connection carries frames back as well.
  SwitchedRequest switched_request = SwitchedRequest::oldest;
  bool switched_both_ways = false;
  bool native_lbu = false;           // run_native: build the runtime-level LBU crossbar
  // run_native stops at this logical time (a frame that never ends while its processes
  // still poll), with the master not finished; frames take well under a second natively.
  double native_time_limit_seconds = 100;
  std::uint64_t external_bytes = 8u << 20;  // native runs: each processor's memory
};

struct Deployment {
  std::vector<std::vector<runtime::Processor*>> node;  // [node][transputer], node_ports order
  runtime::Processor* master = nullptr;
  ControlBus* bus = nullptr;
  std::vector<ControlRegisters*> registers;            // per worker
  // Display (optional): its processor, its config / data link indices, its switch port
  // and every worker's switch port.
  runtime::Processor* display = nullptr;
  int display_config_link = -1;
  std::vector<int> display_data_links, display_ports;  // per data link: the display's link, its switch port
  std::vector<int> worker_display_port;
  FrameStore* frame_store = nullptr;  // the display's frame buffer (may be null)
  // LBU crossbar (optional): the master's link to its configuration input and every
  // worker's crossbar port; the workers' LBU link is wiring.h's Port::lbu_switch.
  int lbu_config_link = -1;
  std::vector<int> worker_lbu_port;
};

struct MachineRun {
  std::vector<WorkerStats> workers;
  std::vector<std::vector<SwitchStats>> switches;  // [node][router]; routers == 0: [node][0] local
  MasterStats master;
  DisplayStats display;
};

template <class R>
void deploy(const SceneSetup<R>& setup, const MachineParams& p, Deployment& d, MachineRun& run);

// Film from the workers' finished slots (host side; the display has its own copy).
render::Film collect_film(const render::FilmLayout& layout, const MachineRun& run);
render::RayStats total_rays(const MachineRun& run);

// The firmware on the native runtime (no SystemC): the reference run of the machine's
// algorithm, and what the firmware tests use.  No display; the film comes from the
// workers.  With p.native_lbu (distributed, 2+ workers) the LBU crossbar is a
// runtime-level C004: a process on an extra "lbu_xbar" processor reads the master's C004
// commands on its link 0 and connects / disconnects the workers' LBU links
// (NativeMachine::connect / disconnect), so the LBU runs natively too.
struct NativeRunOutput {
  MachineRun run;
  render::Film film{render::FilmLayout{}};
  runtime::NativeRunResult result;
};
template <class R>
NativeRunOutput run_native(const SceneSetup<R>& setup, const MachineParams& p);

extern template void deploy(const SceneSetup<float>&, const MachineParams&, Deployment&, MachineRun&);
extern template void deploy(const SceneSetup<double>&, const MachineParams&, Deployment&, MachineRun&);
extern template NativeRunOutput run_native(const SceneSetup<float>&, const MachineParams&);
extern template NativeRunOutput run_native(const SceneSetup<double>&, const MachineParams&);

}  // namespace transray::fw
