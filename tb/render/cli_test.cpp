#define BOOST_TEST_MODULE render_cli
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "common/source_dir.h"
#include "render/output.h"

namespace fs = std::filesystem;
namespace tb = transray::tb;

namespace {
// A fresh empty folder per test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("transray_render_cli_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(counter()++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::size_t entries() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

int run(const std::string& args, std::string* err = nullptr, const fs::path& errfile = {}) {
  std::string cmd = std::string(TRANSRAY_BIN) + " render " + args;
  if (!errfile.empty()) cmd += " 2> " + errfile.string() + " > /dev/null";
  const int st = std::system(cmd.c_str());
  if (err && !errfile.empty()) {
    std::ifstream is(errfile);
    std::stringstream ss;
    ss << is.rdbuf();
    *err = ss.str();
    fs::remove(errfile);
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// `transray render ARGS` into d as NAME.png and NAME.json, which must succeed: the image's
// bytes and the stats (both empty if it did not).
struct Rendered {
  std::vector<std::uint8_t> image;
  nlohmann::json stats;
};
Rendered render_into(const TempDir& d, const std::string& name, const std::string& args) {
  const fs::path png = d.path / (name + ".png"), js = d.path / (name + ".json");
  BOOST_TEST(run(args + " --out " + png.string() + " --stats " + js.string() + " > /dev/null") == 0, args);
  Rendered r;
  if (!fs::exists(png) || !fs::exists(js)) return r;
  int w = 0, h = 0;
  r.image = transray::render::read_png(png.string(), w, h);
  std::ifstream is(js);
  r.stats = nlohmann::json::parse(is);
  return r;
}
}  // namespace

BOOST_AUTO_TEST_CASE(bad_scene_exits_2_with_location_and_writes_nothing) {
  TempDir d;
  const fs::path scene = d.path / "bad.nff";
  {
    std::ofstream os(scene);
    os << "v\nfrom 0 0 0\nat 0 0 -1\nup 0 1 0\nangle 45\nhither 1\nresolution 8 8\ns 0 0 -5 oops\n";
  }
  std::string err;
  const fs::path errfile = fs::temp_directory_path() / ("transray_cli_err_" + std::to_string(::getpid()));
  const int rc = run(scene.string() + " --out " + (d.path / "o.png").string() + " --stats " +
                         (d.path / "o.json").string(),
                     &err, errfile);
  BOOST_TEST(rc == 2);
  BOOST_TEST(err.find("bad.nff:8:") != std::string::npos);
  BOOST_TEST(d.entries() == 1u);  // only the scene itself
}

BOOST_AUTO_TEST_CASE(missing_scene_and_bad_options_exit_2) {
  TempDir d;
  const fs::path errfile = fs::temp_directory_path() / ("transray_cli_err2_" + std::to_string(::getpid()));
  std::string err;
  BOOST_TEST(run((d.path / "nope.nff").string() + " --out " + (d.path / "o.png").string(), &err, errfile) == 2);
  const std::string good = tb::spd_dir() + "/tetra-s2.nff --out " + (d.path / "o.png").string();
  BOOST_TEST(run(good + " --precision half", &err, errfile) == 2);
  BOOST_TEST(run(good + " --resolution 0x8", &err, errfile) == 2);
  BOOST_TEST(run(good + " --resolution 8by8", &err, errfile) == 2);
  BOOST_TEST(run(good + " --spp 0", &err, errfile) == 2);
  BOOST_TEST(run(good + " --spd --spp 4", &err, errfile) == 2);
  for (const char* bad : {"0", "4x4", "4x4x0", "257", "2x2x2x2", "x", "8y8y8"}) {
    BOOST_TEST(run(good + " --subregions " + bad, &err, errfile) == 2);
    BOOST_TEST(err.find("--subregions: expected N or XxYxZ") != std::string::npos);
  }
  BOOST_TEST(d.entries() == 0u);
}

// --subregions sets the grid's sub-region division (every axis, or each), clipped to the
// cells an axis has; the image stays the native one (sub-regions only reset the mailbox).
BOOST_AUTO_TEST_CASE(subregions_option_sets_the_division) {
  TempDir d;
  const std::string base = tb::spd_dir() + "/tetra-s2.nff --resolution 24x24";
  const Rendered ra = render_into(d, "a", base), rb = render_into(d, "b", base + " --subregions 2x3x1"),
                 rc = render_into(d, "c", base + " --subregions 4");
  const nlohmann::json &a = ra.stats, &b = rb.stats, &c = rc.stats;
  BOOST_TEST(a["grid"]["subregions"] == nlohmann::json::array({6, 6, 6}));  // 8, clipped to 6 cells an axis
  BOOST_TEST(b["grid"]["subregions"] == nlohmann::json::array({2, 3, 1}));
  BOOST_TEST(c["grid"]["subregions"] == nlohmann::json::array({4, 4, 4}));
  BOOST_TEST(!ra.image.empty());
  BOOST_TEST((rb.image == ra.image));
  BOOST_TEST((rc.image == ra.image));
  BOOST_TEST(a["rays"] == b["rays"]);
}

// A machine option on a native render is refused, not ignored: without --arch (or with
// --native) the frame would be the same whatever it said.
BOOST_AUTO_TEST_CASE(machine_options_on_a_native_render_exit_2) {
  TempDir d;
  const fs::path errfile = fs::temp_directory_path() / ("transray_cli_err3_" + std::to_string(::getpid()));
  std::string err;
  const std::string good = tb::spd_dir() + "/tetra-s2.nff --resolution 8x8 --out " + (d.path / "o.png").string();
  BOOST_TEST(run(good + " --grid 2x2", &err, errfile) == 2);
  BOOST_TEST(err.find("--grid is an option of the simulated machine, but this render is native (no --arch FILE)") !=
             std::string::npos);
  BOOST_TEST(run(good + " --set link.rate=10e6", &err, errfile) == 2);
  BOOST_TEST(err.find("--set is an option") != std::string::npos);
  const std::string arch = " --arch " + tb::source_dir() + "/hw/configs/grid2x2.json";
  BOOST_TEST(run(good + arch + " --native --stall-limit 5", &err, errfile) == 2);
  BOOST_TEST(err.find("--stall-limit is an option of the simulated machine, but this render is native (--native)") !=
             std::string::npos);
  BOOST_TEST(run(good + " --vcd " + (d.path / "w.vcd").string(), &err, errfile) == 2);
  BOOST_TEST(d.entries() == 0u);
  // --native with --arch alone is the native render (the switch between the two).
  BOOST_TEST(run(good + arch + " --native", &err, errfile) == 0);
  BOOST_TEST(fs::exists(d.path / "o.png"));
}

BOOST_AUTO_TEST_CASE(render_writes_png_and_stats) {
  TempDir d;
  const fs::path png = d.path / "t.png", json = d.path / "t.json";
  const std::string args = tb::spd_dir() + "/tetra-s2.nff --resolution 16x12 --out " + png.string() +
                           " --stats " + json.string() + " --precision double --threads 2";
  BOOST_TEST(run(args + " > /dev/null") == 0);
  int w = 0, h = 0;
  const auto rgb = transray::render::read_png(png.string(), w, h);
  BOOST_TEST(w == 16);
  BOOST_TEST(h == 12);
  BOOST_TEST(rgb.size() == 16u * 12u * 3u);
  std::ifstream is(json);
  const nlohmann::json j = nlohmann::json::parse(is);
  BOOST_TEST(j["rays"]["eye"].get<int>() == 16 * 12);
  for (const char* k : {"eye_hits", "shadow", "shadow_blocked", "reflected", "reflected_hits", "refracted",
                        "refracted_hits"})
    BOOST_TEST(j["rays"].contains(k));
  for (const char* k : {"intersection_tests", "preprocess_seconds", "trace_seconds", "effects", "grid",
                        "primitives", "ops", "precision", "threads"})
    BOOST_TEST(j.contains(k));
  BOOST_TEST(j["precision"].get<std::string>() == "double");
  BOOST_TEST(j["effects"]["refraction"].get<bool>() == false);
  BOOST_TEST(j["effects"]["supersampling"].get<bool>() == false);
  BOOST_TEST(j["ops"]["fp_mul"].get<std::uint64_t>() > 0u);
  // Provenance: the project version and a commit (or "unknown" outside a checkout).
  BOOST_TEST(j["build"]["version"].get<std::string>() == "0.1");
  BOOST_TEST(!j["build"]["commit"].get<std::string>().empty());
  BOOST_TEST(d.entries() == 2u);  // no temporary files left behind
}

BOOST_AUTO_TEST_CASE(no_eye_coverage_flag_keeps_the_image_and_walks_every_eye_ray) {
  TempDir d;
  const std::string base = tb::spd_dir() + "/tetra-s2.nff --resolution 48x40";
  const Rendered ra = render_into(d, "a", base), rb = render_into(d, "b", base + " --no-eye-coverage");
  const nlohmann::json &a = ra.stats, &b = rb.stats;
  BOOST_TEST(!ra.image.empty());
  BOOST_TEST((ra.image == rb.image));
  BOOST_TEST(a["rays"] == b["rays"]);
  BOOST_TEST(a["intersection_tests"] == b["intersection_tests"]);
  BOOST_TEST(a["kernel"]["eye_culled"].get<std::uint64_t>() > 0u);
  BOOST_TEST(b["kernel"]["eye_culled"].get<std::uint64_t>() == 0u);
  BOOST_TEST(b["kernel"]["coverage_checks"].get<std::uint64_t>() == 0u);
  BOOST_TEST(a["cells_visited"].get<std::uint64_t>() < b["cells_visited"].get<std::uint64_t>());
}

// --shadow-cache on: the same image and ray counts, the cache's figures in the stats;
// a value other than on or off is refused naming the option.
BOOST_AUTO_TEST_CASE(shadow_cache_option_keeps_the_image_and_reports_the_cache) {
  TempDir d;
  const std::string base = tb::spd_dir() + "/balls-s1.nff --resolution 40x40";
  const Rendered ra = render_into(d, "a", base), rb = render_into(d, "b", base + " --shadow-cache on");
  const nlohmann::json &a = ra.stats, &b = rb.stats;
  BOOST_TEST(!ra.image.empty());
  BOOST_TEST((ra.image == rb.image));
  BOOST_TEST(a["rays"] == b["rays"]);
  BOOST_TEST(a["shadow_cache"]["enabled"] == false);
  BOOST_TEST(a["shadow_cache"]["lookups"] == 0);
  BOOST_TEST(b["shadow_cache"]["enabled"] == true);
  BOOST_TEST(b["shadow_cache"]["use"] == "on");
  const auto hits = b["shadow_cache"]["hits"].get<std::uint64_t>();
  const auto lookups = b["shadow_cache"]["lookups"].get<std::uint64_t>();
  BOOST_TEST(hits > 0u);
  BOOST_TEST(b["shadow_cache"]["hit_ratio"].get<double>() == static_cast<double>(hits) / static_cast<double>(lookups));
  BOOST_TEST(b["cells_visited"].get<std::uint64_t>() < a["cells_visited"].get<std::uint64_t>());
  std::string err;
  BOOST_TEST(run(base + " --out " + (d.path / "c.png").string() + " --shadow-cache yes", &err, d.path / "err.txt") == 2);
  BOOST_TEST(err.find("--shadow-cache") != std::string::npos);
  BOOST_TEST(!fs::exists(d.path / "c.png"));
}

BOOST_AUTO_TEST_CASE(unwritable_output_exits_1_without_leftovers) {
  TempDir d;
  const fs::path errfile = fs::temp_directory_path() / ("transray_cli_err3_" + std::to_string(::getpid()));
  std::string err;
  const int rc = run(tb::spd_dir() + "/tetra-s2.nff --resolution 8x8 --out " + (d.path / "no/such/dir/o.png").string(),
                     &err, errfile);
  BOOST_TEST(rc == 1);
  BOOST_TEST(err.find("o.png") != std::string::npos);
  BOOST_TEST(d.entries() == 0u);
}

// The image and the statistics land together or not at all: a --stats that cannot be
// written left the PNG behind until the sixteenth session.
BOOST_AUTO_TEST_CASE(unwritable_stats_leaves_no_image) {
  TempDir d;
  const fs::path errfile = fs::temp_directory_path() / ("transray_cli_err4_" + std::to_string(::getpid()));
  std::string err;
  const int rc = run(tb::spd_dir() + "/tetra-s2.nff --resolution 8x8 --out " + (d.path / "o.png").string() +
                         " --stats " + (d.path / "no/such/dir/s.json").string(),
                     &err, errfile);
  BOOST_TEST(rc == 1);
  BOOST_TEST(err.find("s.json") != std::string::npos, err);
  BOOST_TEST(d.entries() == 0u);
  // A --stats that is a folder: refused before either file is renamed into place.
  fs::create_directory(d.path / "s.json");
  BOOST_TEST(run(tb::spd_dir() + "/tetra-s2.nff --resolution 8x8 --out " + (d.path / "o.png").string() + " --stats " +
                     (d.path / "s.json").string(),
                 &err, errfile) == 1);
  BOOST_TEST(err.find("is a directory") != std::string::npos, err);
  BOOST_TEST(d.entries() == 1u);  // the folder only
}

BOOST_AUTO_TEST_CASE(outputs_that_would_collide_exit_2) {
  TempDir d;
  const fs::path errfile = fs::temp_directory_path() / ("transray_cli_err5_" + std::to_string(::getpid()));
  std::string err;
  const std::string o = (d.path / "x").string();
  BOOST_TEST(run(tb::spd_dir() + "/tetra-s2.nff --resolution 8x8 --out " + o + " --stats " + d.path.string() + "/./x",
                 &err, errfile) == 2);
  BOOST_TEST(err.find("--out and --stats name the same file") != std::string::npos, err);
  BOOST_TEST(d.entries() == 0u);
  fs::copy_file(tb::spd_dir() + "/tetra-s2.nff", d.path / "s.nff");
  BOOST_TEST(run((d.path / "s.nff").string() + " --resolution 8x8 --out " + (d.path / "o.png").string() + " --stats " +
                     (d.path / "s.nff").string(),
                 &err, errfile) == 2);
  BOOST_TEST(err.find("would overwrite the scene file") != std::string::npos, err);
  BOOST_TEST(d.entries() == 1u);  // the scene, untouched
}
