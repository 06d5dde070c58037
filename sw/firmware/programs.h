#pragma once
// The firmware programs (docs/machine.md): start_* spawn a program's processes on a
// runtime::Processor (native or T800 model).  Everything a program shares with the host
// is read-only set-up (SceneSetup) and the live statistics it writes (the platform reads
// them for the stats JSON and the image; the display program's frame buffer is the
// machine's own copy of the image).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "firmware/control.h"
#include "firmware/display_protocol.h"
#include "firmware/frame_store.h"
#include "firmware/lbu_pairing.h"
#include "firmware/setup.h"
#include "firmware/switch.h"
#include "firmware/switched_request.h"
#include "render/film.h"
#include "render/stats.h"
#include "runtime/runtime.h"

namespace transray::fw {

// The worker's LBU transfers (lbu.h).
struct LbuWorkerStats {
  std::uint64_t gives = 0, takes = 0;               // transfers as giver / as taker (pairings served)
  std::uint64_t rays_given = 0, eyes_given = 0;     // queued rays / unlaunched eye rays sent
  std::uint64_t rays_taken = 0, eyes_taken = 0;     // received
  std::uint64_t returned = 0;                       // picked but kept: the taker refused their sub-region
  std::uint64_t blocks_sent = 0, blocks_received = 0;  // sub-region databases
  std::uint64_t blocks_held = 0;                    // offered blocks the taker had already (or owns)
  std::uint64_t blocks_refused = 0, evictions = 0;  // taker memory full / borrowed blocks dropped
  std::uint64_t db_bytes_sent = 0, db_bytes_received = 0;
  std::uint64_t link_bytes_out = 0, link_bytes_in = 0;  // everything on the LBU link
  std::uint64_t borrowed_steps = 0;                 // kernel steps on borrowed sub-regions
  std::uint64_t cache_bytes_peak = 0;               // borrowed blocks held at once
};

struct WorkerStats {
  render::RayStats rays;               // this worker's share of the kernel's counters
  std::uint64_t rays_processed = 0;    // kernel steps: process() calls and eye launches
  std::uint64_t eye_launched = 0;
  std::uint64_t forwarded = 0;         // rays handed to another worker
  std::uint64_t frames_sent = 0, frames_received = 0;  // ray and report frames on the network
  std::uint64_t reports_sent = 0, reports_applied = 0;
  std::uint64_t spawned = 0, terminated = 0;  // conservation: rays launched / rays finished
  std::uint64_t max_queue = 0;         // work queue high-water mark (rays)
  std::uint64_t db_bytes = 0;
  std::uint64_t kernel_cycles_estimate = 0;
  std::uint64_t chunks = 0;            // farm: chunks rendered
  // Farm: the farm process's own CPU time spent on its control registers (polling for
  // a chunk, publishing the chunks done), statistics only.  The distributed worker does
  // that in its control process; here the process that traces does it too, and this is
  // not ray work (the machine's charged work leaves it out).
  std::uint64_t control_cpu_ps = 0;
  std::uint64_t owned_slots = 0, finished_slots = 0;
  // When this worker's last slot was complete (its processor's time; natively the
  // logical clock): the frame's work is done by the latest of these, before the
  // master's or the display's polls have seen it.
  std::uint64_t last_slot_ps = 0;
  // When its first kernel step began and its last one ended (its processor's time,
  // statistics only; meaningful once rays_processed > 0): the span in which this worker
  // had ray work (the stats' efficiency_breakdown).
  std::uint64_t first_step_ps = 0, last_step_ps = 0;
  // At those two instants, its processor's idle time (runtime::Processor::idle_ps) and
  // the stepping process's own CPU time (Context::cpu_time_ps): how much of the span it
  // waited with nothing to run, and how much it computed.
  std::uint64_t idle_at_first_step_ps = 0, idle_at_last_step_ps = 0;
  std::uint64_t cpu_at_first_step_ps = 0, cpu_at_last_step_ps = 0;
  std::uint64_t control_at_first_step_ps = 0, control_at_last_step_ps = 0;  // control_cpu_ps then
  // Called by the stepping process as a kernel step begins and once it is charged.
  void step_begins(runtime::Context& ctx) {
    if (rays_processed != 0) return;
    first_step_ps = ctx.now_ps();
    idle_at_first_step_ps = ctx.processor().idle_ps();
    cpu_at_first_step_ps = ctx.cpu_time_ps();
    control_at_first_step_ps = control_cpu_ps;
  }
  void step_ended(runtime::Context& ctx) {
    last_step_ps = ctx.now_ps();
    idle_at_last_step_ps = ctx.processor().idle_ps();
    cpu_at_last_step_ps = ctx.cpu_time_ps();
    control_at_last_step_ps = control_cpu_ps;
  }
  std::vector<SlotValue> finished;     // every slot this worker finished (host copy)
  std::vector<std::uint64_t> finished_ps;  // when each of them was complete (its processor's time)
  LbuWorkerStats lbu;
  // network = switched (ray_switch.h): transfers sent and received over connections
  // (with switched.both_ways a connection carries one each way, the return one possibly
  // empty), frames carried each way, how long a destination's first queued frame waited
  // for its connection to start (ps, worker's time; `waits` transfers had frames), and
  // the time spent sending (from the give command to the last frame out).
  struct Switched {
    std::uint64_t gives = 0, takes = 0, frames_out = 0, frames_in = 0;
    std::uint64_t bytes_out = 0;  // on the crossbar link: each transfer's header and its frames
    std::uint64_t waits = 0, wait_ps_total = 0, wait_ps_max = 0;
    std::uint64_t send_ps = 0;
  } switched;
  bool ended = false;
};

struct WorkerSpec {
  std::string name = "w";
  int id = 0;
  NodeAddress at;
  int routers = 2;
  // Network ports: routers > 0: the links to the worker's routers (Port::router_x /
  // router_y); routers == 0: the worker's own ring links (east/west/south/north), and
  // a local switch is run on the worker.
  std::vector<SwitchPort> net;
  runtime::Channel* display_in = nullptr;   // display switch link (may be null)
  runtime::Channel* display_out = nullptr;
  runtime::Channel* lbu_in = nullptr;       // LBU crossbar link (null: no load balancing)
  runtime::Channel* lbu_out = nullptr;
  // network = switched: no ray network (net is empty); every frame for another worker
  // goes over the crossbar link above when the master connects the two (ray_switch.h).
  bool switched = false;
  int workers = 1;                          // switched: frames are queued per destination
  SwitchedRequest switched_request = SwitchedRequest::oldest;  // which destination it asks for
  std::uint64_t lbu_cache_bytes = 0;        // borrowed blocks kept at most (0: as memory allows)
  ControlRegisters* control = nullptr;
  int eye_threshold = 4;
  double poll_seconds = 50e-6;
  int buffers_per_class = 4;
  std::uint32_t chunk_slots = 16;  // farm: slots per chunk (as the master's)
  DisplayReply display_reply = DisplayReply::pixels;  // as configured (reply_for decides)
};

template <class R>
void start_worker(runtime::Processor& proc, const WorkerSpec& spec, const SceneSetup<R>& setup,
                  WorkerStats* stats, SwitchStats* local_switch_stats = nullptr);

// Router transputer: the switch program with its ports (routing.h).
void start_router(runtime::Processor& proc, const SwitchSpec& spec, SwitchStats* stats);

struct MasterSpec {
  std::string name = "master";
  ControlBus* bus = nullptr;
  Strategy strategy = Strategy::distributed;
  double poll_seconds = 2e-3;
  // Farm: chunks of `chunk_slots` consecutive slots, handed out on demand.
  std::uint32_t slot_count = 0;
  std::uint32_t chunk_slots = 16;
  int chunks_ahead = 2;  // chunks a worker may hold before finishing one
  // Distributed: dynamic load balancing (lbu_master.h).  The LBU crossbar is programmed
  // with C004 commands on `lbu_config`; worker w's LBU link is crossbar port
  // `lbu_port[w]` and link `lbu_link` of the worker.  No config link: no balancing.
  runtime::Channel* lbu_config = nullptr;
  std::vector<int> lbu_port;
  int lbu_link = 2;
  double lbu_disparity = 4;
  std::uint32_t lbu_min_load = 8;
  std::uint32_t lbu_max_transfer_rays = 64;
  double lbu_settle_seconds = 2e-6;  // after a crossbar command, before using the path
  LbuPairing lbu_pairing = LbuPairing::extremes;
  accel::ProcessorGrid grid;         // the workers' grid, for LbuPairing::nearest
  // network = switched: the crossbar carries rays instead of balancing load: each sweep
  // connects workers that asked for a destination (ray_switch.h).  Needs lbu_config.
  // both_ways: the destination then sends back what it holds for the requester.
  bool switched = false;
  bool switched_both_ways = false;
};

struct MasterStats {
  std::uint64_t sweeps = 0;
  std::uint64_t chunks_assigned = 0;
  std::uint64_t lbu_pairings = 0;      // crossbar connections made
  std::uint64_t lbu_transfers = 0;     // give/take commands issued (pairs of commands)
  std::uint64_t lbu_disconnects = 0;
  std::uint64_t lbu_switch_commands = 0, lbu_switch_bytes = 0;  // on the crossbar's configuration link
  std::uint64_t lbu_max_pairs = 0;     // pairs connected at once, at most
  std::vector<std::uint64_t> lbu_pairings_of;  // per worker: pairings it was part of
  // Every pairing, at the master's time when it programmed the crossbar (a host-side
  // record, charged nothing; the --timeline SVG marks them).
  struct LbuPairing {
    std::uint64_t at_ps;
    int giver, taker;
  };
  std::vector<LbuPairing> lbu_log;
  // network = switched (ray_switch.h): connections made, requests that found their
  // sender or destination in another connection (they wait for a later sweep), and the
  // most connections at once; and every connection from its link-pair command to its
  // removal (or the frame's end), at the master's time: a host-side record, charged
  // nothing (the stats' held time, the --timeline's switched_connected column and map).
  std::uint64_t switched_connections = 0, switched_busy = 0, switched_max_connections = 0;
  struct SwitchedConnection {
    std::uint64_t from_ps, to_ps;
    int sender, dest;
  };
  std::vector<SwitchedConnection> switched_log;
  std::uint64_t switched_held_ps() const {  // the connections' held time, all added
    std::uint64_t t = 0;
    for (const auto& c : switched_log) t += c.to_ps - c.from_ps;
    return t;
  }
  std::uint64_t end_ps = 0;      // master's time when it saw the frame finished
  std::uint64_t finished_ps = 0;  // its time when it set `finished` (after the end commands)
  bool finished = false;
};

void start_master(runtime::Processor& proc, const MasterSpec& spec, MasterStats* stats);

// Display transputer: polls the workers over the display switch for finished slots and
// writes each pixel into the frame store as soon as it is known: as it arrives when the
// workers resolve their pixels (DisplayReply::pixels), or, with sums, once every slot of
// the pixel has arrived, resolved here (render::to_rgb8, the host's rule); it stops when
// every slot has arrived.  The switch is programmed with C004 link-pair commands
// ([1, a, b]) on `config_out`; worker w's display link is switch port `worker_port[w]`.
// Each data link (the seed: two of the display transputer's links are on the switch) has
// its own polling process, which visits the workers w with w % links == its index, so
// two links poll two workers at a time.
struct DisplayLink {
  runtime::Channel* out = nullptr;
  runtime::Channel* in = nullptr;
  int port = 0;  // its switch port
};

struct DisplaySpec {
  std::string name = "display";
  runtime::Channel* config_out = nullptr;
  std::vector<DisplayLink> data;
  std::vector<int> worker_port;
  render::FilmLayout layout;          // slots -> pixels
  FrameStore* frame_store = nullptr;  // where resolved pixels go (may be null: slots only)
  std::uint32_t max_per_poll = 256;  // slots a worker returns per request
  DisplayReply reply = DisplayReply::pixels;  // as configured (reply_for decides)
  double poll_seconds = 5e-3;        // pause after a sweep that brought nothing
};

struct DisplayStats {
  DisplayReply reply = DisplayReply::sums;  // the reply the frame used
  std::vector<render::FixedRgb> frame;  // slot sums as received, by slot (sums replies only)
  std::uint64_t slots_received = 0, polls = 0, sweeps = 0, bytes = 0;
  std::vector<std::uint64_t> received_ps;  // when each slot arrived, in arrival order (its own time)
  std::vector<std::uint64_t> polls_by_link;  // per data link
  std::uint64_t pixels_written = 0, frame_writes = 0;  // into the frame store: pixels, write calls
  std::uint64_t end_ps = 0;
  std::uint64_t finished_ps = 0;  // its time when it set `finished`
  bool finished = false;
};

void start_display(runtime::Processor& proc, const DisplaySpec& spec, DisplayStats* stats);

}  // namespace transray::fw
