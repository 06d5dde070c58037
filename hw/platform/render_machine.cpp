#include "platform/render_machine.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "platform/efficiency_breakdown.h"
#include "platform/machine.h"
#include "platform/machine_options.h"
#include "platform/network_map.h"
#include "platform/timeline.h"
#include "platform/worker_load.h"
#include "render/native_renderer.h"
#include "render/output.h"
#include "sched/time_range.h"

namespace transray::hw::platform {

namespace {
// --time-limit and --stall-limit: a positive, finite number of seconds.
CLI::Validator positive_seconds() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(d > 0) || !std::isfinite(d))
          return "expected a positive number of seconds, got '" + v + "'";
        return "";
      },
      "SECONDS");
}
}  // namespace

void add_override_options(CLI::App& app, std::vector<Override>& overrides) {
  // trigger_on_parse keeps the overrides in command-line order (later ones win).
  struct Spec {
    const char* name;
    const char* help;
  };
  const Spec specs[] = {
      {"--set", "KEY=VALUE: set any machine field (e.g. --set link.rate=10e6)"},
      {"--grid", "ROWSxCOLS: grid of workers"},
      {"--strategy", "distributed|farm"},
      {"--routers", "router transputers per worker (0, 1, 2)"},
      {"--link", "os|ds: link protocol"},
      {"--link-rate", "link bit rate, bits per second"},
      {"--fidelity", "message|character|bit: link model fidelity"},
  };
  for (const Spec& s : specs) {
    const std::string name = s.name;
    app.add_option_function<std::vector<std::string>>(
           name,
           [&overrides, name](const std::vector<std::string>& values) {
             for (const auto& v : values) overrides.push_back({name, v});
           },
           s.help)
        ->trigger_on_parse()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->allow_extra_args(false);  // one value each: `--grid 2x2 SCENE` leaves SCENE to the positional
  }
}

