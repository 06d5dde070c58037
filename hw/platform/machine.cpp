#include "platform/machine.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "link/link_if.h"
#include "platform/elaborate.h"
#include "platform/host_memory.h"
#include "platform/progress_line.h"
#include "platform/stall_suspects.h"
#include "platform/wire_sampler.h"
#include "render/database_shape.h"
#include "render/kernel_ops.h"
#include "render/native_renderer.h"
#include "sched/schedule_perturbation.h"
#include "sched/time_range.h"
#include "t800/t800.h"
#include "trace/trace.h"

namespace transray::hw::platform {

namespace {

using clock_type = std::chrono::steady_clock;

// A firmware process's role: its name without the processor's and the program's, dots
// and spaces as '_' so that it is one key of a sweep's dotted --metric path
// ("<processor>.w3.in.row router" -> "in_row_router").
std::string process_role(const std::string& name, const std::string& processor) {
  std::string r = name.compare(0, processor.size() + 1, processor + ".") == 0 ? name.substr(processor.size() + 1) : name;
  const auto dot = r.find('.');
  if (dot != std::string::npos) r.erase(0, dot + 1);
  std::replace_if(r.begin(), r.end(), [](char c) { return c == '.' || c == ' '; }, '_');
  return r;
}

// Every process of the machine's transputers with its CPU time so far.
std::vector<t800::ProcessTime> all_process_times(const Elaborated& b) {
  std::vector<t800::ProcessTime> r;
  auto add = [&r](const t800::T800* t) {
    for (auto& p : t->process_times()) r.push_back(std::move(p));
  };
  for (const auto& nd : b.node)
    for (const t800::T800* t : nd) add(t);
  add(b.master);
  if (b.display) add(b.display);
  return r;
}

// Runs the loaded machine until the master and the display (if any) have seen the frame
// end, the time limit passes, or the frame's work stops moving (rep.stalled); a monitor
// thread checks every 100 us of simulated time and draws the progress bar.  True if the
// frame finished.
bool simulate(MachineReport& rep, const Elaborated& b, const RunOptions& options, std::uint32_t slots,
              bool with_display, int perturbation_seed) {
  // --time-limit / --stall-limit beyond simulated time's range mean "no limit": held
  // inside it (converting more is undefined).
  constexpr double max_limit_seconds = sched::time_range_seconds;
  bool done = false;
  sc_core::sc_spawn(
      [&]() {
        const sc_core::sc_time step(100, sc_core::SC_US);
        const auto started = clock_type::now();
        auto last = started;
        std::size_t shown = 0;  // length of the progress line on the terminal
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
        // The processes' CPU times at the first check that saw no movement since the last
        // (taken only then, so a frame that keeps moving never pays for it).
        std::vector<t800::ProcessTime> still_since;
        std::uint64_t still_ps = 0;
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
            std::string line = progress_line(fin, slots, sc_core::sc_time_stamp().to_seconds(),
                                             std::chrono::duration<double>(last - started).count());
            const std::size_t n = line.size();
            if (n < shown) line.append(shown - n, ' ');  // over the end of a longer line
            shown = n;
            std::fprintf(stderr, "\r%s", line.c_str());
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
            still_since.clear();
          } else if (now - moved_ps >= stall_ps) {
            rep.stalled = true;
            rep.stalled_since_ps = moved_ps;
            rep.busy_high = busy_high_processes(still_since, still_ps, all_process_times(b), now);
            rep.busy_high_since_ps = still_ps;
            sc_core::sc_stop();
            return;
          } else if (still_since.empty()) {
            still_since = all_process_times(b);
            still_ps = now;
          }
        }
      },
      "monitor");
  // sc_stop's "simulation stopped by user" note would land on stdout.
  sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  sched::set_perturbation_seed(static_cast<std::uint64_t>(perturbation_seed));
  sc_core::sc_start(sc_core::sc_time(std::min(options.time_limit_seconds, max_limit_seconds), sc_core::SC_SEC));
  return done;
}

