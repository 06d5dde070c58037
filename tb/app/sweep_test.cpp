#define BOOST_TEST_MODULE app_sweep
#include <boost/test/unit_test.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/temp_dir.h"
#include "sweep/plan.h"
#include "sweep/report.h"
#include "sweep/resume.h"
#include "sweep/sensitivity.h"

using namespace transray::app::sweep;

BOOST_AUTO_TEST_CASE(axes_parse_and_route_to_options_or_fields) {
  const Axis g = parse_axis("grid=2x2,4x4");
  BOOST_TEST(g.name == "grid");
  BOOST_TEST((g.values == std::vector<std::string>{"2x2", "4x4"}));
  BOOST_TEST(g.render_option);
  const Axis f = parse_axis("router.buffers_per_class=2,4,8");
  BOOST_TEST(!f.render_option);
  BOOST_TEST(f.values.size() == 3u);
  BOOST_TEST(parse_axis("--link-rate=5e6").render_option);  // leading dashes are the same name
  BOOST_TEST(parse_axis("--link-rate=5e6").name == "link-rate");
  for (const char* bad : {"grid", "=2x2", "grid=", "grid=2x2,,4x4", "grid=2x2,"})
    BOOST_CHECK_THROW(parse_axis(bad), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(points_are_the_product_with_the_last_axis_fastest) {
  const std::vector<Axis> axes{parse_axis("grid=1x1,2x2"), parse_axis("t800.clock_hz=20e6,25e6,30e6")};
  const std::vector<Point> p = expand(axes);
  BOOST_REQUIRE(p.size() == 6u);
  BOOST_TEST((p[0].values == std::vector<std::string>{"1x1", "20e6"}));
  BOOST_TEST((p[1].values == std::vector<std::string>{"1x1", "25e6"}));
  BOOST_TEST((p[3].values == std::vector<std::string>{"2x2", "20e6"}));
  BOOST_TEST((p[5].values == std::vector<std::string>{"2x2", "30e6"}));
  BOOST_TEST((point_arguments(axes, p[4]) ==
              std::vector<std::string>{"--grid", "2x2", "--set", "t800.clock_hz=25e6"}));
  BOOST_TEST(point_label(axes, p[4]) == "grid=2x2 t800.clock_hz=25e6");
  // The sub-region division is a render option (the native run takes it too).
  const std::vector<Axis> sub{parse_axis("subregions=8,15")};
  BOOST_TEST((point_arguments(sub, expand(sub)[1]) == std::vector<std::string>{"--subregions", "15"}));
  BOOST_CHECK_THROW(expand({}), std::invalid_argument);
  BOOST_CHECK_THROW(expand(axes, 5), std::invalid_argument);
}

// Two ways of setting one thing: the later option would win, so points would be
// labelled with one value and run with another.
BOOST_AUTO_TEST_CASE(one_setting_is_varied_by_one_axis) {
  auto refused = [](std::vector<std::string> specs) {
    std::vector<Axis> axes;
    for (const auto& s : specs) axes.push_back(parse_axis(s));
    try {
      expand(axes);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BOOST_TEST(refused({"grid=2x2", "grid=1x1"}) == "--vary grid and --vary grid both set grid.rows: give all its values in one axis");
  BOOST_TEST(refused({"grid=2x2", "grid.cols=1,2"}) != "");
  BOOST_TEST(refused({"routers=0,2", "routers_per_worker=1"}) != "");
  BOOST_TEST(refused({"link-rate=5e6", "spp=1", "link.rate=10e6"}) != "");
  BOOST_TEST(refused({"fidelity=bit", "link.fidelity=message"}) != "");
  BOOST_TEST(refused({"grid=2x2", "routers=0,2", "link.rate=5e6,10e6"}) == "");
  // ... and the fixed options after -- may not set what an axis varies.
  const std::vector<Axis> axes{parse_axis("grid=1x1,2x2"), parse_axis("link.rate=5e6,20e6")};
  BOOST_TEST(fixed_option_conflict(axes, {"--resolution", "8x8", "--spp", "2"}) == "");
  BOOST_TEST(fixed_option_conflict(axes, {"--grid", "4x4"}) ==
             "'--grid 4x4' after -- sets grid.rows, which --vary grid varies (it would override every point)");
  BOOST_TEST(fixed_option_conflict(axes, {"--grid=4x4"}) != "");
  BOOST_TEST(fixed_option_conflict(axes, {"--set", "grid.cols=2"}) != "");
  BOOST_TEST(fixed_option_conflict(axes, {"--link-rate", "10e6"}) != "");
  BOOST_TEST(fixed_option_conflict(axes, {"--set", "link.protocol=ds"}) == "");
}

// --repeat takes these from the fastest run and requires every other metric to repeat:
// the keys that differ between two identical runs (native and machine) are all here.
BOOST_AUTO_TEST_CASE(host_measured_metrics) {
  for (const char* m : {"host_seconds", "setup_seconds", "trace_seconds", "trace_cpu_seconds", "preprocess_seconds",
                        "eye_coverage_seconds", "rays_per_second", "host_memory.peak_rss_bytes",
                        "host_memory.pss_after_setup_bytes", "build.commit"})
    BOOST_TEST(host_measured(m), m);
  for (const char* m : {"simulated_seconds", "rays.total", "parallel_efficiency", "messages.link_messages",
                        "links.busiest_utilisation", "kernel.eye_culled", "host", "hostile_seconds"})
    BOOST_TEST(!host_measured(m), m);
}

BOOST_AUTO_TEST_CASE(a_row_of_repeated_runs) {
  const Point p{{"2x2"}};
  const std::vector<std::string> metrics{"simulated_seconds", "host_seconds", "rays.total"};
  auto run = [](double wall, double host, double sim) {
    Run r;
    r.status = 0;
    r.wall = wall;
    r.doc = {{"simulated_seconds", sim}, {"host_seconds", host}, {"rays", {{"total", 42}}}};
    return r;
  };
  // Host times from the fastest run (by its own host_seconds), the least wall time.
  Row r = row_of_runs(p, {run(3.0, 2.9, 0.5), run(2.5, 2.0, 0.5), run(2.4, 2.2, 0.5)}, metrics);
  BOOST_TEST(r.status == "ok");
  BOOST_TEST((r.metrics == std::vector<std::string>{"0.5", "2", "42"}));
  BOOST_TEST(r.host_seconds == 2.4);
  // A simulated figure that does not repeat is named.
  r = row_of_runs(p, {run(1, 1, 0.5), run(1, 1, 0.6)}, metrics);
  BOOST_TEST(r.status == "differs across repeats: simulated_seconds");
  // The first failed run says the status.
  Run failed;
  failed.status = 2;
  failed.wall = 0.1;
  failed.first_line = "transray render: bad";
  r = row_of_runs(p, {run(1, 1, 0.5), failed}, metrics);
  BOOST_TEST(r.status == "exit 2: transray render: bad");
  BOOST_TEST((r.metrics == std::vector<std::string>(3, "")));
  BOOST_TEST(row_of_runs(p, {run(1, 1, 0.5), Run{}}, metrics).status == "not run");
}

BOOST_AUTO_TEST_CASE(the_native_run_drops_the_machine_options) {
  const std::vector<std::string> args{"--grid", "2x2", "--set", "link.rate=5e6", "--spp", "4", "--fidelity=bit",
                                      "--resolution", "16x16", "--arch", "a.json", "--progress", "off", "--native",
                                      "--subregions", "15"};
  BOOST_TEST((native_arguments(args) ==
              std::vector<std::string>{"--native", "--spp", "4", "--resolution", "16x16", "--subregions", "15"}));
}

// Every option of platform/machine_options.h is the machine's: a native reference run
// given --time-limit or --timeline was refused (exit 2) and failed the sweep.
BOOST_AUTO_TEST_CASE(the_native_run_drops_every_machine_only_option) {
  const std::vector<std::string> args{"--time-limit", "5", "--stall-limit=1", "--timeline", "t.csv", "--timeline-svg",
                                      "t.svg", "--timeline-step", "1e-4", "--timeline-links", "l.csv", "--vcd", "v.vcd",
                                      "--trace", "*", "--network-svg", "n.svg", "--spp", "2"};
  BOOST_TEST((native_arguments(args) == std::vector<std::string>{"--native", "--spp", "2"}));
}

BOOST_AUTO_TEST_CASE(each_point_writes_its_own_waveform_and_timeline) {
  const std::vector<std::string> fixed{"--resolution", "8x8", "--vcd", "a.vcd", "--timeline=t.csv", "--timeline-svg",
                                       "t.svg", "--timeline-links", "l.csv", "--trace", "*.busy*", "--network-svg",
                                       "n.svg"};
  const auto out = with_point_outputs(fixed, [](const char* ext) { return std::string("points/007.") + ext; });
  BOOST_TEST((out == std::vector<std::string>{"--resolution", "8x8", "--vcd", "points/007.vcd", "--timeline",
                                              "points/007.timeline.csv", "--timeline-svg", "points/007.timeline.svg",
                                              "--timeline-links", "points/007.timeline-links.csv", "--trace",
                                              "*.busy*", "--network-svg", "points/007.network.svg"}));
  BOOST_TEST(fixed_output_refusal(fixed).empty());
  BOOST_TEST(fixed_output_refusal({"--spp", "2", "--out", "x.png"}).find("'--out' after --") == 0u);
  BOOST_TEST(fixed_output_refusal({"--stats=x.json"}).find("'--stats' after --") == 0u);
}

BOOST_AUTO_TEST_CASE(a_scene_axis_is_the_scene_not_an_argument) {
  const std::vector<Axis> axes{parse_axis("scene=a.nff,b.nff"), parse_axis("spp=1,2")};
  BOOST_TEST(scene_axis(axes) == 0);
  const auto p = expand(axes);
  BOOST_REQUIRE_EQUAL(p.size(), 4u);
  BOOST_TEST((point_arguments(axes, p[3]) == std::vector<std::string>{"--spp", "2"}));
  BOOST_TEST(point_scene(axes, p[3], "") == "b.nff");
  BOOST_TEST(point_scene({parse_axis("spp=1")}, Point{{"1"}}, "c.nff") == "c.nff");
  BOOST_TEST(scene_axis({parse_axis("spp=1")}) == -1);
  BOOST_CHECK_THROW(expand({parse_axis("scene=a.nff"), parse_axis("scene=b.nff")}), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(metrics_are_read_by_dotted_path) {
  const auto doc = nlohmann::json::parse(R"({"simulated_seconds": 0.25, "rays": {"total": 42},
                                             "precision": "float", "frame_finished": true})");
  BOOST_TEST(metric_text(doc, "simulated_seconds") == "0.25");
  BOOST_TEST(metric_text(doc, "rays.total") == "42");
  BOOST_TEST(metric_text(doc, "precision") == "float");
  BOOST_TEST(metric_text(doc, "frame_finished") == "true");
  BOOST_TEST(metric_text(doc, "rays.eye") == "");
  BOOST_TEST(metric_text(doc, "rays.total.x") == "");
  BOOST_TEST(metric_text(doc, "nothing") == "");
}

BOOST_AUTO_TEST_CASE(tables_and_plot) {
  Table t;
  t.axes = {parse_axis("grid=1x1,2x2"), parse_axis("link-rate=5e6,20e6")};
  t.metrics = {"simulated_seconds", "precision"};
  const auto points = expand(t.axes);
  const char* sim[] = {"0.4", "0.3", "0.2", ""};  // the last point lacks the key
  for (std::size_t i = 0; i < points.size(); ++i) {
    Row r;
    r.point = points[i];
    r.metrics = {sim[i], "a,\"b\""};
    r.status = i == 2 ? "exit 2: a|b" : "ok";
    r.image = i == 0 ? "same" : "differs";
    r.host_seconds = 1.5;
    t.rows.push_back(r);
  }
  const std::string csv = to_csv(t);
  BOOST_TEST(csv.find("point,grid,link-rate,simulated_seconds,precision,image,status,point_wall_seconds\n") == 0u);
  BOOST_TEST(csv.find("\n2,1x1,20e6,0.3,\"a,\"\"b\"\"\",differs,ok,1.50\n") != std::string::npos);
  BOOST_TEST(csv.find("\n4,2x2,20e6,,") != std::string::npos);
  const std::string md = to_markdown(t);
  BOOST_TEST(md.find("| 3 | 2x2 | 5e6 | 0.2 |") != std::string::npos);
  BOOST_TEST(md.find("| exit 2: a/b |") != std::string::npos);  // a '|' would split the cell
  const std::string svg = to_svg(t, "simulated_seconds");
  // Two series (one per link rate), the blank value left out: 2 + 1 points.
  std::size_t lines = 0, dots = 0;
  for (std::size_t at = 0; (at = svg.find("<polyline", at)) != std::string::npos; ++at) ++lines;
  for (std::size_t at = 0; (at = svg.find("<circle", at)) != std::string::npos; ++at) ++dots;
  BOOST_TEST(lines == 2u);
  BOOST_TEST(dots == 3u);
  BOOST_TEST(svg.find("link-rate=20e6") != std::string::npos);
}

namespace {
namespace fs = std::filesystem;
struct TempDir : transray::tb::TempDir {
  TempDir() : transray::tb::TempDir("app_sweep_resume") {}
};
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
// Two runs reading scene.nff and writing their image under `folder`.
std::vector<Job> two_runs(const fs::path& scene, const fs::path& folder) {
  std::vector<Job> w(2);
  for (std::size_t i = 0; i < 2; ++i)
    w[i].argv = {"transray", "render", scene.string(), "--spp", std::to_string(i + 1), "--out",
                 (folder / ("00" + std::to_string(i + 1) + ".png")).string()};
  return w;
}
}  // namespace

BOOST_AUTO_TEST_CASE(a_plan_names_its_runs_without_the_working_folder_and_hashes_their_files) {
  TempDir t;
  const fs::path scene = t.path / "scene.nff";
  write(scene, "v\n");
  const std::string a = plan_record(two_runs(scene, t.path / "s.partial-1"), t.path / "s.partial-1");
  const std::string b = plan_record(two_runs(scene, t.path / "s.partial-2"), t.path / "s.partial-2");
  BOOST_TEST(a == b);  // the working folder's name (the sweep's pid) is not part of the plan
  const nlohmann::json j = nlohmann::json::parse(a);
  BOOST_TEST(j["jobs"][0][6] == "@/001.png");
  BOOST_TEST(j["files"].contains(scene.string()));
  BOOST_TEST(!j["files"].contains("transray"));  // not a file here
  write(scene, "v \n");
  BOOST_TEST(plan_record(two_runs(scene, t.path / "s.partial-1"), t.path / "s.partial-1") != a);
}

BOOST_AUTO_TEST_CASE(an_interrupted_sweep_is_found_with_the_runs_it_finished) {
  TempDir t;
  const fs::path scene = t.path / "scene.nff", out = t.path / "s", now = t.path / "s.partial-999999999";
  write(scene, "v\n");
  const fs::path old = t.path / "s.partial-999999998";  // beyond any pid: its sweep has ended
  fs::create_directories(old);
  const std::vector<Job> work = two_runs(scene, now);
  const std::string record = plan_record(work, now);
  write_plan(old, record);
  write(old / "001.png", "png");
  record_finished(old, 0, 0, 1.5);
  record_finished(old, 1, 0, 2.5);  // finished, but its image is missing: run again
  std::vector<std::string> notes;
  std::optional<Earlier> e = find_earlier(out, record, work, now, notes);
  BOOST_REQUIRE(e.has_value());
  BOOST_TEST(e->folder == old);
  BOOST_TEST(e->finished.size() == 1u);
  BOOST_TEST(e->finished.at(0) == 1.5);
  BOOST_TEST(notes.empty());

  // A failed run is run again.
  write(old / "002.png", "png");
  fs::remove(old / "finished.txt");
  record_finished(old, 0, 2, 0.1);
  record_finished(old, 1, 0, 2.5);
  e = find_earlier(out, record, work, now, notes);
  BOOST_REQUIRE(e.has_value());
  BOOST_TEST((e->finished.size() == 1u && e->finished.count(1) == 1u));

  // Another plan, a changed file, a sweep still running: not taken, each said why.
  BOOST_TEST(!find_earlier(t.path / "t", record, work, now, notes).has_value());  // another DIR
  BOOST_TEST(notes.empty());
  const std::vector<Job> one(work.begin(), work.begin() + 1);
  BOOST_TEST(!find_earlier(out, plan_record(one, now), one, now, notes).has_value());
  BOOST_REQUIRE(notes.size() == 1u);
  BOOST_TEST(notes[0].find("its runs differ") != std::string::npos);
  notes.clear();
  write(scene, "v \n");
  const std::string changed = plan_record(work, now);
  BOOST_TEST(!find_earlier(out, changed, work, now, notes).has_value());
  BOOST_REQUIRE(notes.size() == 1u);
  BOOST_TEST(notes[0].find(scene.string() + " changed since") != std::string::npos);
  notes.clear();
  const fs::path mine = t.path / ("s.partial-" + std::to_string(::getpid()));  // this test is running
  fs::rename(old, mine);
  BOOST_TEST(!find_earlier(out, record, work, now, notes).has_value());
  BOOST_REQUIRE(notes.size() == 1u);
  BOOST_TEST(notes[0].find("still running") != std::string::npos);
}

// A file the runs read without naming it (the machine file a machine file extends) is
// hashed as well: a change to it stops a resume.
BOOST_AUTO_TEST_CASE(a_plan_hashes_the_inputs_it_is_given) {
  TempDir t;
  const fs::path scene = t.path / "scene.nff", base = t.path / "base.json", now = t.path / "s.partial-999999999";
  write(scene, "v\n");
  write(base, "{}");
  const std::vector<Job> work = two_runs(scene, now);
  const std::string record = plan_record(work, now, {}, {base.string()});
  BOOST_TEST(nlohmann::json::parse(record)["files"].contains(base.string()));
  const fs::path old = t.path / "s.partial-999999998";
  fs::create_directories(old);
  write_plan(old, record);
  record_finished(old, 0, 0, 1.5);
  write(old / "001.png", "png");
  std::vector<std::string> notes;
  BOOST_TEST(find_earlier(t.path / "s", record, work, now, notes).has_value());
  write(base, "{ }");
  BOOST_TEST(!find_earlier(t.path / "s", plan_record(work, now, {}, {base.string()}), work, now, notes).has_value());
  BOOST_REQUIRE(notes.size() == 1u);
  BOOST_TEST(notes[0].find(base.string() + " changed since") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_value_can_be_a_range) {
  using V = std::vector<std::string>;
  BOOST_TEST((parse_axis("router.buffers_per_class=2:8:2").values == V{"2", "4", "6", "8"}));
  BOOST_TEST((parse_axis("link-rate=5e6:20e6:5e6").values == V{"5000000", "10000000", "15000000", "20000000"}));
  BOOST_TEST((parse_axis("spp=1:16:x2").values == V{"1", "2", "4", "8", "16"}));
  BOOST_TEST((parse_axis("spp=1:20:x2").values == V{"1", "2", "4", "8", "16"}));  // STOP only if a step lands on it
  BOOST_TEST((parse_axis("quantum=0.1:0.3:0.1").values == V{"0.1", "0.2", "0.3"}));  // not 0.30000000000000004
  BOOST_TEST((parse_axis("t800.clock_hz=30e6:20e6:-5e6").values == V{"30000000", "25000000", "20000000"}));
  BOOST_TEST((parse_axis("grid=1x1,2:3:1").values == V{"1x1", "2", "3"}));  // ranges mix with values
  BOOST_TEST((parse_axis("spp=4:4:1").values == V{"4"}));
  BOOST_TEST((parse_axis("scene=a:b.nff").values == V{"a:b.nff"}));  // a file name, not a range
  for (const char* bad : {"spp=1:4", "spp=1:4:", "spp=a:4:1", "spp=1:4:0", "spp=4:1:1", "spp=1:4:x1",
                          "spp=1:4:x0.5", "spp=0:4:x2", "spp=1:2:3:4", "spp=1:1e9:1"})
    BOOST_CHECK_THROW(parse_axis(bad), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(axes_of_one_vary_change_together) {
  using V = std::vector<std::string>;
  std::vector<Axis> axes = parse_vary("link=os,ds link-rate=20e6,100e6", 0);
  BOOST_REQUIRE(axes.size() == 2u);
  BOOST_TEST(axes[0].group == 0);
  BOOST_TEST(axes[1].group == 0);
  for (Axis& a : parse_vary("spp=1,2,4", 1)) axes.push_back(a);
  const std::vector<Point> p = expand(axes);
  BOOST_REQUIRE(p.size() == 6u);  // 2 linked x 3, not 2 x 2 x 3
  BOOST_TEST((p[0].values == V{"os", "20e6", "1"}));
  BOOST_TEST((p[2].values == V{"os", "20e6", "4"}));
  BOOST_TEST((p[3].values == V{"ds", "100e6", "1"}));
  BOOST_TEST((p[5].values == V{"ds", "100e6", "4"}));
  // A linked group after a plain axis moves at its own place; a range counts its values.
  std::vector<Axis> b = parse_vary("spp=1,2", 0);
  for (Axis& a : parse_vary("grid=1x1,2x2,4x4 crossbar.ports=8:32:x2", 1)) b.push_back(a);
  const std::vector<Point> q = expand(b);
  BOOST_REQUIRE(q.size() == 6u);
  BOOST_TEST((q[1].values == V{"1", "2x2", "16"}));
  BOOST_TEST((q[5].values == V{"2", "4x4", "32"}));
  // A word without '=' is part of the one before (a file name with a space).
  const std::vector<Axis> f = parse_vary("scene=my scene.nff,b.nff", 2);
  BOOST_REQUIRE(f.size() == 1u);
  BOOST_TEST((f[0].values == V{"my scene.nff", "b.nff"}));
  BOOST_CHECK_THROW(parse_vary("link=os,ds link-rate=20e6", 0), std::invalid_argument);  // 2 against 1
  BOOST_CHECK_THROW(parse_vary("   ", 0), std::invalid_argument);
  BOOST_CHECK_THROW(expand(parse_vary("grid=1x1,2x2 grid.rows=1,2", 0)), std::invalid_argument);  // one setting
}

BOOST_AUTO_TEST_CASE(a_plot_draws_one_line_for_axes_linked_to_x) {
  Table t;
  for (Axis& a : parse_vary("link=os,ds link-rate=20e6,100e6", 0)) t.axes.push_back(a);
  t.metrics = {"simulated_seconds"};
  for (const Point& p : expand(t.axes)) {
    Row r;
    r.point = p;
    r.metrics = {p.values[0] == "os" ? "0.5" : "0.25"};
    t.rows.push_back(r);
  }
  const std::string svg = to_svg(t, "simulated_seconds");
  std::size_t lines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++lines;
  BOOST_TEST(lines == 1u);  // not a line per link rate, each of one point
}

namespace {
double svg_attribute(const std::string& svg, const std::string& name) {
  const std::size_t at = svg.find(" " + name + "=\"");
  BOOST_REQUIRE(at != std::string::npos);
  return std::stod(svg.substr(at + name.size() + 3));
}
// The plot of a table with every point of `axes` at 0.5 s.
std::string plot_of(const std::vector<Axis>& axes) {
  Table t;
  t.axes = axes;
  t.metrics = {"simulated_seconds"};
  for (const Point& p : expand(t.axes)) {
    Row r;
    r.point = p;
    r.metrics = {"0.5"};
    t.rows.push_back(r);
  }
  return to_svg(t, "simulated_seconds");
}
}  // namespace

// Long series names (three axes of machine fields) and many series: the SVG grows to hold
// the legend, each name's right end (at ~7 px a character) inside its width, the last
// line inside its height.
BOOST_AUTO_TEST_CASE(a_plot_makes_room_for_its_legend) {
  const std::string svg =
      plot_of({parse_vary("topology=torus,mesh", 0)[0], parse_vary("regions.allocation=wrapped,folded,blocked", 1)[0],
               parse_vary("lbu.enabled=true,false", 2)[0], parse_vary("router.buffers_per_class=1:8:x2", 3)[0]});
  const std::string longest = "regions.allocation=blocked lbu.enabled=false router.buffers_per_class=8";
  const std::size_t at = svg.find(">" + longest + "<");
  BOOST_REQUIRE(at != std::string::npos);
  const std::size_t x_at = svg.rfind("<text x=\"", at);
  const double x = std::stod(svg.substr(x_at + 9));
  BOOST_TEST(x + 7.0 * static_cast<double>(longest.size()) <= svg_attribute(svg, "width"));
  std::size_t names = 0;
  double last_y = 0;
  for (std::size_t k = svg.find("<text x="); k != std::string::npos; k = svg.find("<text x=", k + 1))
    if (svg.compare(svg.find('>', k) + 1, 19, "regions.allocation=") == 0) {
      ++names;
      last_y = std::stod(svg.substr(svg.find(" y=\"", k) + 4));
    }
  BOOST_TEST(names == 24u);  // 3 x 2 x 4 series
  BOOST_TEST(last_y + 6 <= svg_attribute(svg, "height"));
}

// A scene axis is labelled by file name, not path; labels wider than the space between
// two ticks are turned, and the plot grows to hold them (left of the first tick, below
// the axis) instead of overlapping; short ones stay level.
BOOST_AUTO_TEST_CASE(a_plot_names_scenes_by_file_and_turns_long_labels) {
  auto plot = [](const std::string& vary) { return plot_of({parse_vary(vary, 0)[0], parse_vary("spp=1,2", 1)[0]}); };
  std::string names;
  for (int i = 0; i < 7; ++i)
    names += (i ? "," : "") + std::string("/some/long/folder/scene_") + std::to_string(i) + "_with_a_long_descriptive_name.nff";
  const std::string svg = plot("scene=" + names);
  BOOST_TEST(svg.find("/some/long/folder") == std::string::npos);
  const std::string first = "scene_0_with_a_long_descriptive_name.nff";
  const std::size_t at = svg.find(">" + first + "<");
  BOOST_REQUIRE(at != std::string::npos);
  const std::size_t tag = svg.rfind("<text x=\"", at);
  BOOST_TEST(svg.substr(tag, at - tag).find("rotate(-35") != std::string::npos);
  const double x = std::stod(svg.substr(tag + 9)), y = std::stod(svg.substr(svg.find(" y=\"", tag) + 4));
  const double w = 7.0 * static_cast<double>(first.size());
  BOOST_TEST(x - 0.82 * w >= 0);                               // its left end inside the picture
  BOOST_TEST(y + 0.57 * w <= svg_attribute(svg, "height") - 20);  // and above the axis name
  const std::string level = plot("scene=a.nff,b.nff,c.nff");
  BOOST_TEST(level.find("rotate(") == std::string::npos);
  BOOST_TEST(level.find(">b.nff<") != std::string::npos);
}

// One factor at a time: the base point sets nothing, then each factor's values alone,
// linked axes together; the runs' arguments and names leave the unset axes out.
BOOST_AUTO_TEST_CASE(one_at_a_time_varies_each_factor_from_the_base) {
  std::vector<Axis> axes{parse_axis("t800.cycles.single.fp_mul=6,24"), parse_axis("spp=4")};
  for (Axis& a : parse_vary("link=ds link-rate=100e6", 2)) axes.push_back(a);
  const std::vector<Point> p = expand_one_at_a_time(axes);
  BOOST_REQUIRE(p.size() == 5u);  // base, 2 fp_mul, 1 spp, 1 linked pair
  BOOST_TEST((p[0].values == std::vector<std::string>{"", "", "", ""}));
  BOOST_TEST((p[1].values == std::vector<std::string>{"6", "", "", ""}));
  BOOST_TEST((p[2].values == std::vector<std::string>{"24", "", "", ""}));
  BOOST_TEST((p[3].values == std::vector<std::string>{"", "4", "", ""}));
  BOOST_TEST((p[4].values == std::vector<std::string>{"", "", "ds", "100e6"}));
  BOOST_TEST(point_arguments(axes, p[0]).empty());
  BOOST_TEST((point_arguments(axes, p[2]) == std::vector<std::string>{"--set", "t800.cycles.single.fp_mul=24"}));
  BOOST_TEST((point_arguments(axes, p[4]) == std::vector<std::string>{"--link", "ds", "--link-rate", "100e6"}));
  BOOST_TEST(point_label(axes, p[0]) == "base");
  BOOST_TEST(point_label(axes, p[4]) == "link=ds link-rate=100e6");
  BOOST_CHECK_THROW(expand_one_at_a_time({parse_axis("scene=a.nff,b.nff")}), std::invalid_argument);
  BOOST_CHECK_THROW(expand_one_at_a_time({parse_axis("link-rate=5e6"), parse_axis("link.rate=10e6")}),
                    std::invalid_argument);  // one setting, two axes
  BOOST_CHECK_THROW(expand_one_at_a_time({}), std::invalid_argument);
  BOOST_CHECK_THROW(expand_one_at_a_time({parse_axis("spp=1:20:1")}, 10), std::invalid_argument);
}

// xFACTOR values scale the machine file's value of the field; whole-number fields stay
// whole; what has no numeric base in the file, or is no machine field, is refused.
BOOST_AUTO_TEST_CASE(relative_values_scale_the_machine_file) {
  std::vector<Axis> axes{parse_axis("lbu.poll_seconds=x0.5,x2"), parse_axis("t800.cycles.single.branch=x0.5,*2,7"),
                         parse_axis("link-rate=x0.25")};
  BOOST_TEST(has_relative_values(axes));
  BOOST_TEST(!has_relative_values({parse_axis("spp=1:16:x2"), parse_axis("grid=2x2")}));  // a range, a grid
  const auto base = [](const std::string& f) -> std::optional<BaseValue> {
    if (f == "lbu.poll_seconds") return BaseValue{2e-3, false};
    if (f == "t800.cycles.single.branch") return BaseValue{3, true};
    if (f == "link.rate") return BaseValue{20e6, false};
    return std::nullopt;
  };
  resolve_relative_values(axes, base);
  using V = std::vector<std::string>;
  BOOST_TEST((axes[0].values == V{"0.001", "0.004"}));
  BOOST_TEST((axes[1].values == V{"2", "6", "7"}));  // 1.5 rounds to 2; a plain value stays
  BOOST_TEST((axes[2].values == V{"5000000"}));
  BOOST_TEST(!has_relative_values(axes));
  auto refused = [&](const std::string& spec) {
    std::vector<Axis> a{parse_axis(spec)};
    try {
      resolve_relative_values(a, base);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BOOST_TEST(refused("spp=x2").find("needs a machine field") != std::string::npos);
  BOOST_TEST(refused("grid=x2").find("needs a machine field") != std::string::npos);
  BOOST_TEST(refused("t800.clock_hz=x2").find("gives t800.clock_hz no number to scale") != std::string::npos);
  BOOST_TEST(refused("lbu.poll_seconds=x0").find("positive") != std::string::npos);
  BOOST_TEST(refused("lbu.poll_seconds=x-1").find("positive") != std::string::npos);
}

// The factor's value is what the run's stats say it used; the elasticity is the
// metric's relative change over the factor's, in logarithms.
BOOST_AUTO_TEST_CASE(sensitivity_against_the_base) {
  const nlohmann::json doc = nlohmann::json::parse(
      R"({"spp": 4, "machine": {"link": {"rate": 2e7, "protocol": "os"}, "t800": {"cycles": {"single": {"fp_mul": 12}}}}})");
  BOOST_TEST(factor_value(doc, parse_axis("t800.cycles.single.fp_mul=6")).value_or(-1) == 12.0);
  BOOST_TEST(factor_value(doc, parse_axis("link-rate=5e6")).value_or(-1) == 2e7);  // a shorthand's field
  BOOST_TEST(factor_value(doc, parse_axis("spp=2")).value_or(-1) == 4.0);          // a render option
  BOOST_TEST(!factor_value(doc, parse_axis("link=ds")).has_value());               // not a number
  BOOST_TEST(!factor_value(doc, parse_axis("grid=2x2")).has_value());              // two fields
  BOOST_TEST(!factor_value(doc, parse_axis("t800.clock_hz=1e6")).has_value());     // absent
  const Sensitivity twice = sensitivity(2.0, 4.0, 1.0, 2.0);  // proportional
  BOOST_TEST(twice.ratio == "2");
  BOOST_TEST(twice.elasticity == "1.000");
  BOOST_TEST(sensitivity(2.0, 1.0, 10.0, 40.0).elasticity == "-0.500");
  BOOST_TEST(sensitivity(2.0, 2.0, 10.0, 40.0).elasticity == "0.000");
  BOOST_TEST(sensitivity(2.0, 3.0, std::nullopt, 1.0).elasticity.empty());
  BOOST_TEST(sensitivity(2.0, 3.0, 1.0, 1.0).elasticity.empty());  // the factor did not change
  BOOST_TEST(sensitivity(2.0, 3.0, 1.0, 1.0).ratio == "1.5");
  BOOST_TEST(sensitivity(0.0, 3.0, 1.0, 2.0).ratio.empty());
}

// The table's two columns follow the metrics; the tornado draws a bar a point, the
// factor with the largest change first, each bar's sign by its side of the zero line.
BOOST_AUTO_TEST_CASE(a_one_at_a_time_table_and_tornado) {
  Table t;
  t.axes = {parse_axis("t800.cycles.single.fp_add=4,16"), parse_axis("t800.clock_hz=40e6")};
  t.metrics = {"simulated_seconds"};
  const auto points = expand_one_at_a_time(t.axes);
  const char* sim[] = {"1", "0.95", "1.1", "0.5"};
  std::vector<nlohmann::json> docs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Row r;
    r.point = points[i];
    r.metrics = {sim[i]};
    r.image = "same";
    t.rows.push_back(r);
    // What each run's stats say it used: the machine file's 8 cycles and 20 MHz but where set.
    const double add = i == 1 ? 4 : i == 2 ? 16 : 8, clock = i == 3 ? 40e6 : 20e6;
    docs.push_back({{"machine", {{"t800", {{"clock_hz", clock}, {"cycles", {{"single", {{"fp_add", add}}}}}}}}}});
  }
  std::vector<const nlohmann::json*> doc_of{&docs[0], &docs[1], nullptr, &docs[3]};  // point 3 without stats
  fill_sensitivity(t, "simulated_seconds", doc_of);
  BOOST_TEST(t.sensitivity_metric == "simulated_seconds");
  BOOST_TEST(t.rows[1].elasticity == "0.074");  // ln 0.95 / ln 0.5
  BOOST_TEST(t.rows[2].vs_base == "1.1");
  BOOST_TEST(t.rows[2].elasticity.empty());     // its factor's value unknown
  const std::string csv = to_csv(t);
  BOOST_TEST(csv.find("point,t800.cycles.single.fp_add,t800.clock_hz,simulated_seconds,simulated_seconds/base,"
                      "elasticity,image,status,") == 0u);
  BOOST_TEST(csv.find("\n1,,,1,,,same,ok,") != std::string::npos);
  BOOST_TEST(csv.find("\n4,,40e6,0.5,0.5,-1.000,same,ok,") != std::string::npos);
  const std::string svg = to_tornado_svg(t, "simulated_seconds");
  const std::size_t clock = svg.find(">t800.clock_hz=40e6<"), low = svg.find(">t800.cycles.single.fp_add=4<"),
                    high = svg.find(">t800.cycles.single.fp_add=16<");
  BOOST_REQUIRE(clock != std::string::npos);
  BOOST_REQUIRE(low != std::string::npos);
  BOOST_REQUIRE(high != std::string::npos);
  BOOST_TEST(clock < low);  // -50 % before the fp_add factor's +10 %
  BOOST_TEST(low < high);   // a factor's values in their order
  BOOST_TEST(svg.find(">-50 %<") != std::string::npos);
  BOOST_TEST(svg.find(">+10 %<") != std::string::npos);
  BOOST_TEST(svg.find(">-5 %<") != std::string::npos);
  std::size_t bars = 0;
  for (std::size_t at = 0; (at = svg.find("<rect x=", at)) != std::string::npos; ++at) ++bars;
  BOOST_TEST(bars == 3u);  // the base point has none
  BOOST_TEST(svg.find("(base 1)") != std::string::npos);
  // The same ranking as text: the clock (-50 %) first, then fp_add's two values in order.
  const std::vector<FactorChanges> ranked = ranked_changes(t, "simulated_seconds");
  BOOST_REQUIRE(ranked.size() == 2u);
  BOOST_TEST(ranked[0].name == "t800.clock_hz");
  BOOST_TEST(ranked[1].points.size() == 2u);
  BOOST_TEST(ranked[1].largest == 10.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(ranking_text(t, "simulated_seconds") ==
             "base simulated_seconds 1; the factors by the larger change of it:\n"
             "t800.clock_hz                40e6: -50.00 % (elasticity -1.000)\n"
             "t800.cycles.single.fp_add    4: -5.00 % (elasticity 0.074)  16: +10.00 % (elasticity -)\n");
}
