#pragma once
// The machine configuration: one parameter tree for the whole platform, read from a JSON
// architecture file (hw/configs/*.json) with hierarchical keys ("grid.rows", "link.rate")
// and overridden from the command line (--set key=value and the shorthands).  Nothing
// here includes SystemC: the builder (hw/platform/elaborate.h) turns a validated Config
// into modules, and the firmware reads the parts it needs.
//
// Every refusal is a ConfigError whose message names the file or field and why; the
// command line turns it into exit status 2 before anything is written.
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "firmware/display_protocol.h"
#include "firmware/lbu_pairing.h"
#include "firmware/switched_request.h"
#include "firmware/wiring.h"
#include "t800/t800_params.h"

namespace transray::hw::platform {

// The worker grid's rows and columns are rings (torus, the seed's machine) or open
// lines (mesh: the links that would wrap round are not cabled).
enum class Topology { torus, mesh };
enum class Strategy { distributed, farm };
enum class Subdivision { uniform, adaptive };
// Which worker a region unit goes to (accel/region_map.h): wrapped (the seed's figure 3),
// folded (mirrored at the grid's edges instead of wrapping) or blocked (neighbouring
// regions on the same worker, the seed's rejected option).
enum class Allocation { wrapped, folded, blocked };
// How rays and reports travel between workers: the router network beside the workers
// (the seed's machine), or a crossbar connection the master makes for each communication
// (the scheme the seed considered and rejected; sw/firmware/ray_switch.h).
enum class Network { routers, switched };
enum class LinkProtocol { os, ds };
enum class Fidelity { message, character, bit };

const char* to_string(Topology);
const char* to_string(Strategy);
const char* to_string(Subdivision);
const char* to_string(Allocation);
const char* to_string(Network);
const char* to_string(LinkProtocol);
const char* to_string(Fidelity);

struct GridConfig {
  int rows = 8;
  int cols = 8;
};

// One kind of link everywhere (worker-router, router-router, switch ports); the link
// models take these to pick protocol, rate and fidelity.
struct LinkConfig {
  LinkProtocol protocol = LinkProtocol::os;
  double rate = 20e6;               // bits per second on the wire
  Fidelity fidelity = Fidelity::message;
  double os_ack_delay_bits = 5.5;   // OS: ack leaves this long after the start bit
  double os_gap_bits = 4.0;         // OS: next byte this long after the ack arrives
  double cable_delay_seconds = 0;   // every link's wire propagation, each way (a backplane, cabinets apart)
  int ds_rx_buffer_fcts = 7;        // DS: receive buffer in flow-control tokens of 8 characters
};

struct T800Config {
  double clock_hz = 20e6;                          // T800-20
  std::uint64_t onchip_bytes = 4096;               // fast on-chip RAM (workspace)
  std::uint64_t reserved_onchip_bytes = 0x70;      // below MemStart, no workspace (docs/t800.md 1)
  std::uint64_t external_memory_bytes = 8u << 20;  // per transputer (Supernode: 8 MB DRAM)
  int wait_states = 1;                             // external memory: 3 + wait cycles a word
  bool rewind_preemption = true;                   // exact pre-emption by link events (docs/t800.md 5)
  bool sync_on_communication = false;              // catch up with SystemC before each communication (docs/t800.md 5)
  // The cycle prices (docs/t800.md 3 and 4).  Most are unconfirmed figures, so each is
  // a field a sweep can vary; the defaults are hw::t800::Params's.
  t800::OpPrices cycles_single = t800::Params{}.single_length;  // per op class, REAL32
  t800::OpPrices cycles_double = t800::Params{}.double_length;  // per op class, REAL64
  double fpu_overlap = t800::Params{}.fpu_overlap;  // share of integer-unit cycles hidden under the FPU's
  std::uint32_t switch_cycles = t800::Params{}.switch_cycles;
  std::uint32_t preempt_cycles = t800::Params{}.preempt_cycles;
  std::uint32_t resume_cycles = t800::Params{}.resume_cycles;
  std::uint32_t chan_cycles = t800::Params{}.chan_cycles;
  std::uint32_t copy_word_cycles = t800::Params{}.copy_word_cycles;  // 0: derived from the memory
  std::uint32_t link_cycles = t800::Params{}.link_cycles;
  std::uint32_t alt_cycles = t800::Params{}.alt_cycles;
  std::uint32_t alt_guard_cycles = t800::Params{}.alt_guard_cycles;
  std::uint32_t timer_cycles = t800::Params{}.timer_cycles;
  std::uint32_t timer_wait_cycles = t800::Params{}.timer_wait_cycles;
};

// The LBU switch (C004-like crossbar): one port per worker plus the master's.
struct CrossbarConfig {
  int ports = 72;
  double hop_delay_bits = 1.75;    // C004: 1.6-2 bit times a hop
  double config_seconds = 2e-6;    // settle time after a connect/disconnect command
};

struct CtrlbusConfig {
  double word_seconds = 1e-6;          // one register read or write on the bus
  double arbitration_seconds = 0.5e-6; // bus grant before a transfer
};

// Load-balancing unit (the master): polls worker loads over the control bus and, on a
// disparity, connects two workers through the crossbar to move database and rays
// (docs/machine.md "Dynamic load balancing"; firmware/lbu_master.h).
struct LbuConfig {
  bool enabled = true;
  double poll_seconds = 2e-3;   // between two load sweeps
  double disparity = 4.0;       // pair when heaviest > min_load and heaviest >= disparity x max(1, lightest)
  int min_load = 8;             // load (queued + unlaunched eye rays) a giver must exceed
  int max_transfer_rays = 64;   // rays moved in one balancing transfer
  std::uint64_t cache_bytes = 0;  // borrowed sub-regions a taker keeps; 0: as its memory allows
  fw::LbuPairing pairing = fw::LbuPairing::extremes;  // the least loaded partner, or the nearest
};

// network = switched (firmware/ray_switch.h): how workers ask for connections and how
// a connection is used.
struct SwitchedConfig {
  fw::SwitchedRequest request = fw::SwitchedRequest::oldest;  // oldest queue, or fullest
  bool both_ways = false;  // the destination sends back what it holds for the requester
};

struct DisplayConfig {
  bool enabled = true;          // false: no display transputer (the host collects the image)
  int switch_ports = 72;        // display switch: one free link of every worker + display's
  int links = 2;                // display transputer links on the display switch
  double poll_seconds = 5e-3;   // between two sweeps over the workers
  // What a worker answers a poll with: its resolved pixels (the seed's three colour bytes
  // a pixel, plus a 3-byte pixel number) or its slots' fixed-point sums (32 bytes a
  // slot).  SPD corner slots always go as sums (fw::reply_for).
  fw::DisplayReply reply = fw::DisplayReply::pixels;
  int max_per_poll = 256;       // slots the display asks a worker for in one request
};

struct FarmConfig {
  int chunk_pixels = 16;        // pixels handed out per work request
};

struct RouterConfig {
  int buffers_per_class = 4;    // ray-message buffers per input link and dateline class
};

// Regions over the grid's sub-regions (accel/region_map.h): uniform units of
// block^3 sub-regions, or adaptive merging of sparse neighbours (replicated regions),
// and how units are allocated to workers.
struct RegionsConfig {
  int block = 1;                       // sub-regions per unit along each axis
  int adaptive_max_primitives = 16;    // adaptive: merge while the union holds at most this
  Allocation allocation = Allocation::wrapped;
};

struct WorkerConfig {
  int eye_threshold = 4;        // launch more eye rays when fewer than this are queued
  bool owner_by_entry = true;   // eye-ray launcher = home of the eye ray's entry sub-region (else slot % workers)
  bool collect_by_slot = true;  // slot collector (film, credit, display) = slot % workers (else the launcher)
  int collect_window = 8;       // with collect_by_slot: collectors of entry-launched slots within this many workers square around the launcher (0: whole machine)
  double poll_seconds = 500e-6; // control-register poll (load, commands)
};

// Checks for the model itself, off by default (docs/machine.md "Order independence").
struct DebugConfig {
  // Non-zero: a seed for hw/sched's schedule perturbation, which changes the order SystemC
  // runs the processes of one instant in.  Every result must stay the same.
  int schedule_perturbation = 0;
};

struct Config {
  std::string name = "machine";
  std::string description;
  GridConfig grid;
  Topology topology = Topology::torus;
  int routers_per_worker = 2;
  Strategy strategy = Strategy::distributed;
  Subdivision subdivision = Subdivision::uniform;
  Network network = Network::routers;
  double quantum = 100e-6;      // TLM global quantum, seconds
  LinkConfig link;
  T800Config t800;
  CrossbarConfig crossbar;
  CtrlbusConfig ctrlbus;
  LbuConfig lbu;
  SwitchedConfig switched;
  DisplayConfig display;
  FarmConfig farm;
  RouterConfig router;
  RegionsConfig regions;
  WorkerConfig worker;
  DebugConfig debug;