void add_machine_options(CLI::App& app, MachineOptions& m) {
  app.add_option("--arch", m.arch, "render on the simulated machine described by this JSON file");
  add_override_options(app, m.overrides);
  app.add_option("--vcd", m.vcd_file, "write a VCD waveform of the signals chosen by --trace");
  // --trace may be given more than once: its patterns add up (`--trace 'a*' --trace 'b*'`
  // is `--trace 'a*,b*'`).
  app.add_option_function<std::vector<std::string>>(
         "--trace",
         [&m](const std::vector<std::string>& values) {
           for (const auto& v : values) m.trace_patterns += (m.trace_patterns.empty() ? "" : ",") + v;
         },
         "comma-separated glob patterns of hierarchical signal names (may be repeated)")
      ->trigger_on_parse()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  app.add_option("--time-limit", m.time_limit,
                 "give up (exit 1, nothing written) if the frame has not finished by this much simulated time, seconds")
      ->check(positive_seconds());
  app.add_option("--stall-limit", m.stall_limit,
                 "give up (exit 1, nothing written) once the frame's work has not moved for this much simulated "
                 "time, seconds (a deadlock: the firmware's polls keep time moving)")
      ->check(positive_seconds());
  app.add_option("--timeline", m.timeline_csv,
                 "write every worker's utilisation over simulated time as CSV (time_s, worker, row, col, compute, "
                 "worker_other, routers: fractions of each --timeline-step bin; lbu_gives, lbu_takes: pairings begun; "
                 "master, display: those transputers' busy fractions; slots_done, slots_displayed; switched_connected; "
                 "lbu_sending, display_sending: the worker's LBU and display link outputs engaged)");
  app.add_option("--timeline-svg", m.timeline_svg,
                 "the same as heat maps, a worker a row (with its LBU link when the LBU paired anyone), the master and "
                 "display, and the network links' traffic, a link a row (engaged, then wire) (SVG)");
  app.add_option("--timeline-links", m.timeline_links,
                 "write every network link's traffic over simulated time as CSV (time_s, link, a, b, a_to_b, "
                 "b_to_a: the share of each bin in which that direction's sending end had a message in transit; "
                 "wire_a_to_b, wire_b_to_a: the share in which that wire carried bits)");
  app.add_option("--network-svg", m.network_svg,
                 "draw the ray network as its grid (SVG): every transputer filled by its CPU busy share of the "
                 "frame, every link direction by its wire's utilisation; hover for names and figures");
  app.add_option("--timeline-step", m.timeline_step,
                 "bin width of --timeline/--timeline-svg/--timeline-links, seconds of simulated time (default 1e-3; a frame longer "
                 "than 4096 bins doubles it until it fits)")
      ->check(positive_seconds());
  app.add_option("--progress", m.progress, "progress bar on stderr: auto (when a terminal), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
}

std::string machine_only_option(const CLI::App& app, const MachineOptions& m) {
  if (!m.overrides.empty()) return m.overrides.front().option;  // the first given
  for (const char* name : machine_only_options)
    if (app.count(name) > 0) return name;
  return "";
}

int render_on_machine(const scene::Scene& scene, const render::RenderSettings& settings, const MachineOptions& m) {
  Config config;
  try {
    config = load_machine(m.arch, m.overrides);
  } catch (const ConfigError& e) {
    std::cerr << "transray render: " << e.what() << "\n";
    return 2;
  }
  if (!m.trace_patterns.empty() && m.vcd_file.empty()) {
    std::cerr << "transray render: --trace needs --vcd FILE\n";
    return 2;
  }
  const bool timeline = !m.timeline_csv.empty() || !m.timeline_svg.empty() || !m.timeline_links.empty();
  if (!timeline && m.timeline_step != 0) {
    std::cerr << "transray render: --timeline-step needs --timeline FILE.csv, --timeline-svg FILE.svg or "
                 "--timeline-links FILE.csv\n";
    return 2;
  }
  const double step = m.timeline_step != 0 ? m.timeline_step : 1e-3;
  if (timeline && !(step * 1e12 >= 1 && step <= sched::max_duration_seconds)) {
    std::cerr << "transray render: --timeline-step must be 1e-12..1e6 seconds, got " << step << "\n";
    return 2;
  }
  {  // every output its own file (one would overwrite another, or the scene)
    const std::pair<const char*, const std::string*> outs[] = {{"--out", &settings.out_path},
                                                              {"--stats", &settings.stats_path},
                                                              {"--vcd", &m.vcd_file},
                                                              {"--timeline", &m.timeline_csv},
                                                              {"--timeline-svg", &m.timeline_svg},
                                                              {"--timeline-links", &m.timeline_links},
                                                              {"--network-svg", &m.network_svg}};
    for (std::size_t i = 0; i < std::size(outs); ++i) {
      if (render::same_file(*outs[i].second, settings.scene_path)) {
        std::cerr << "transray render: " << outs[i].first << " would overwrite the scene file\n";
        return 2;
      }
      for (std::size_t j = i + 1; j < std::size(outs); ++j)
        if (render::same_file(*outs[i].second, *outs[j].second)) {
          std::cerr << "transray render: " << outs[i].first << " and " << outs[j].first << " name the same file, '"
                    << *outs[j].second << "'\n";
          return 2;
        }
    }
  }
  RunOptions ro;
  ro.vcd_file = m.vcd_file;
  ro.trace_patterns = m.trace_patterns;
  ro.progress = m.progress == "on" || (m.progress == "auto" && isatty(2));
  ro.time_limit_seconds = m.time_limit;
  ro.stall_limit_seconds = m.stall_limit;
  if (timeline) ro.utilisation_bin_ps = static_cast<std::uint64_t>(step * 1e12 + 0.5);
  MachineReport rep;
  try {
    rep = run_machine(config, scene, settings, ro);
  } catch (const ConfigError& e) {
    std::cerr << "transray render: " << settings.scene_path << ": " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "transray render: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "transray render: the simulated machine failed: " << e.what() << "\n";
    return 1;
  }
  if (!rep.finished) {
    // The monitor and the firmware's poll timers keep time moving, so a frame whose
    // processes wait on each other is caught by the stall limit (or the time limit).
    if (rep.stalled) {
      std::cerr << "transray render: the simulated machine's frame stopped moving: no kernel step, network frame, "
                   "report or LBU transfer anywhere since "
                << static_cast<double>(rep.stalled_since_ps) * 1e-12 << " s, for " << ro.stall_limit_seconds
                << " s of simulated time (--stall-limit); ";
      if (rep.busy_high.empty()) {
        std::cerr << "a deadlock, or work slower than the limit (no high-priority process kept its CPU busy "
                     "through it)? processes still waiting";
      } else {
        // A livelock: name who holds the CPUs, then the usual list.
        std::cerr << "a livelock: " << rep.busy_high.size() << " high-priority process"
                  << (rep.busy_high.size() > 1 ? "es" : "") << " took at least half of their CPU from "
                  << static_cast<double>(rep.busy_high_since_ps) * 1e-12
                  << " s on, so the low-priority processes beside them hardly ran (a poll period shorter than one "
                     "round of the poll loop does this)"
                  << (rep.busy_high.size() > 4 ? ", the first 4" : "") << ":";
        for (std::size_t i = 0; i < rep.busy_high.size() && i < 4; ++i) std::cerr << "\n  " << rep.busy_high[i];
        std::cerr << "\nprocesses still waiting";
      }
    } else
      std::cerr << "transray render: the simulated machine did not finish the frame by the " << ro.time_limit_seconds
                << " s simulated-time limit (--time-limit); processes still waiting";
    std::cerr << (rep.unfinished.size() > 8 ? " (the first 8)" : "") << ":";
    for (std::size_t i = 0; i < rep.unfinished.size() && i < 8; ++i) std::cerr << "\n  " << rep.unfinished[i];
    std::cerr << "\n";
    return 1;
  }
  render::RenderReport nr;
  nr.layout = rep.film.layout();
  nr.stats = rep.rays;
  nr.database = rep.database;
  nr.effects = render::render_effects(scene, settings);
  nr.supersampling = nr.layout.spp > 1;
  nr.scene_polygons = scene.polygons.size();
  nr.lights = scene.lights.size();
  nr.preprocess_seconds = rep.setup_seconds;
  nr.trace_seconds = rep.host_seconds - rep.setup_seconds;
  try {
    const auto& l = rep.film.layout();
    // The image is the display's frame buffer when there is a display; it must be what
    // the slot sums resolve to (the same rule, render::to_rgb8), or the run is wrong.
    std::vector<std::uint8_t> rgb = rep.film.resolve_rgb8();
    if (!rep.frame_rgb.empty()) {
      if (rep.frame_unwritten != 0 || rep.frame_rgb != rgb)
        throw std::runtime_error("the display's frame buffer disagrees with its slot sums (" +
                                 std::to_string(rep.frame_unwritten) + " pixels never written)");
      rgb = rep.frame_rgb;
    }
    std::vector<render::TextOutput> extra;
    if (timeline) {
      if (!m.timeline_csv.empty()) extra.push_back({m.timeline_csv, utilisation_csv(config, rep)});
      if (!m.timeline_links.empty()) extra.push_back({m.timeline_links, link_timeline_csv(rep)});
      if (!m.timeline_svg.empty()) {
        char bin[32];
        std::snprintf(bin, sizeof bin, "%g", static_cast<double>(rep.utilisation_bin_ps) * 1e-9);
        extra.push_back({m.timeline_svg, utilisation_svg(config, rep, settings.scene_path + " on " + config.name +
                                                                          ": utilisation in " + bin + " ms bins")});
      }
    }
    if (!m.network_svg.empty())
      extra.push_back({m.network_svg, network_svg(config, rep,
                                                  settings.scene_path + " on " + config.name + " (" +
                                                      std::to_string(config.grid.rows) + "x" +
                                                      std::to_string(config.grid.cols) + " " +
                                                      to_string(config.topology) +
                                                      "): load and link traffic over the frame")});
    render::write_image_and_stats(
        settings.out_path, l.width, l.height, rgb, settings.stats_path,
        settings.stats_path.empty() ? nlohmann::json()
                                    : machine_stats_json(config, settings, rep, render::stats_json(settings, nr)),
        extra);
  } catch (const std::exception& e) {
    std::cerr << "transray render: " << e.what() << "\n";
    return 1;
  }
  const double sim = static_cast<double>(rep.simulated_ps) * 1e-12;
  double charged = 0;
  for (auto ps : rep.worker_trace_ps) charged += static_cast<double>(ps) * 1e-12;
  const double eff = sim > 0 ? charged / (config.workers() * sim) : 0;
  std::string lbu;
  if (rep.run.master.switched_connections) {
    std::uint64_t frames = 0;
    for (const auto& w : rep.run.workers) frames += w.switched.frames_out;
    lbu = ", " + std::to_string(frames) + " frames in " + std::to_string(rep.run.master.switched_connections) +
          " crossbar connections";
  } else if (rep.lbu_paths || rep.run.master.lbu_pairings) {
    std::uint64_t moved = 0;
    for (const auto& w : rep.run.workers) moved += w.lbu.rays_taken + w.lbu.eyes_taken;
    lbu = ", LBU moved " + std::to_string(moved) + " rays in " + std::to_string(rep.run.master.lbu_pairings) +
          " pairings";
  }
  // A mesh is named (the torus is the seed's machine and every shipped configuration's).
  std::printf("%s on %s (%dx%d%s %s, %s links %.0f Mbit/s %s): %llu rays, simulated %.6f s (last pixel %.6f s), "
              "parallel efficiency %.3f%s, host %.2f s -> %s%s%s\n",
              settings.scene_path.c_str(), config.name.c_str(), config.grid.rows, config.grid.cols,
              config.topology == Topology::mesh ? " mesh" : "", to_string(config.strategy),
              to_string(config.link.protocol), config.link.rate / 1e6,
              to_string(config.link.fidelity), static_cast<unsigned long long>(rep.rays.total_rays()), sim,
              static_cast<double>(rep.last_pixel_ps) * 1e-12, eff,
              lbu.c_str(), rep.host_seconds, settings.out_path.c_str(), settings.stats_path.empty() ? "" : ", ",
              settings.stats_path.c_str());
  std::printf("  %s\n", breakdown_text(efficiency_breakdown(rep)).c_str());
  if (rep.run.workers.size() > 1) std::printf("  %s\n", worker_load_text(worker_load(rep)).c_str());
  return 0;
}

}  // namespace transray::hw::platform
