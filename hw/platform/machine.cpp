#include "platform/machine.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ctrlbus/bus_master.h"
#include "ctrlbus/control_bus.h"
#include "ctrlbus/register_payload.h"
#include "ctrlbus/worker_target.h"
#include "display/display_switch.h"
#include "display/frame_buffer.h"
#include "firmware/wiring.h"
#include "link/link_if.h"
#include "switch/crossbar.h"
#include "switch/fabric.h"
#include "platform/frame_store_port.h"
#include "platform/host_memory.h"
#include "render/database_shape.h"
#include "render/kernel_ops.h"
#include "render/native_renderer.h"
#include "sched/schedule_perturbation.h"
#include "t800/t800.h"
#include "trace/trace.h"

namespace transray::hw::platform {

namespace {

using clock_type = std::chrono::steady_clock;

// Worker side of the control bus: its register target, accessed from the worker's CPU.
class HwRegisters : public fw::ControlRegisters {
 public:
  explicit HwRegisters(ctrlbus::worker_target* t) : t_(t) {}
  void publish_load(runtime::Context& ctx, std::uint32_t v) override {
    ctx.charge_cycles(4);  // a store to the register
    ctx.synchronise();
    t_->publish_load(v);
  }
  bool take_command(runtime::Context& ctx, std::uint32_t& word) override {
    ctx.charge_cycles(4);
    ctx.synchronise();
    ctrlbus::command c;
    if (!t_->try_take_command(c)) return false;
    word = c.encode();
    return true;
  }

 private:
  ctrlbus::worker_target* t_;
};

// Master side: one transaction per access on the control bus.  The master is the bus's
// only initiator, so a transaction takes arbitration + one word, charged to the master
// CPU (which waits for it); the register access itself goes through the target's TLM
// socket (response status checked).
class HwBus : public fw::ControlBus {
 public:
  HwBus(std::vector<ctrlbus::worker_target*> t, std::uint64_t cycles) : t_(std::move(t)), cycles_(cycles) {}
  int workers() const override { return static_cast<int>(t_.size()); }
  std::uint32_t read_load(runtime::Context& ctx, int w) override {
    ctx.charge_cycles(cycles_);
    ctx.synchronise();
    ++transactions;
    return access(w, tlm::TLM_READ_COMMAND, ctrlbus::reg_load, 0);
  }
  void write_command(runtime::Context& ctx, int w, std::uint32_t word) override {
    ctx.charge_cycles(cycles_);
    ctx.synchronise();
    ++transactions;
    access(w, tlm::TLM_WRITE_COMMAND, ctrlbus::reg_command, word);
  }
  std::uint64_t transactions = 0;