  int workers() const { return grid.rows * grid.cols; }

  // Where each field was last set ("hw/configs/grid2x2.json", "--set", "--grid"); fields at
  // their defaults are absent.  Only for messages.
  std::map<std::string, std::string> set_by;
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- reading -------------------------------------------------------------------------

// Parses a JSON architecture file; every key must name a field (unknown keys, wrong types
// and malformed JSON are refused with the file name, and line/column for JSON syntax).
// Keys may be nested objects or dotted ("grid.rows": 8); fields not given keep defaults.
// A file may start from another: "extends": "supernode64.json" (relative to the file;
// for load_config_string, to the current folder) loads that one first and this one's
// fields over it, to any depth up to 16; a cycle or a missing file is refused.
Config load_config_file(const std::string& path);
Config load_config_string(const std::string& json_text, const std::string& origin);
// Every file a machine file reads: itself, then the file it extends, and so on (for
// whoever must notice a change to any of them: the sweep's --resume).
std::vector<std::string> config_files(const std::string& path);

// Sets one field from text (typed by the field: "8", "20e6", "10us", "true", "os").
// `origin` names where the setting came from ("--set", "--grid") for messages.
void set_field(Config& config, const std::string& key, const std::string& value,
               const std::string& origin = "--set");

// Every field's key, in declaration order (docs, --help, tests).
std::vector<std::string> field_keys();

// The effective configuration as a nested JSON object (stats output, logs).
nlohmann::json to_json(const Config& config);

// ---- command-line overrides ----------------------------------------------------------

// The machine options of `transray render`, in command-line order: each is a --set or a
// shorthand (--grid RxC, --strategy, --routers N, --link os|ds, --link-rate, --fidelity).
struct Override {
  std::string option;  // "--set", "--grid", ...
  std::string value;   // as typed
};

// Applies overrides in order (later ones win); shorthands expand to their fields.
void apply_overrides(Config& config, const std::vector<Override>& overrides);

// Loads `arch_path`, applies the overrides, validates: the one call the CLI makes.
Config load_machine(const std::string& arch_path, const std::vector<Override>& overrides);

// The option names apply_overrides understands, each taking one value.
const std::vector<std::string>& override_options();

// ---- validation ----------------------------------------------------------------------

// What is wired to each link of one node's transputers: the firmware's table
// (firmware/wiring.h, docs/machine.md "Node wiring").
using LinkUse = fw::Port;
inline const char* to_string(LinkUse u) { return fw::port_name(u); }

struct TransputerLinks {
  std::string role;               // "worker", "row router", "column router", "router"
  std::vector<LinkUse> links;     // link 0, 1, ... in order
};

// The switches a worker has a link to on this machine: the LBU crossbar (distributed
// strategy, lbu.enabled, 2+ workers) and the display switch (display.enabled).
fw::Attachments attachments(const Config& config);

// Link allocation of one grid node (all nodes are alike; on a mesh the edge nodes leave
// the links that would wrap round uncabled, fw::cabled).  Ring directions
// collapse on short rings: a ring of 1 needs no link, a ring of 2 one link (both
// neighbours are the same transputer), a ring of 3 or more two links; a switch the
// machine does not have takes none (attachments).
std::vector<TransputerLinks> node_wiring(const Config& config);

// Refuses what cannot be built: zero grid, a transputer needing more than four links,
// non-positive rates and clocks, too few switch ports, bad quantum, ...
void validate(const Config& config);

// Refuses a machine whose workers cannot hold their databases: `db_bytes[w]` is worker
// w's restricted database (plus whatever the firmware keeps beside it).
void check_databases_fit(const Config& config, const std::vector<std::uint64_t>& db_bytes);

// Parses "RxC" (e.g. "8x8"); nullopt when malformed.
std::optional<std::pair<int, int>> parse_grid(const std::string& text);

}  // namespace transray::hw::platform
