// The stats JSON of a machine run (docs/machine.md "Statistics JSON"): the native
// renderer's keys plus the machine's, from a MachineReport.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>
#include <systemc>

#include "platform/efficiency_breakdown.h"
#include "platform/machine.h"
#include "platform/timeline.h"
#include "platform/worker_load.h"

namespace transray::hw::platform {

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
  // a low one, a low one's timeslice ended with another waiting; time at each priority;
  // and the decoupling's error: high processes readied from outside while a low one ran
  // ahead, seen only at its next sync point (how many, the latest and the total delay).
  const auto scheduler_json = [](const runtime::ProcessorStats& c) {
    return json{{"context_switches", c.context_switches},
                {"preemptions", c.preemptions},
                {"timeslices", c.timeslices},
                {"high_seconds", static_cast<double>(c.high_ps) * 1e-12},
                {"low_seconds", static_cast<double>(c.low_ps) * 1e-12},
                {"late_preemptions", c.late_preemptions},
                {"late_preemption_max_seconds", static_cast<double>(c.late_preemption_max_ps) * 1e-12},
                {"late_preemption_total_seconds", static_cast<double>(c.late_preemption_total_ps) * 1e-12}};
  };
  json workers = json::array();
  double charged = 0;
  std::uint64_t spawned = 0, terminated = 0, frames = 0, forwarded = 0, reports = 0;
  std::uint64_t lbu_rays = 0, lbu_db = 0, lbu_link = 0;
  std::uint64_t sw_waits = 0, sw_frames = 0, sw_bytes = 0, sw_wait_ps = 0, sw_wait_max_ps = 0, sw_send_ps = 0;  // network = switched
  const std::uint64_t sw_held_ps = r.run.master.switched_held_ps();
  std::uint64_t db_max = 0, db_sum = 0, peak_max = 0, onchip_max = 0;
  for (std::size_t w = 0; w < r.run.workers.size(); ++w) {
    const fw::WorkerStats& ws = r.run.workers[w];
    const runtime::ProcessorStats& cpu = r.worker_cpu[w];
    const double busy = static_cast<double>(r.worker_trace_ps[w]) * 1e-12;
    charged += busy;
    workers.push_back({{"id", w},
                       {"busy_seconds", busy},
                       {"route_seconds", static_cast<double>(r.worker_route_ps[w]) * 1e-12},
                       {"idle_seconds", static_cast<double>(cpu.idle_ps) * 1e-12},
                       {"first_step_seconds", ws.rays_processed ? static_cast<double>(ws.first_step_ps) * 1e-12 : sim},
                       {"last_step_seconds", ws.rays_processed ? static_cast<double>(ws.last_step_ps) * 1e-12 : sim},
                       {"rays_processed", ws.rays_processed},
                       {"eye_rays", ws.eye_launched},
                       {"forwarded", ws.forwarded},
                       {"frames_sent", ws.frames_sent},
                       {"frames_received", ws.frames_received},
                       {"reports_sent", ws.reports_sent},
                       {"max_queue", ws.max_queue},
                       {"owned_slots", ws.owned_slots},
                       {"chunks", ws.chunks},
                       {"control_seconds", static_cast<double>(ws.control_cpu_ps) * 1e-12},
                       {"db_bytes", ws.db_bytes},
                       {"memory_peak_bytes", r.worker_external[w].peak},
                       {"onchip_peak_bytes", r.worker_on_chip[w].peak},
                       {"external_workspaces", cpu.external_workspaces},
                       {"scheduler", scheduler_json(cpu)},
                       {"lbu", lbu_json(ws.lbu, w < r.run.master.lbu_pairings_of.size() ? r.run.master.lbu_pairings_of[w] : 0)},
                       {"switched", {{"gives", ws.switched.gives},
                                     {"takes", ws.switched.takes},
                                     {"frames_out", ws.switched.frames_out},
                                     {"frames_in", ws.switched.frames_in},
                                     {"bytes_out", ws.switched.bytes_out},
                                     {"send_seconds", static_cast<double>(ws.switched.send_ps) * 1e-12},
                                     {"wait_max_seconds", static_cast<double>(ws.switched.wait_ps_max) * 1e-12}}}});
    sw_waits += ws.switched.waits;
    sw_send_ps += ws.switched.send_ps;
    sw_frames += ws.switched.frames_out;
    sw_bytes += ws.switched.bytes_out;
    sw_wait_ps += ws.switched.wait_ps_total;
    sw_wait_max_ps = std::max(sw_wait_max_ps, ws.switched.wait_ps_max);
    db_max = std::max<std::uint64_t>(db_max, ws.db_bytes);
    db_sum += ws.db_bytes;
    peak_max = std::max<std::uint64_t>(peak_max, r.worker_external[w].peak);
    onchip_max = std::max<std::uint64_t>(onchip_max, r.worker_on_chip[w].peak);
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
  // The workers' memory in one place, for a sweep's --metric (the per-worker figures are
  // in workers[]): what the distributed database saves against the farm's whole copy.
  j["worker_memory"] = {{"db_bytes_max", db_max},
                        {"db_bytes_mean", nw > 0 ? static_cast<double>(db_sum) / nw : 0.0},
                        {"peak_bytes_max", peak_max},
                        {"onchip_peak_bytes_max", onchip_max}};
  // The load's balance over the workers, for a sweep's --metric (workers[] has each).
  const WorkerLoad load = worker_load(r);
  j["worker_load"] = {{"busy_max_seconds", static_cast<double>(load.busy_max_ps) * 1e-12},
                      {"busy_mean_seconds", load.busy_mean_ps * 1e-12},
                      {"busy_max_over_mean", load.busy_max_over_mean()},
                      {"busiest_worker", load.busiest_worker},
                      {"rays_processed_max", load.rays_max},
                      {"rays_processed_mean", load.rays_mean}};
  // --timeline: the bin width used (wider than asked when the frame had more than
  // t800::UtilisationTimeline::max_bins of them) and how many there were.
  if (r.utilisation_bin_ps)
    j["timeline"] = {{"step_seconds", static_cast<double>(r.utilisation_bin_ps) * 1e-12},
                     {"bins", utilisation_bins(r)}};
  // The master controller's and the display transputer's CPU time (0 without a display):
  // the LBU's and termination's sweeps, the display's polls and pixel traffic.
  j["master_busy_seconds"] = static_cast<double>(r.master_cpu.busy_ps) * 1e-12;
  j["display_busy_seconds"] = static_cast<double>(r.display_cpu.busy_ps) * 1e-12;
  j["parallel_efficiency"] = (sim > 0 && nw > 0) ? charged / (nw * sim) : 0.0;
  // Where the workers' time went (efficiency_breakdown.h).
  const EfficiencyBreakdown eb = efficiency_breakdown(r);
  j["efficiency_breakdown"] = {{"before_first_step", eb.before_first_step},
                               {"computing", eb.computing},
                               {"other_processes", eb.other_processes},
                               {"idle_between_steps", eb.idle_between_steps},
                               {"after_last_step", eb.after_last_step}};
  j["charged_work_seconds"] = charged;
  // CPU time by firmware process role, over all workers and over all routers.
  const auto by_role = [](const std::map<std::string, std::uint64_t>& m) {
    json o = json::object();
    for (const auto& [role, ps] : m) o[role] = static_cast<double>(ps) * 1e-12;
    return o;
  };
  j["worker_process_seconds"] = by_role(r.worker_process_ps);
  j["router_process_seconds"] = by_role(r.router_process_ps);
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
                    {"fidelity", l.fidelity},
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
                {"credit_frames", s.credit_frames}, {"max_queued", s.max_queued},
                {"queue_wait_mean_seconds",
                 s.frames_routed ? static_cast<double>(s.queue_wait_ps) * 1e-12 / static_cast<double>(s.frames_routed) : 0.0},
                {"queue_wait_max_seconds", static_cast<double>(s.queue_wait_max_ps) * 1e-12}};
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
  std::uint64_t routed = 0, credit = 0, link_messages = 0, wait_ps = 0, wait_max_ps = 0;
  std::array<std::uint64_t, fw::SwitchStats::wait_buckets> wait_hist{};
  for (const auto& node : r.run.switches)
    for (const fw::SwitchStats& s : node) {
      routed += s.frames_routed, credit += s.credit_frames;
      wait_ps += s.queue_wait_ps;
      wait_max_ps = std::max(wait_max_ps, s.queue_wait_max_ps);
      for (std::size_t b = 0; b < wait_hist.size(); ++b) wait_hist[b] += s.queue_wait_hist[b];
    }
  // The waits by length, up to the longest bucket that has any: each bucket's frames and
  // the wait it is below (null for the last, open-ended bucket).
  json wait_histogram = json::array();
  std::size_t used = wait_hist.size();
  while (used > 0 && wait_hist[used - 1] == 0) --used;
  for (std::size_t b = 0; b < used; ++b)
    wait_histogram.push_back({{"below_seconds", b + 1 < wait_hist.size() ? json(std::ldexp(1e-6, static_cast<int>(b))) : json()},
                              {"frames", wait_hist[b]}});
  for (const auto& cpus : {std::cref(r.worker_cpu), std::cref(r.router_cpu)})
    for (const runtime::ProcessorStats& c : cpus.get())
      for (int l = 0; l < runtime::link_count; ++l) link_messages += c.link_messages_out[l];
  j["messages"] = {{"ray_and_report_frames", frames},
                   {"router_frames_routed", routed},
                   {"router_credit_frames", credit},
                   // a routed frame's wait in a router's output queue, over every hop
                   {"router_queue_wait_mean_seconds", routed ? static_cast<double>(wait_ps) * 1e-12 / static_cast<double>(routed) : 0.0},
                   {"router_queue_wait_max_seconds", static_cast<double>(wait_max_ps) * 1e-12},
                   {"router_queue_wait_histogram", wait_histogram},
                   {"link_messages", link_messages},
                   {"forwarded_rays", forwarded},
                   {"reports", reports},
                   {"control_bus_sweeps", r.run.master.sweeps},
                   {"control_bus_transactions", r.control_bus_transactions},
                   {"display_polls", r.run.display.polls},
                   // what the workers' replies carried (fw::reply_for: SPD corners go as sums)
                   {"display_reply", r.display_data_links ? fw::to_string(r.run.display.reply) : "none"},
                   {"display_bytes", r.run.display.bytes},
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
                   {"lbu_paths", r.lbu_paths},
                   // network = switched (ray_switch.h): the master's connections for the
                   // rays, how long a destination's first queued frame waited for one, how
                   // long they were held (and so how many were made on average while the
                   // frame ran) against the time the workers spent sending over them
                   {"switched_connections", r.run.master.switched_connections},
                   {"switched_held_seconds", static_cast<double>(sw_held_ps) * 1e-12},
                   {"switched_mean_connections", r.run.master.end_ps ? static_cast<double>(sw_held_ps) / static_cast<double>(r.run.master.end_ps) : 0.0},
                   {"switched_send_seconds", static_cast<double>(sw_send_ps) * 1e-12},
                   {"switched_busy_requests", r.run.master.switched_busy},
                   {"switched_max_connections", r.run.master.switched_max_connections},
                   {"switched_frames", sw_frames},
                   {"switched_bytes", sw_bytes},
                   {"switched_wait_mean_seconds", sw_waits ? static_cast<double>(sw_wait_ps) * 1e-12 / static_cast<double>(sw_waits) : 0.0},
                   {"switched_wait_max_seconds", static_cast<double>(sw_wait_max_ps) * 1e-12}};
  j["conservation"] = {{"spawned", spawned}, {"terminated", terminated}};
  j["frame_finished"] = r.finished;
  return j;
}

}  // namespace transray::hw::platform