 private:
  std::uint32_t access(int w, tlm::tlm_command cmd, std::uint32_t reg, std::uint32_t value) {
    // One payload for every access (the master's accesses are sequential): constructing
    // one allocates its extension array, and a 16x16 frame makes some 190 000 accesses.
    tlm::tlm_generic_payload& gp = gp_;
    ctrlbus::set_register_access(gp, cmd, reg, value);
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    t_[static_cast<std::size_t>(w)]->in.get_base_export()->b_transport(gp, delay);
    if (gp.get_response_status() != tlm::TLM_OK_RESPONSE)
      throw runtime::RuntimeError("control bus: worker " + std::to_string(w) + " refused " +
                                  gp.get_response_string());
    return value;
  }
  std::vector<ctrlbus::worker_target*> t_;
  std::uint64_t cycles_;
  tlm::tlm_generic_payload gp_;
};

link::link_params link_params_of(const Config& c) {
  link::link_params p;
  p.proto = c.link.protocol == LinkProtocol::ds ? link::protocol::ds : link::protocol::os;
  p.level = c.link.fidelity == Fidelity::bit ? link::fidelity::bit
            : c.link.fidelity == Fidelity::character ? link::fidelity::character
                                                     : link::fidelity::message;
  p.rate_bps = static_cast<std::uint64_t>(std::llround(c.link.rate));
  p.os_ack_delay_bits = c.link.os_ack_delay_bits;
  p.os_gap_bits = c.link.os_gap_bits;
  p.hop_delay_bits = c.crossbar.hop_delay_bits;
  return p;
}

t800::Params t800_params_of(const Config& c) {
  t800::Params p;
  p.clock_mhz = static_cast<std::uint32_t>(std::llround(c.t800.clock_hz / 1e6));
  p.cycle_ps = static_cast<std::uint64_t>(std::llround(1e12 / c.t800.clock_hz));
  p.quantum_ps = static_cast<std::uint64_t>(std::llround(c.quantum * 1e12));
  if (p.quantum_ps == 0) p.quantum_ps = 1;
  p.wait_states = static_cast<std::uint32_t>(c.t800.wait_states);
  p.on_chip_bytes = c.t800.onchip_bytes;
  p.reserved_on_chip_bytes = c.t800.reserved_onchip_bytes;
  p.rewind_preemption = c.t800.rewind_preemption;
  p.sync_on_communication = c.t800.sync_on_communication;
  p.external_bytes = c.t800.external_memory_bytes;
  return p;
}

struct Built {
  std::vector<std::vector<t800::T800*>> node;
  t800::T800* master = nullptr;
  t800::T800* display = nullptr;
  std::vector<std::unique_ptr<link::link_if>> links;
  std::vector<std::string> link_names;
  std::vector<ctrlbus::worker_target*> targets;
  display::display_switch* dswitch = nullptr;
  xbar::crossbar* lbu_xbar = nullptr;  // the LBU switch, programmed by the master
  xbar::fabric* lbu_fabric = nullptr;
  display::frame_buffer* fb = nullptr;
};

template <class R>
MachineReport run_typed(const Config& config, const scene::Scene& scene, const render::RenderSettings& settings,
                        const RunOptions& options) {
  const auto t0 = clock_type::now();
  MachineReport rep;
  const fw::Strategy strategy = config.strategy == Strategy::farm ? fw::Strategy::farm : fw::Strategy::distributed;
  fw::SetupOptions so;
  so.regions.mode = config.subdivision == Subdivision::adaptive ? accel::RegionMode::adaptive : accel::RegionMode::uniform;
  so.regions.block = {config.regions.block, config.regions.block, config.regions.block};
  so.regions.adaptive_max_primitives = static_cast<std::uint32_t>(config.regions.adaptive_max_primitives);
  so.owner_by_entry = config.worker.owner_by_entry;
  so.collect_by_slot = config.worker.collect_by_slot;
  so.collect_window = config.worker.collect_window;
  // The set-up (kept alive until the process ends: the firmware holds pointers into it).
  auto* setup = new fw::SceneSetup<R>(fw::make_setup<R>(scene, settings, strategy, config.grid.rows,
                                                        config.grid.cols, so));
  check_databases_fit(config, setup->db_bytes);
  rep.database = render::database_shape(*setup->full);

  // ---- elaboration (modules live until the process ends) ----
  Built b;
  const int rows = config.grid.rows, cols = config.grid.cols, nodes = rows * cols;
  const t800::Params tp = t800_params_of(config);
  const link::link_params lp = link_params_of(config);
  // Which switches the workers have links to: the same rule for the wiring below, the
  // switches built and the firmware loaded (fw::deploy reads mp.attach).
  const fw::Attachments attach = attachments(config);
  const auto ports = fw::node_ports(rows, cols, config.routers_per_worker, attach);
  b.node.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    for (std::size_t t = 0; t < ports.size(); ++t) {
      const std::string nm = "n" + std::to_string(n / cols) + "_" + std::to_string(n % cols) +
                             (t == 0 ? "_w" : ports[t].role == fw::Role::column_router ? "_ry" : "_rx");
      b.node[static_cast<std::size_t>(n)].push_back(new t800::T800(nm.c_str(), tp));
    }
  for (const fw::GridLink& g : fw::grid_links(rows, cols, config.routers_per_worker, attach)) {
    const std::string nm = "link_" + std::to_string(g.node_a) + "_" + std::to_string(g.t_a) + "_" +
                           std::to_string(g.link_a) + "_" + std::to_string(g.node_b) + "_" +
                           std::to_string(g.t_b) + "_" + std::to_string(g.link_b);
    b.links.push_back(link::make_link(nm, lp));
    b.link_names.push_back(nm);
    b.node[static_cast<std::size_t>(g.node_a)][static_cast<std::size_t>(g.t_a)]->bind_link(g.link_a, b.links.back()->end(0));
    b.node[static_cast<std::size_t>(g.node_b)][static_cast<std::size_t>(g.t_b)]->bind_link(g.link_b, b.links.back()->end(1));
  }
  b.master = new t800::T800("master", tp);
  // The control bus with its master-side initiator and a target on every worker.  The
  // master firmware's accesses are charged at the bus's transfer time and reach the
  // targets through their sockets (HwBus; docs/machine.md "Control bus"): the master is
  // the only initiator, so the bus's arbitration never acts and its transactions are
  // not used; it binds the targets.  Hence no bus waveforms (they would stay flat).
  ctrlbus::bus_params cbp;
  cbp.waveforms = false;
  auto* cbus = new ctrlbus::control_bus("ctrlbus", cbp);
  auto* cmaster = new ctrlbus::bus_master("ctrlbus_master");
  cmaster->out.bind(cbus->in);
  for (int w = 0; w < nodes; ++w) {
    b.targets.push_back(new ctrlbus::worker_target(("ctl" + std::to_string(w)).c_str(), static_cast<std::uint32_t>(w)));
    cbus->out.bind(b.targets.back()->in);
  }
  const std::uint64_t bus_cycles = static_cast<std::uint64_t>(
      std::ceil((config.ctrlbus.arbitration_seconds + config.ctrlbus.word_seconds) * 1e12 / static_cast<double>(t800::cycle_ps(tp))));
  auto* bus = new HwBus(b.targets, bus_cycles);
  std::vector<HwRegisters*> regs;
  for (auto* t : b.targets) regs.push_back(new HwRegisters(t));

  fw::Deployment d;
  const bool with_display = attach.display_switch;
  if (with_display) {
    display::display_switch_params dp;
    dp.display_links = config.display.links;
    dp.xbar.ports = std::min(config.display.switch_ports, xbar::max_ports);  // validated: workers + links <= 255
    dp.link = lp;
    dp.xbar.hop_delay_bits = config.crossbar.hop_delay_bits;
    // The switch's configuration link is an OS-link (C004: 10 or 20 Mbit/s).
    if (lp.proto == link::protocol::os) dp.xbar.config_link = lp;
    b.dswitch = new display::display_switch("display_switch", nodes, dp);
    b.display = new t800::T800("display", tp);
    for (int k = 0; k < config.display.links; ++k) b.display->bind_link(k, b.dswitch->display_end(k));
    b.display->bind_link(2, b.dswitch->crossbar().config_end());
    const int dl = fw::link_of(ports[0], fw::Port::display_switch);
    for (int w = 0; w < nodes; ++w) b.node[static_cast<std::size_t>(w)][0]->bind_link(dl, b.dswitch->worker_end(w));
    d.display = &b.display->processor();
    d.display_config_link = 2;
    for (int k = 0; k < config.display.links; ++k) {  // display link k is on switch port k
      d.display_data_links.push_back(k);
      d.display_ports.push_back(k);
    }
    for (int w = 0; w < nodes; ++w) d.worker_display_port.push_back(display::display_switch::worker_port(config.display.links, w));
    // The display's frame store: hw/display's frame buffer behind a TLM write port.
    b.fb = new display::frame_buffer("display_frame", setup->layout.width, setup->layout.height);
    auto* port = new frame_store_port("display_frame_port");
    port->out.bind(b.fb->in);
    d.frame_store = port;
  }
  // The LBU crossbar: worker w's LBU link (wiring.h) on port w, the master's link 0 on
  // the configuration input; the master joins pairs of workers through it.
  if (attach.lbu_switch) {
    xbar::crossbar_params xp;
    xp.ports = std::min(config.crossbar.ports, xbar::max_ports);  // validated: workers <= 255
    xp.hop_delay_bits = config.crossbar.hop_delay_bits;
    xp.settle = sc_core::sc_time(config.crossbar.config_seconds, sc_core::SC_SEC);
    if (lp.proto == link::protocol::os) xp.config_link = lp;  // C004: an OS-link
    b.lbu_xbar = new xbar::crossbar("lbu_xbar", xp);
    xbar::fabric_params fp;
    fp.link = lp;
    fp.pool = {static_cast<unsigned>(nodes / 2)};  // disjoint pairs: at most nodes / 2 paths
    b.lbu_fabric = new xbar::fabric("lbu_fabric", {b.lbu_xbar}, fp);
    const int ll = fw::link_of(ports[0], fw::Port::lbu_switch);
    for (int w = 0; w < nodes; ++w) {
      b.node[static_cast<std::size_t>(w)][0]->bind_link(
          ll, b.lbu_fabric->attach(*b.lbu_xbar, w, "w" + std::to_string(w) + ".lbu"));
      d.worker_lbu_port.push_back(w);
    }
    b.master->bind_link(0, b.lbu_xbar->config_end());
    d.lbu_config_link = 0;
  }
  d.node.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    for (auto* t : b.node[static_cast<std::size_t>(n)]) d.node[static_cast<std::size_t>(n)].push_back(&t->processor());
  d.master = &b.master->processor();
  d.bus = bus;
  for (auto* r : regs) d.registers.push_back(r);
  fw::MachineParams mp;
  mp.rows = rows;
  mp.cols = cols;
  mp.routers = config.routers_per_worker;
  mp.attach = attach;
  mp.buffers_per_class = config.router.buffers_per_class;
  mp.eye_threshold = config.worker.eye_threshold;
  mp.worker_poll_seconds = config.worker.poll_seconds;
  mp.master_poll_seconds = strategy == fw::Strategy::farm ? config.worker.poll_seconds * 4 : config.lbu.poll_seconds;
  mp.chunk_slots = static_cast<std::uint32_t>(config.farm.chunk_pixels);
  mp.display_poll_seconds = config.display.poll_seconds;
  mp.lbu_disparity = config.lbu.disparity;
  mp.lbu_min_load = static_cast<std::uint32_t>(config.lbu.min_load);
  mp.lbu_max_transfer_rays = static_cast<std::uint32_t>(config.lbu.max_transfer_rays);
  mp.lbu_cache_bytes = config.lbu.cache_bytes;
  mp.lbu_settle_seconds = config.crossbar.config_seconds;
  fw::deploy(*setup, mp, d, rep.run);

  // ---- run ----
  trace::trace_service& ts = trace::trace_service::instance();
  if (!options.vcd_file.empty()) {
    ts.open(options.vcd_file, options.trace_patterns.empty() ? "*" : options.trace_patterns);
    // Said before the run, which may take minutes: a pattern that names nothing on this
    // machine (misspelt, or a bit-level wire at message fidelity) traces nothing.
    const std::vector<std::string> names = ts.registered_names();
    for (const std::string& p : ts.unmatched_patterns())
      std::cerr << "warning: --trace pattern '" << p << "' matches none of this machine's " << names.size()
                << " traceable signals" << (names.empty() ? "" : " (e.g. '" + names.front() + "')") << "\n";
  }
  const auto t1 = clock_type::now();
  rep.setup_seconds = std::chrono::duration<double>(t1 - t0).count();
  rep.host_pss_after_setup_bytes = proportional_set_bytes();
  const std::uint32_t slots = setup->layout.slot_count();
  // --time-limit / --stall-limit beyond simulated time's 64-bit picosecond range (1.8e7
  // s) mean "no limit": held inside it (converting more is undefined).
  constexpr double max_limit_seconds = 1.8e7;
  bool done = false;
  sc_core::sc_spawn(
      [&]() {
        const sc_core::sc_time step(100, sc_core::SC_US);
        auto last = clock_type::now();
        // The frame's work so far: it only grows while the frame moves (every kernel
        // step, network frame at a worker or router, report, finished slot, LBU byte; not
        // the display's or the control bus's polls, which go on in a deadlock).  Firmware
        // counters only: asking a link model for its statistics would cost a catch-up.
        auto work_done = [&rep] {
          std::uint64_t n = 0;
          for (const auto& w : rep.run.workers)
            n += w.rays_processed + w.frames_received + w.reports_applied + w.finished_slots + w.chunks +
                 w.lbu.link_bytes_in;
          for (const auto& node : rep.run.switches)
            for (const fw::SwitchStats& s : node) n += s.frames_routed + s.credit_frames;
          return n;
        };
        std::uint64_t tick = 0;
        std::uint64_t work_seen = work_done();
        std::uint64_t moved_ps = 0;
        const std::uint64_t stall_ps = static_cast<std::uint64_t>(std::min(options.stall_limit_seconds, max_limit_seconds) * 1e12);
        for (;;) {
          sc_core::wait(step);
          // A flag is set at or before its CPU's time `finished_ps` (a CPU runs ahead of
          // SystemC time), possibly in the very phase of a tick, before or after this
          // check: taking it only once that time is past makes the stop (and every
          // statistic counted up to it) independent of that order.
          const std::uint64_t now = static_cast<std::uint64_t>(sc_core::sc_time_stamp().value());
          const bool ok = rep.run.master.finished && rep.run.master.finished_ps < now &&
                          (!with_display || (rep.run.display.finished && rep.run.display.finished_ps < now));
          if (options.progress && (ok || clock_type::now() - last > std::chrono::milliseconds(200))) {
            last = clock_type::now();
            std::uint64_t fin = 0;
            for (const auto& w : rep.run.workers) fin += w.finished_slots;
            const int width = 30;
            const int filled = slots ? static_cast<int>(width * fin / slots) : width;
            std::fprintf(stderr, "\r[%s%s] %9.3f ms simulated, %llu/%u pixels", std::string(filled, '#').c_str(),
                         std::string(width - filled, ' ').c_str(), sc_core::sc_time_stamp().to_seconds() * 1e3,
                         static_cast<unsigned long long>(fin), slots);
            std::fflush(stderr);
          }
          if (ok) {
            done = true;
            sc_core::sc_stop();
            return;
          }
          if (++tick % 10 != 0) continue;  // looked at every millisecond
          // Once every slot is finished nothing moves until the master's and the
          // display's polls see it: that tail is not a stall, however long they take.
          std::uint64_t finished = 0;
          for (const auto& w : rep.run.workers) finished += w.finished_slots;
          if (const std::uint64_t w = work_done(); w != work_seen || finished >= slots) {
            work_seen = w;
            moved_ps = now;
          } else if (now - moved_ps >= stall_ps) {
            rep.stalled = true;
            rep.stalled_since_ps = moved_ps;
            sc_core::sc_stop();
            return;
          }
        }
      },
      "monitor");
  // sc_stop's "simulation stopped by user" note would land on stdout.
  sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  sched::set_perturbation_seed(static_cast<std::uint64_t>(config.debug.schedule_perturbation));
  sc_core::sc_start(sc_core::sc_time(std::min(options.time_limit_seconds, max_limit_seconds), sc_core::SC_SEC));
  if (options.progress) std::fprintf(stderr, "\n");
  ts.close();
  rep.host_seconds = std::chrono::duration<double>(clock_type::now() - t0).count();
  rep.host_peak_rss_bytes = peak_resident_bytes();
  rep.stopped_ps = static_cast<std::uint64_t>(sc_core::sc_time_stamp().value());
  rep.schedule_shuffled = sched::shuffled_wakeups();
  rep.schedule_dummies = sched::dummy_notifications();
  rep.simulated_ps = done ? std::max(rep.run.master.end_ps, with_display ? rep.run.display.end_ps : 0)
                          : rep.stopped_ps;
  for (auto& nd : b.node)
    for (auto* t : nd) t->rethrow_failure();
  b.master->rethrow_failure();
  if (b.display) b.display->rethrow_failure();
  rep.finished = done;
  for (const fw::WorkerStats& ws : rep.run.workers) rep.last_pixel_ps = std::max(rep.last_pixel_ps, ws.last_slot_ps);
  if (!done) {
    for (auto& nd : b.node)
      for (auto* t : nd)
        for (auto& u : t->unfinished()) rep.unfinished.push_back(u);
    for (auto& u : b.master->unfinished()) rep.unfinished.push_back(u);
  }

  // ---- report ----
  rep.worker_film = fw::collect_film(setup->layout, rep.run);
  if (with_display) {
    rep.film = render::Film(setup->layout);
    for (std::uint32_t s = 0; s < slots && s < rep.run.display.frame.size(); ++s) rep.film.add(s, rep.run.display.frame[s]);
  } else {
    rep.film = rep.worker_film;
  }
  rep.rays = fw::total_rays(rep.run);
  render::finalise(rep.rays);  // intersection_tests and the op counts, as the native driver
  for (int n = 0; n < nodes; ++n) {
    auto& nd = b.node[static_cast<std::size_t>(n)];
    rep.worker_cpu.push_back(nd[0]->stats());
    rep.worker_on_chip.push_back(nd[0]->processor().memory(runtime::Memory::on_chip));
    rep.worker_external.push_back(nd[0]->processor().memory(runtime::Memory::external));
    std::uint64_t trace_ps = 0, route_ps = 0;
    for (const auto& pt : nd[0]->process_times()) {
      const bool tracing = pt.name.size() >= 8 && (pt.name.find(".compute") != std::string::npos ||
                                                   pt.name.find(".farm") != std::string::npos);
      (tracing ? trace_ps : route_ps) += pt.busy_ps;
    }
    for (std::size_t t = 1; t < nd.size(); ++t) {
      rep.router_cpu.push_back(nd[t]->stats());
      route_ps += rep.router_cpu.back().busy_ps;
    }
    rep.worker_trace_ps.push_back(trace_ps);
    rep.worker_route_ps.push_back(route_ps);
  }
  for (std::size_t i = 0; i < b.links.size(); ++i) {
    LinkReport lr;
    lr.name = b.link_names[i];
    for (unsigned dir = 0; dir < 2; ++dir) {
      const link::direction_stats st = b.links[i]->stats(dir);
      lr.bytes[dir] = st.bytes;
      lr.busy_ps[dir] = st.busy_ps;
    }
    rep.links.push_back(lr);
  }
  if (b.dswitch) rep.display_switch_commands = b.dswitch->crossbar().stats().commands;
  if (b.display) {
    rep.display_cpu = b.display->stats();
    rep.display_data_links = config.display.links;
  }
  if (b.lbu_xbar) {
    rep.lbu_switch_commands = b.lbu_xbar->stats().commands;
    rep.lbu_switch_refused = b.lbu_xbar->stats().refused;
    rep.lbu_paths = b.lbu_fabric->stats().paths_established;
  }
  if (b.fb) {
    rep.frame_rgb = b.fb->rgb();
    rep.frame_unwritten = b.fb->unwritten();
  }
  return rep;
}

}  // namespace

MachineReport run_machine(const Config& config, const scene::Scene& scene, const render::RenderSettings& settings,
                          const RunOptions& options) {
  if (settings.precision == render::Precision::double_) return run_typed<double>(config, scene, settings, options);
  return run_typed<float>(config, scene, settings, options);
}

namespace {
nlohmann::json lbu_json(const fw::LbuWorkerStats& l, std::uint64_t pairings) {
  return {{"pairings", pairings},
          {"gives", l.gives},
          {"takes", l.takes},
          {"rays_given", l.rays_given},
          {"eye_rays_given", l.eyes_given},
          {"rays_taken", l.rays_taken},
          {"eye_rays_taken", l.eyes_taken},
          {"returned", l.returned},
          {"blocks_sent", l.blocks_sent},
          {"blocks_received", l.blocks_received},
          {"blocks_held", l.blocks_held},
          {"blocks_refused", l.blocks_refused},
          {"evictions", l.evictions},
          {"db_bytes_sent", l.db_bytes_sent},
          {"db_bytes_received", l.db_bytes_received},
          {"link_bytes_out", l.link_bytes_out},
          {"link_bytes_in", l.link_bytes_in},
          {"borrowed_steps", l.borrowed_steps},
          {"cache_bytes_peak", l.cache_bytes_peak}};
}
}  // namespace

nlohmann::json machine_stats_json(const Config& config, const render::RenderSettings& settings,
                                  const MachineReport& r, const nlohmann::json& native_keys) {
  using nlohmann::json;
  (void)settings;
  json j = native_keys;
  const double sim = static_cast<double>(r.simulated_ps) * 1e-12;
  j["machine"] = to_json(config);
  j["build"]["systemc"] = sc_core::sc_release();
  j["simulated_seconds"] = sim;
  j["last_pixel_seconds"] = static_cast<double>(r.last_pixel_ps) * 1e-12;
  j["stopped_seconds"] = static_cast<double>(r.stopped_ps) * 1e-12;
  j["host_seconds"] = r.host_seconds;
  j["setup_seconds"] = r.setup_seconds;
  j["host_memory"] = {{"pss_after_setup_bytes", r.host_pss_after_setup_bytes},
                      {"peak_rss_bytes", r.host_peak_rss_bytes}};
  if (config.debug.schedule_perturbation != 0)
    j["schedule_perturbation"] = {{"seed", config.debug.schedule_perturbation},
                                  {"shuffled_wakeups", r.schedule_shuffled},
                                  {"dummy_notifications", r.schedule_dummies}};
  // A T800's scheduler activity: how often it switched process, a high process pre-empted
  // a low one, a low one's timeslice ended with another waiting; time at each priority.
  const auto scheduler_json = [](const runtime::ProcessorStats& c) {
    return json{{"context_switches", c.context_switches},
                {"preemptions", c.preemptions},
                {"timeslices", c.timeslices},
                {"high_seconds", static_cast<double>(c.high_ps) * 1e-12},
                {"low_seconds", static_cast<double>(c.low_ps) * 1e-12}};
  };
  json workers = json::array();
  double charged = 0;
  std::uint64_t spawned = 0, terminated = 0, frames = 0, forwarded = 0, reports = 0;
  std::uint64_t lbu_rays = 0, lbu_db = 0, lbu_link = 0;
  for (std::size_t w = 0; w < r.run.workers.size(); ++w) {
    const fw::WorkerStats& ws = r.run.workers[w];
    const runtime::ProcessorStats& cpu = r.worker_cpu[w];
    const double busy = static_cast<double>(r.worker_trace_ps[w]) * 1e-12;
    charged += busy;
    workers.push_back({{"id", w},
                       {"busy_seconds", busy},
                       {"route_seconds", static_cast<double>(r.worker_route_ps[w]) * 1e-12},
                       {"idle_seconds", static_cast<double>(cpu.idle_ps) * 1e-12},
                       {"rays_processed", ws.rays_processed},
                       {"eye_rays", ws.eye_launched},
                       {"forwarded", ws.forwarded},
                       {"frames_sent", ws.frames_sent},
                       {"frames_received", ws.frames_received},
                       {"reports_sent", ws.reports_sent},
                       {"max_queue", ws.max_queue},
                       {"owned_slots", ws.owned_slots},
                       {"chunks", ws.chunks},
                       {"db_bytes", ws.db_bytes},
                       {"memory_peak_bytes", r.worker_external[w].peak},
                       {"onchip_peak_bytes", r.worker_on_chip[w].peak},
                       {"external_workspaces", cpu.external_workspaces},
                       {"scheduler", scheduler_json(cpu)},
                       {"lbu", lbu_json(ws.lbu, w < r.run.master.lbu_pairings_of.size() ? r.run.master.lbu_pairings_of[w] : 0)}});
    lbu_rays += ws.lbu.rays_given + ws.lbu.eyes_given;
    lbu_db += ws.lbu.db_bytes_sent;
    lbu_link += ws.lbu.link_bytes_out;
    spawned += ws.spawned;
    terminated += ws.terminated;
    frames += ws.frames_sent;
    forwarded += ws.forwarded;
    reports += ws.reports_sent;
  }
  j["workers"] = workers;
  const int nw = static_cast<int>(r.run.workers.size());
  j["parallel_efficiency"] = (sim > 0 && nw > 0) ? charged / (nw * sim) : 0.0;
  j["charged_work_seconds"] = charged;
  std::uint64_t link_bytes = 0;
  double busiest = 0;
  std::string busiest_name;
  json each = json::array();  // every network link, for finding hot spots
  for (const LinkReport& l : r.links) {
    link_bytes += l.bytes[0] + l.bytes[1];
    double u[2];
    for (int d = 0; d < 2; ++d) {
      u[d] = sim > 0 ? static_cast<double>(l.busy_ps[d]) * 1e-12 / sim : 0;
      if (u[d] > busiest) busiest = u[d], busiest_name = l.name + (d ? ".b_to_a" : ".a_to_b");
    }
    each.push_back({{"name", l.name},
                    {"bytes_a_to_b", l.bytes[0]},
                    {"bytes_b_to_a", l.bytes[1]},
                    {"utilisation_a_to_b", u[0]},
                    {"utilisation_b_to_a", u[1]}});
  }
  // Every router (routers_per_worker > 0: its own T800; 0: the switch the worker runs).
  json routers = json::array();
  std::size_t router_cpu = 0;
  for (std::size_t n = 0; n < r.run.switches.size(); ++n)
    for (std::size_t k = 0; k < r.run.switches[n].size(); ++k) {
      const fw::SwitchStats& s = r.run.switches[n][k];
      json e = {{"node", n}, {"router", k}, {"frames_routed", s.frames_routed},
                {"credit_frames", s.credit_frames}, {"max_queued", s.max_queued}};
      if (config.routers_per_worker > 0 && router_cpu < r.router_cpu.size()) {
        const runtime::ProcessorStats& c = r.router_cpu[router_cpu++];
        e["busy_seconds"] = static_cast<double>(c.busy_ps) * 1e-12;
        e["scheduler"] = scheduler_json(c);
      }
      routers.push_back(std::move(e));
    }
  j["routers"] = routers;
  // The display transputer's data links (through the display switch): what the pixels
  // and, in the farm, every result cross; `links` above is the network only.
  json display_links = json::array();
  for (int k = 0; k < r.display_data_links; ++k)
    display_links.push_back({{"link", k},
                             {"bytes_in", r.display_cpu.link_bytes_in[k]},
                             {"bytes_out", r.display_cpu.link_bytes_out[k]},
                             {"in_engaged_fraction", sim > 0 ? static_cast<double>(r.display_cpu.link_busy_in_ps[k]) * 1e-12 / sim : 0.0}});
  j["links"] = {{"count", r.links.size()},
                {"bytes", link_bytes},
                {"busiest", busiest_name},
                {"busiest_utilisation", busiest},
                {"each", each},
                {"display", display_links}};
  // Hops: frames the routers passed on and their credit frames, and the messages the
  // workers and routers sent on their links (a frame is a header and a body message).
  std::uint64_t routed = 0, credit = 0, link_messages = 0;
  for (const auto& node : r.run.switches)
    for (const fw::SwitchStats& s : node) routed += s.frames_routed, credit += s.credit_frames;
  for (const auto& cpus : {std::cref(r.worker_cpu), std::cref(r.router_cpu)})
    for (const runtime::ProcessorStats& c : cpus.get())
      for (int l = 0; l < runtime::link_count; ++l) link_messages += c.link_messages_out[l];
  j["messages"] = {{"ray_and_report_frames", frames},
                   {"router_frames_routed", routed},
                   {"router_credit_frames", credit},
                   {"link_messages", link_messages},
                   {"forwarded_rays", forwarded},
                   {"reports", reports},
                   {"control_bus_sweeps", r.run.master.sweeps},
                   {"display_polls", r.run.display.polls},
                   {"display_polls_by_link", r.run.display.polls_by_link},
                   {"display_pixels_written", r.run.display.pixels_written},
                   {"display_frame_writes", r.run.display.frame_writes},
                   {"display_switch_commands", r.display_switch_commands},
                   {"lbu_pairings", r.run.master.lbu_pairings},
                   {"lbu_transfers", r.run.master.lbu_transfers},
                   {"lbu_disconnects", r.run.master.lbu_disconnects},
                   {"lbu_max_pairs", r.run.master.lbu_max_pairs},
                   {"lbu_rays_moved", lbu_rays},
                   {"lbu_db_bytes", lbu_db},
                   {"lbu_link_bytes", lbu_link},
                   {"lbu_switch_commands", r.lbu_switch_commands},
                   {"lbu_paths", r.lbu_paths}};
  j["conservation"] = {{"spawned", spawned}, {"terminated", terminated}};
  j["frame_finished"] = r.finished;
  return j;
}

}  // namespace transray::hw::platform
