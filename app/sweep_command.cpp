// `transray sweep SCENE --vary NAME=V1,V2,... [...] [-- RENDER-OPTIONS]`: a design-space
// sweep.  Renders the scene (or each of --vary scene=...) once per combination of the --vary axes (each point its own
// `transray render` process, several at a time), then tables the chosen metrics of every
// point's stats as CSV and Markdown, says whether each image equals the first point's,
// and plots one metric against the first axis as SVG.  Everything goes into --dir only
// when every point has succeeded; a failed point stops the sweep with its message and
// leaves nothing behind (exit 2 for bad input, the sweep's own or a point's, 1 else) --
// unless --keep-going, which tables a failed point's status (a machine the configuration
// refuses, say) and goes on (exit 0 if any point ran).  --repeat N runs every point N
// times, round by round, for host times that a burst of load does not decide.  An
// interrupted sweep leaves its working folder, which --resume continues (sweep/resume.h).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "platform/config.h"
#include "sweep/plan.h"
#include "sweep/report.h"
#include "sweep/resume.h"
#include "sweep/runner.h"
#include "sweep/sensitivity.h"

namespace {

namespace fs = std::filesystem;
namespace pf = transray::hw::platform;
using namespace transray::app::sweep;

std::string read_file(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream os(p, std::ios::binary);
  os << text;
  if (!os) throw std::runtime_error("cannot write " + p.string());
}

int run_sweep(int argc, char** argv) {
  CLI::App app{"Design-space sweep: render SCENE once per combination of the --vary axes and table the results",
               argv[0]};
  std::string scene, dir, arch, plot;
  std::vector<std::string> vary_specs, metrics, render_args;
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  app.add_option("SCENE", scene, "NFF scene file (omitted with --vary scene=A.nff,B.nff,...)");
  app.add_option("RENDER-OPTIONS", render_args, "after --: passed to every `transray render` (e.g. --resolution 64x64)");
  app.add_option("--vary", vary_specs,
                 "NAME=V1,V2,...: an axis; NAME is a render option (grid, link-rate, fidelity, spp, ...) or any "
                 "machine field (router.buffers_per_class, t800.clock_hz, ...); a value may be a range, START:STOP:STEP or "
                 "START:STOP:xFACTOR (spp=1:16:x2), or xFACTOR for that times the machine file's value of a field "
                 "(lbu.poll_seconds=x0.5,x2); repeat for more axes; several NAME=... in one --vary, separated by "
                 "spaces, change together ('link=os,ds link-rate=20e6,100e6')")
      ->required()
      ->allow_extra_args(false);  // one value per --vary, so `--vary a=1,2 -- --resolution ..` ends at the --
  app.add_option("--arch", arch, "machine description for every point (omit for native runs)");
  app.add_option("--dir", dir, "output folder (must not exist or be empty; default sweep-<scene>)");
  app.add_option("--jobs,-j", jobs, "points run at once (default: the host's cores)")->check(CLI::Range(1u, 256u));
  app.add_option("--metric", metrics, "a stats key to table (dotted path, e.g. kernel.eye_culled); repeatable; "
                                      "replaces the default columns")
      ->allow_extra_args(false);
  app.add_option("--plot", plot, "the metric to plot (default: the first metric present)");
  bool check_native = false;
  app.add_flag("--check-native", check_native,
               "also render each point's image natively and say whether the point's image, ray counts and "
               "intersection tests equal the native run's (the simulated machine's promise)");
  bool keep_going = false;
  app.add_flag("--keep-going,-k", keep_going,
               "table a failed point (e.g. a configuration the machine refuses) and go on");
  unsigned repeat = 1;
  app.add_option("--repeat", repeat,
                 "run every point N times, round by round; the host-time metrics are the fastest run's, "
                 "every other metric and the image must agree across the runs")
      ->check(CLI::Range(1u, 100u));
  bool dry_run = false;
  app.add_flag("--dry-run,-n", dry_run,
               "print every run's `transray render` command line and run nothing (nothing is written)");
  bool one_at_a_time = false;
  app.add_flag("--one-at-a-time", one_at_a_time,
               "vary one factor at a time from a base point (the machine file and defaults, no axis set), "
               "instead of every combination: the table gains the plotted metric against the base and its "
               "elasticity (relative change of the metric over that of the factor), and the plot is a tornado "
               "of the changes");
  bool resume = false;
  app.add_flag("--resume", resume,
               "continue the interrupted sweep into --dir with the same plan (its folder DIR.partial-PID): "
               "the runs that finished there are kept, the rest are run; without one, start afresh");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  Table table;
  std::vector<Point> points;
  try {
    int group = 0;
    for (const std::string& s : vary_specs)
      for (Axis& a : parse_vary(s, group++)) table.axes.push_back(std::move(a));
    if (has_relative_values(table.axes)) {  // x0.5, x2: times the machine file's values
      if (arch.empty()) throw std::invalid_argument("a relative --vary value (xFACTOR) needs --arch: its values are the base");
      const nlohmann::json machine = pf::to_json(pf::load_config_file(arch));
      resolve_relative_values(table.axes, [&machine](const std::string& field) -> std::optional<BaseValue> {
        const nlohmann::json* v = value_at(machine, field);
        if (!v || !v->is_number()) return std::nullopt;
        return BaseValue{v->get<double>(), v->is_number_integer()};
      });
    }
    points = one_at_a_time ? expand_one_at_a_time(table.axes) : expand(table.axes);
    if (const std::string c = fixed_option_conflict(table.axes, render_args); !c.empty())
      throw std::invalid_argument(c);
    if (const std::string c = fixed_output_refusal(render_args); !c.empty()) throw std::invalid_argument(c);
    if (scene_axis(table.axes) >= 0 && !scene.empty()) {
      // Without a SCENE, CLI11 fills it with the first option after --.
      if (scene.rfind("-", 0) != 0)
        throw std::invalid_argument("SCENE '" + scene + "' and --vary scene both name the scene: give one");
      render_args.insert(render_args.begin(), scene);
      scene.clear();
    }
    if (scene_axis(table.axes) < 0 && (scene.empty() || scene.rfind("-", 0) == 0))
      throw std::invalid_argument("a SCENE is required (or --vary scene=A.nff,B.nff,...)");
  } catch (const std::invalid_argument& e) {
    std::cerr << "transray sweep: " << e.what() << "\n";
    return 2;
  } catch (const pf::ConfigError& e) {  // the machine file that relative values scale
    std::cerr << "transray sweep: " << e.what() << "\n";
    return 2;
  }
  table.metrics = metrics.empty() ? default_metrics() : metrics;
  if (!plot.empty() && std::find(table.metrics.begin(), table.metrics.end(), plot) == table.metrics.end())
    table.metrics.push_back(plot);
  const int varied_scene = scene_axis(table.axes);
  for (const std::string& sc : varied_scene < 0 ? std::vector<std::string>{scene}
                                                : table.axes[static_cast<std::size_t>(varied_scene)].values)
    if (!fs::exists(sc)) {
      std::cerr << "transray sweep: " << sc << ": no such scene file\n";
      return 2;
    }
  if (dir.empty()) dir = varied_scene < 0 ? "sweep-" + fs::path(scene).stem().string() : "sweep-scenes";
  const fs::path out = fs::absolute(dir);
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out))) {
    std::cerr << "transray sweep: " << dir << " exists and is not an empty folder (choose another --dir)\n";
    return 2;
  }
  // Everything is written here first and moved to `out` when the sweep has succeeded.
  const fs::path partial = out.string() + ".partial-" + std::to_string(::getpid());
  auto abandon = [&partial] {
    std::error_code e;
    fs::remove_all(partial, e);
  };

  std::vector<Job> work;
  std::string self;
  try {
    self = self_executable();
  } catch (const std::exception& e) {
    std::cerr << "transray sweep: " << e.what() << "\n";
    abandon();
    return 1;
  }
  // points/NNN.ext and native/NNN.ext (NNN counts from 001), and the render arguments
  // that write a run's image and statistics there.
  // With --repeat, round r > 0 of point i is points/NNN.rR.ext (R counts from 2).
  auto run_file = [&partial](const char* folder, std::size_t i, const char* ext, unsigned round = 0) {
    char name[48];
    if (round == 0) std::snprintf(name, sizeof name, "%03zu.%s", i + 1, ext);
    else std::snprintf(name, sizeof name, "%03zu.r%u.%s", i + 1, round + 1, ext);
    return (partial / folder / name).string();
  };
  auto add_outputs = [&run_file](Job& j, const char* folder, std::size_t i, unsigned round = 0) {
    j.argv.insert(j.argv.end(),
                  {"--out", run_file(folder, i, "png", round), "--stats", run_file(folder, i, "json", round)});
    j.log_path = run_file(folder, i, "log", round);
  };
  auto point_file = [&run_file](std::size_t i, const char* ext, unsigned round = 0) {
    return run_file("points", i, ext, round);
  };
  auto native_file = [&run_file](std::size_t k, const char* ext) { return run_file("native", k, ext); };
  // Round by round (every point once per round), so a burst of host load hits the points
  // of a round alike: job round * points + i.
  for (unsigned round = 0; round < repeat; ++round)
    for (std::size_t i = 0; i < points.size(); ++i) {
      Job j;
      j.argv = {self, "render", point_scene(table.axes, points[i], scene)};
      if (!arch.empty()) {
        j.argv.push_back("--arch");
        j.argv.push_back(arch);
      }
      for (std::string& a : point_arguments(table.axes, points[i])) j.argv.push_back(std::move(a));
      for (const std::string& a :
           with_point_outputs(render_args, [&](const char* ext) { return point_file(i, ext, round); }))
        j.argv.push_back(a);
      add_outputs(j, "points", i, round);
      if (!arch.empty()) {
        j.argv.push_back("--progress");
        j.argv.push_back("off");
      }
      work.push_back(std::move(j));
    }
  const std::size_t point_jobs = work.size();
  // --check-native: one native render per distinct set of render options (machine
  // options dropped), run in the same pool after the points.
  std::vector<std::size_t> native_of(points.size(), 0);
  std::vector<int> native_status;  // per native run: its exit status
  std::map<std::vector<std::string>, std::size_t> native_index;
  if (check_native) {
    table.native_column = true;
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::vector<std::string> args = point_arguments(table.axes, points[i]);
      args.insert(args.end(), render_args.begin(), render_args.end());
      const std::vector<std::string> nat = native_arguments(args);
      const std::string sc = point_scene(table.axes, points[i], scene);
      std::vector<std::string> key = nat;
      key.insert(key.begin(), sc);
      auto [it, fresh] = native_index.emplace(key, native_index.size());
      native_of[i] = it->second;
      if (!fresh) continue;
      Job j;
      j.argv = {self, "render", sc};
      j.argv.insert(j.argv.end(), nat.begin(), nat.end());
      add_outputs(j, "native", it->second);
      work.push_back(std::move(j));
    }
  }

  native_status.assign(native_index.size(), 0);
  if (dry_run) {
    // Each run as it would start, its outputs where they end up (DIR, not the working folder).
    const std::string from = partial.string();
    std::cout << "transray sweep: " << work.size() << " runs (" << points.size() << " points"
              << (repeat > 1 ? " x " + std::to_string(repeat) : std::string())
              << (native_index.empty() ? std::string() : ", " + std::to_string(native_index.size()) + " native")
              << ") into " << dir << "; dry run: nothing is rendered or written\n";
    for (std::size_t j = 0; j < work.size(); ++j) {
      std::cout << (j < point_jobs ? point_label(table.axes, points[j % points.size()]) : "native reference") << ":";
      for (const std::string& a : work[j].argv) {
        const std::string shown = a.rfind(from, 0) == 0 ? out.string() + a.substr(from.size()) : a;
        const bool plain = shown.find_first_of(" '\"\\$*?;&|<>()") == std::string::npos && !shown.empty();
        std::string quoted = "'";  // as a shell reads it back: ' becomes '\''
        for (char c : shown) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
        std::cout << ' ' << (plain ? shown : quoted + "'");
      }
      std::cout << "\n";
    }
    return 0;
  }
  {
    std::error_code ec;
    fs::remove_all(partial, ec);
    fs::create_directories(partial / "points");
    if (check_native) fs::create_directories(partial / "native");
  }
  // The plan, for a later --resume; with --resume, an interrupted sweep's folder of the
  // same plan becomes this one's working folder, its finished runs kept.
  std::map<std::size_t, double> earlier;
  try {
    std::vector<std::string> labels;
    for (std::size_t j = 0; j < work.size(); ++j) {
      if (j >= point_jobs) {
        labels.push_back("native reference");
        continue;
      }
      labels.push_back(point_label(table.axes, points[j % points.size()]));
      if (repeat > 1) labels.back() += " (run " + std::to_string(j / points.size() + 1) + ")";
    }
    // A machine file's base files are read by every run without being named by one.
    const std::vector<std::string> inputs = arch.empty() ? std::vector<std::string>{} : pf::config_files(arch);
    const std::string record = plan_record(work, partial, labels, inputs);
    std::vector<std::string> notes;
    std::optional<Earlier> found = find_earlier(out, record, work, partial, notes);
    if (resume) {
      for (const std::string& n : notes) std::cerr << "transray sweep: not resumed: " << n << "\n";
      if (found) {
        fs::remove_all(partial);
        fs::rename(found->folder, partial);
        earlier = found->finished;
        std::cout << "transray sweep: resuming " << found->folder.string() << ": " << earlier.size() << " of "
                  << work.size() << " runs done there\n";
      } else {
        std::cout << "transray sweep: nothing to resume into " << dir << ": starting afresh\n";
      }
    } else if (found) {
      std::cerr << "transray sweep: note: " << found->folder.string() << " holds an interrupted run of this sweep ("
                << found->finished.size() << " of " << work.size() << " runs done): --resume continues it\n";
    }
    write_plan(partial, record);
  } catch (const std::exception& e) {
    std::cerr << "transray sweep: " << e.what() << "\n";
    abandon();
    return 1;
  }
  for (const auto& [job, wall] : earlier) work[job].skip = true;
  const std::string of = varied_scene < 0 ? scene
                                          : std::to_string(table.axes[static_cast<std::size_t>(varied_scene)].values.size()) +
                                                " scenes";
  std::cout << "transray sweep: " << points.size() << " points"
            << (repeat > 1 ? " x " + std::to_string(repeat) + " runs" : std::string()) << " of " << of << ", " << jobs
            << " at a time -> " << dir << "\n";
  // Each point's runs, one per round.
  std::vector<std::vector<Run>> runs(points.size(), std::vector<Run>(repeat));
  std::size_t finished = 0;
  int failed_job = -1;
  int status = 0;
  auto first_line = [&work](std::size_t job) {
    const std::string log = read_file(work[job].log_path);
    return log.substr(0, log.find('\n'));
  };
  // A run's result: kept for the table (a point's), or its status (a native run's).
  // Returns false for a run that failed.
  auto take = [&](std::size_t j, int st, double secs) {
    if (j >= point_jobs) {  // a native reference run
      native_status[j - point_jobs] = st;
      if (st != 0 && failed_job < 0) failed_job = static_cast<int>(j);
      return st == 0;
    }
    Run& run = runs[j % points.size()][j / points.size()];
    run.status = st;
    run.wall = secs;
    ++finished;
    if (st != 0) {
      if (failed_job < 0) failed_job = static_cast<int>(j);
      run.first_line = first_line(j);
      return false;
    }
    try {
      run.doc = nlohmann::json::parse(read_file(point_file(j % points.size(), "json", j / points.size())));
    } catch (const std::exception&) {
    }
    return true;
  };
  for (const auto& [job, wall] : earlier) take(job, 0, wall);
  try {
    status = run_jobs(work, jobs, keep_going, [&](std::size_t j, int st, double secs) {
      if (st == 0) record_finished(partial, j, st, secs);
      const bool ok = take(j, st, secs);
      if (j >= point_jobs) return;  // a native reference run
      const std::size_t i = j % points.size();
      const unsigned round = static_cast<unsigned>(j / points.size());
      const Run& run = runs[i][round];
      std::cout << "[" << finished << "/" << point_jobs << "] " << point_label(table.axes, points[i]);
      if (repeat > 1) std::cout << " (run " << round + 1 << "/" << repeat << ")";
      if (!ok) {
        std::cout << ": exit " << st << ": " << run.first_line << std::endl;
        return;
      }
      for (std::size_t k = 0, shown = 0; k < table.metrics.size() && shown < 3; ++k)
        if (const std::string v = metric_text(run.doc, table.metrics[k]); !v.empty()) {
          std::cout << ", " << table.metrics[k] << " " << v;
          ++shown;
        }
      char wall[32];
      std::snprintf(wall, sizeof wall, ", %.1f s", secs);
      std::cout << wall << std::endl;
    });
  } catch (const Interrupted& e) {
    // The working folder stays for --resume (the runs that finished are in it).
    std::cerr << "transray sweep: interrupted (signal " << e.signal << ") with " << finished_runs(partial) << " of "
              << work.size()
              << " runs done; they are kept in " << partial.string()
              << ": the same command with --resume continues the sweep\n";
    return 128 + e.signal;
  } catch (const std::exception& e) {
    std::cerr << "transray sweep: " << e.what() << "\n";
    abandon();
    return 1;
  }
  table.rows.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) table.rows[i] = row_of_runs(points[i], runs[i], table.metrics);
  std::size_t ran = 0;
  for (const Row& r : table.rows) ran += r.status == "ok";
  if (status != 0 && (!keep_going || ran == 0)) {
    const std::size_t j = static_cast<std::size_t>(failed_job);
    const std::string what = j < point_jobs ? "point " + std::to_string(j % points.size() + 1) + " (" +
                                                  point_label(table.axes, points[j % points.size()]) + ")"
                                            : "a native reference run";
    std::cerr << "transray sweep: " << what << " failed (exit " << status << "); nothing written. Its output:\n"
              << read_file(work[j].log_path);
    abandon();
    return status == 2 ? 2 : 1;
  }
  // Images against the first point of the same scene that ran.
  std::vector<std::string> pngs(points.size());
  std::map<std::string, const std::string*> first_png;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (table.rows[i].status != "ok") {
      table.rows[i].image = "-";
      continue;
    }
    pngs[i] = read_file(point_file(i, "png"));
    const std::string*& first = first_png[point_scene(table.axes, points[i], scene)];
    if (!first) first = &pngs[i];
    table.rows[i].image = pngs[i] == *first ? "same" : "differs";
    for (unsigned round = 1; round < repeat && table.rows[i].status == "ok"; ++round)
      if (read_file(point_file(i, "png", round)) != pngs[i]) table.rows[i].status = "image differs across repeats";
  }
  if (check_native)
    for (std::size_t i = 0; i < points.size(); ++i) {
      Row& r = table.rows[i];
      if (r.status != "ok") {
        r.native = "-";
        continue;
      }
      const std::size_t k = native_of[i];
      if (native_status[k] != 0) {  // --keep-going past a failed native run
        r.native = "native run failed (exit " + std::to_string(native_status[k]) + ")";
        continue;
      }
      std::string diff;
      if (pngs[i] != read_file(native_file(k, "png"))) diff += "image ";
      nlohmann::json a, b;
      try {
        a = nlohmann::json::parse(read_file(point_file(i, "json")));
        b = nlohmann::json::parse(read_file(native_file(k, "json")));
      } catch (const std::exception&) {
      }
      // With a shadow cache the tests depend on the order each cache saw its rays in
      // (render/shadow_cache.h), so only the image and the ray counts must agree.
      const bool cached = a.is_object() && a.value(nlohmann::json::json_pointer("/shadow_cache/enabled"), false);
      std::vector<const char*> keys{"rays"};
      if (!cached) keys.push_back("intersection_tests");
      for (const char* key : keys)
        if (!a.contains(key) || !b.contains(key) || a[key] != b[key]) diff += std::string(key) + " ";
      r.native = diff.empty() ? "same" : "differs: " + diff.substr(0, diff.size() - 1);
    }
  // A metric asked for by name that no point has is most likely misspelt: say so (its
  // column stays, empty), and draw no plot of nothing.
  auto in_no_point = [&table](std::size_t k) {
    return std::none_of(table.rows.begin(), table.rows.end(),
                        [k](const Row& r) { return r.status == "ok" && !r.metrics[k].empty(); });
  };
  for (std::size_t k = 0; k < table.metrics.size(); ++k)
    if ((!metrics.empty() || table.metrics[k] == plot) && in_no_point(k))
      std::cerr << "transray sweep: warning: no point's statistics have '" << table.metrics[k]
                << "' (a dotted path into the stats JSON, e.g. rays.total)\n";
  const bool plot_given = !plot.empty();
  if (plot_given && in_no_point(static_cast<std::size_t>(
                        std::find(table.metrics.begin(), table.metrics.end(), plot) - table.metrics.begin())))
    plot.clear();
  if (!plot_given)
    for (std::size_t k = 0; k < table.metrics.size() && plot.empty(); ++k)
      for (const Row& r : table.rows)
        if (r.status == "ok" && !r.metrics[k].empty()) {
          plot = table.metrics[k];
          break;
        }
  if (one_at_a_time && !plot.empty()) {  // each point's plotted metric against the base point's
    std::vector<const nlohmann::json*> docs;
    for (const auto& r : runs) docs.push_back(r.empty() ? nullptr : &r.front().doc);
    fill_sensitivity(table, plot, docs);
  }
  try {
    write_file(partial / "sweep.csv", to_csv(table));
    write_file(partial / "sweep.md", to_markdown(table));
    if (!plot.empty()) write_file(partial / "sweep.svg", one_at_a_time ? to_tornado_svg(table, plot) : to_svg(table, plot));
    if (one_at_a_time && !plot.empty()) write_file(partial / "sensitivity.txt", ranking_text(table, plot));
    finish_record(partial);
    if (fs::exists(out)) fs::remove(out);  // an empty folder
    fs::rename(partial, out);
  } catch (const std::exception& e) {
    std::cerr << "transray sweep: " << e.what() << "\n";
    abandon();
    return 1;
  }
  ran = 0;  // again: a repeat that disagreed is not ok either
  for (const Row& r : table.rows) ran += r.status == "ok";
  if (ran < points.size())
    std::cout << points.size() - ran << " of " << points.size() << " points failed (see the status column)\n";
  std::cout << to_markdown(table);
  if (one_at_a_time && !plot.empty()) std::cout << ranking_text(table, plot);
  std::cout << "table: " << dir << "/sweep.csv, " << dir << "/sweep.md"
            << (plot.empty() ? "" : ", plot of " + plot + ": " + dir + "/sweep.svg")
            << (one_at_a_time && !plot.empty() ? ", ranking: " + dir + "/sensitivity.txt" : "")
            << "; per point: " << dir << "/points/NNN.{png,json,log}\n";
  return 0;
}

const transray::app::RegisterCommand reg{"sweep", "design-space sweep: render once per combination of --vary axes, "
                                                  "table and plot the results",
                                         &run_sweep};
}  // namespace