// A long frame may have widened some CPUs' bins (UtilisationTimeline::max_bins): every
// timeline to the widest, which is returned.
std::uint64_t align_bins(MachineReport& rep, std::uint64_t asked_ps) {
  std::uint64_t w = asked_ps;
  for_each_timeline(rep, [&](const auto& t) { w = std::max(w, t.bin_ps()); });
  for_each_timeline(rep, [&](auto& t) { t.coarsen_to(w); });
  return w;
}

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
  so.regions.allocation = config.regions.allocation == Allocation::blocked  ? accel::Allocation::blocked
                          : config.regions.allocation == Allocation::folded ? accel::Allocation::folded
                                                                            : accel::Allocation::wrapped;
  so.torus = config.topology == Topology::torus;
  so.owner_by_entry = config.worker.owner_by_entry;
  so.collect_by_slot = config.worker.collect_by_slot;
  so.collect_window = config.worker.collect_window;
  // The set-up (kept alive until the process ends: the firmware holds pointers into it).
  auto* setup = new fw::SceneSetup<R>(fw::make_setup<R>(scene, settings, strategy, config.grid.rows,
                                                        config.grid.cols, so));
  check_databases_fit(config, setup->db_bytes);
  rep.database = render::database_shape(*setup->full);

  // ---- elaboration, and the firmware loaded ----
  // The trace file first: a --trace pattern that names a link's wires makes elaborate()
  // build that link at bit fidelity.
  trace::trace_service& ts = trace::trace_service::instance();
  if (!options.vcd_file.empty()) ts.open(options.vcd_file, options.trace_patterns.empty() ? "*" : options.trace_patterns);
  Elaborated b = elaborate(config, setup->layout);
  const bool with_display = b.display != nullptr;
  const int nodes = config.workers();
  fw::deploy(*setup, b.params, b.deployment, rep.run);
  if (ts.is_open()) {
    // Said before the run, which may take minutes: a pattern that names nothing on this
    // machine (misspelt, say) traces nothing.
    const std::vector<std::string> names = ts.registered_names();
    for (const std::string& p : ts.unmatched_patterns())
      std::cerr << "warning: --trace pattern '" << p << "' matches none of this machine's " << names.size()
                << " traceable signals" << (names.empty() ? "" : " (e.g. '" + names.front() + "'")
                << "; transray machine --arch FILE --signals lists them)\n";
  }
  if (options.utilisation_bin_ps) {
    for (auto& nd : b.node)
      for (auto* t : nd) t->record_utilisation(options.utilisation_bin_ps);
    b.master->record_utilisation(options.utilisation_bin_ps);
    if (b.display) b.display->record_utilisation(options.utilisation_bin_ps);
  }
  // Like the machine's modules, it lives until the process ends (SystemC owns its objects).
  WireSampler* wires = nullptr;
  if (options.utilisation_bin_ps && !b.links.empty()) {
    std::vector<const link::link_if*> links;
    for (const auto& l : b.links) links.push_back(l.get());
    wires = new WireSampler("wire_sampler", std::move(links), options.utilisation_bin_ps);
  }

  // ---- run ----
  const auto t1 = clock_type::now();
  rep.setup_seconds = std::chrono::duration<double>(t1 - t0).count();
  rep.host_pss_after_setup_bytes = proportional_set_bytes();
  const std::uint32_t slots = setup->layout.slot_count();
  const bool done = simulate(rep, b, options, slots, with_display, config.debug.schedule_perturbation);
  if (options.progress) std::fprintf(stderr, "\n");
  if (wires) wires->finish();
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
  if (with_display && rep.run.display.reply == fw::DisplayReply::sums) {
    // The display's own slot sums: checked against the workers' copies and the native film.
    rep.film = render::Film(setup->layout);
    for (std::uint32_t s = 0; s < slots && s < rep.run.display.frame.size(); ++s) rep.film.add(s, rep.run.display.frame[s]);
  } else {  // the display had resolved pixels only (its frame buffer is checked against this film)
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
      rep.worker_process_ps[process_role(pt.name, nd[0]->processor().name())] += pt.busy_ps;
    }
    for (std::size_t t = 1; t < nd.size(); ++t) {
      rep.router_cpu.push_back(nd[t]->stats());
      route_ps += rep.router_cpu.back().busy_ps;
      for (const auto& pt : nd[t]->process_times())
        rep.router_process_ps[process_role(pt.name, nd[t]->processor().name())] += pt.busy_ps;
    }
    // The farm process polls its control registers itself: that is not ray work.
    const std::uint64_t control_ps = rep.run.workers[static_cast<std::size_t>(n)].control_cpu_ps;
    trace_ps -= std::min(trace_ps, control_ps);
    route_ps += control_ps;
    rep.worker_trace_ps.push_back(trace_ps);
    rep.worker_route_ps.push_back(route_ps);
    if (options.utilisation_bin_ps) {
      NodeUtilisation u{nd[0]->utilisation(), {}, {}, {}};
      for (std::size_t t = 1; t < nd.size(); ++t) u.routers.push_back(nd[t]->utilisation());
      if (b.worker_lbu_link >= 0) u.lbu_sending.push_back(nd[0]->link_engagement(b.worker_lbu_link, true));
      if (b.worker_display_link >= 0)
        u.display_sending.push_back(nd[0]->link_engagement(b.worker_display_link, true));
      rep.utilisation.push_back(std::move(u));
    }
  }
  for (std::size_t i = 0; i < b.links.size(); ++i) {
    LinkReport lr;
    lr.name = b.link_names[i];
    const fw::GridLink& g = b.link_ends[i];
    const t800::T800* ta = b.node[static_cast<std::size_t>(g.node_a)][static_cast<std::size_t>(g.t_a)];
    const t800::T800* tb = b.node[static_cast<std::size_t>(g.node_b)][static_cast<std::size_t>(g.t_b)];
    lr.end_names[0] = ta->name();
    lr.end_names[1] = tb->name();
    lr.node[0] = g.node_a;
    lr.node[1] = g.node_b;
    lr.transputer[0] = g.t_a;
    lr.transputer[1] = g.t_b;
    if (options.utilisation_bin_ps) {
      lr.sending.push_back(ta->link_engagement(g.link_a, true));
      lr.sending.push_back(tb->link_engagement(g.link_b, true));
    }
    if (wires) lr.wire = wires->wires(i);
    const link::fidelity f = b.links[i]->params().level;
    lr.fidelity = f == link::fidelity::bit ? "bit" : f == link::fidelity::character ? "character" : "message";
    for (unsigned dir = 0; dir < 2; ++dir) {
      const link::direction_stats st = b.links[i]->stats(dir);
      lr.bytes[dir] = st.bytes;
      lr.busy_ps[dir] = st.busy_ps;
    }
    rep.links.push_back(lr);
  }
  if (options.utilisation_bin_ps) {
    rep.master_utilisation.push_back(b.master->utilisation());
    if (b.display) rep.display_utilisation.push_back(b.display->utilisation());
    rep.utilisation_bin_ps = align_bins(rep, options.utilisation_bin_ps);
  }
  rep.control_bus_transactions = b.ctrlbus->stats().transactions;
  if (b.dswitch) rep.display_switch_commands = b.dswitch->crossbar().stats().commands;
  rep.master_cpu = b.master->stats();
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

}  // namespace transray::hw::platform
