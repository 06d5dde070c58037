#include "render/settings.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <CLI/CLI.hpp>

#include "scene/scene.h"

namespace transray::render {

const char* precision_name(Precision p) { return p == Precision::single_ ? "float" : "double"; }

namespace {
// "WxH" with both positive.
bool parse_resolution(const std::string& text, int& w, int& h) {
  auto x = text.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 == text.size()) return false;
  try {
    std::size_t a = 0, b = 0;
    long lw = std::stol(text.substr(0, x), &a);
    long lh = std::stol(text.substr(x + 1), &b);
    if (a != x || b != text.size() - x - 1) return false;
    if (lw < 1 || lh < 1 || lw > 65536 || lh > 65536) return false;
    w = static_cast<int>(lw);
    h = static_cast<int>(lh);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// "N" (every axis) or "XxYxZ", each in 1..256.
bool parse_subregions(const std::string& text, int (&out)[3]) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i)
    if (i == text.size() || text[i] == 'x' || text[i] == 'X') {
      parts.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  if (parts.size() != 1 && parts.size() != 3) return false;
  int v[3];
  for (std::size_t a = 0; a < parts.size(); ++a) {
    const std::string& p = parts[a];
    const bool digits = std::all_of(p.begin(), p.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
    if (p.empty() || p.size() > 3 || !digits) return false;
    v[a] = std::stoi(p);
    if (v[a] < 1 || v[a] > 256) return false;
  }
  for (int a = 0; a < 3; ++a) out[a] = v[parts.size() == 1 ? 0 : a];
  return true;
}
}  // namespace

void add_render_options(CLI::App& app, RenderSettings& s) {
  app.add_option("SCENE", s.scene_path, "NFF scene file")->required();
  app.add_flag("--native", s.native, "render on the host (the reference renderer)");
  app.add_option("--out", s.out_path, "PNG image to write (default: <scene>.png)");
  app.add_option("--stats", s.stats_path, "JSON statistics to write");
  app.add_option_function<std::string>(
         "--precision",
         [&s](const std::string& v) {
           s.precision = v == "double" ? Precision::double_ : Precision::single_;
         },
         "real type of the geometry: float (default) or double")
      ->check(CLI::IsMember({"float", "double"}));
  app.add_option_function<int>(
         "--spp", [&s](int v) { s.spp = v; s.spp_given = true; },
         "samples per pixel (1 = pixel centre; more are jittered)")
      ->check(CLI::Range(1, 4096));
  app.add_option_function<int>(
         "--depth", [&s](int v) { s.depth = v; s.depth_given = true; },
         "recursion depth limit, eye ray = 1 (default 5)")
      ->check(CLI::Range(1, 64));
  app.add_option_function<std::string>(
         "--resolution",
         [&s](const std::string& v) {
           if (!parse_resolution(v, s.width, s.height))
             throw CLI::ValidationError("--resolution", "expected WxH with W, H in 1..65536, got '" + v + "'");
           s.resolution_given = true;
         },
         "image size WxH (default: the scene's)");
  app.add_option("--threads", s.threads, "host threads (the image does not depend on it)")
      ->check(CLI::Range(1, 256));
  app.add_option("--seed", s.seed, "seed mixed into the per-pixel sample jitter");
  app.add_option("--grid-density", s.grid_density, "grid cells per primitive (tuning)")
      ->check(CLI::Range(0.01, 1000.0));
  app.add_option("--grid-max-axis", s.grid_max_axis, "grid cells per axis at most (tuning)")
      ->check(CLI::Range(1, 1024));
  app.add_option_function<std::string>(
         "--subregions",
         [&s](const std::string& v) {
           if (!parse_subregions(v, s.grid_subregions))
             throw CLI::ValidationError("--subregions", "expected N or XxYxZ with each in 1..256, got '" + v + "'");
         },
         "sub-region division of the grid, N or XxYxZ (default 8): the machine's regions are made of them, so "
         "a big machine wants at least its grid along each axis; the native run takes the same");
  app.add_flag("--no-globals", s.grid_no_globals,
               "keep huge primitives in the grid too (tuning; same image)");
  app.add_flag("--no-eye-coverage{false}", s.eye_coverage,
               "walk every eye ray through the grid, even where no non-empty cell can be met "
               "(same image, ray counts and tests; only the walk's own counters change)");
  app.add_flag("--no-skip{false}", s.empty_space_skipping,
               "walk the grid's empty cells one by one, without its skip table (same image and "
               "every ray statistic; only slower)");
  app.add_option_function<std::string>(
         "--shadow-cache",
         [&s](const std::string& v) {
           s.shadow_cache = v == "on" ? ShadowCacheUse::on : v == "origin" ? ShadowCacheUse::origin : ShadowCacheUse::off;
         },
         "on: each thread or processor first tests the last blocker of a shadow ray towards the same "
         "light (same image and ray counts; fewer or more tests, which then depend on the order rays came "
         "in); on the machine every worker the ray crosses looks in its own; origin: only the first one; "
         "off (default)")
      ->check(CLI::IsMember({"on", "origin", "off"}));
  app.add_flag("--spd", s.spd,
               "SPD benchmark procedure: 512x512, rays through pixel corners, depth 5");
}

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;  // a scene read from memory (tests) has no path
  std::error_code ea, eb;
  const auto pa = std::filesystem::absolute(a, ea).lexically_normal();
  const auto pb = std::filesystem::absolute(b, eb).lexically_normal();
  return !ea && !eb && pa == pb;
}

void resolve(RenderSettings& s, const scene::Scene& scene) {
  if (s.spd) {
    if (s.spp_given && s.spp != 1)
      throw std::invalid_argument("--spp: the SPD procedure shoots one ray per pixel corner");
    s.spp = 1;
    if (!s.resolution_given) s.width = s.height = 512;
    if (!s.depth_given) s.depth = 5;
  } else if (!s.resolution_given) {
    s.width = scene.camera.xres;
    s.height = scene.camera.yres;
  }
  if (s.width < 1 || s.height < 1) throw std::invalid_argument("resolution: must be positive");
  if (s.out_path.empty()) {
    s.out_path = std::filesystem::path(s.scene_path).stem().string() + ".png";
    if (s.out_path == ".png") s.out_path = "render.png";
  }
  // One file for both would keep only whichever was written last.
  if (!s.stats_path.empty() && same_file(s.out_path, s.stats_path))
    throw std::invalid_argument("--out and --stats name the same file, '" + s.stats_path + "'");
  if (same_file(s.out_path, s.scene_path) || (!s.stats_path.empty() && same_file(s.stats_path, s.scene_path)))
    throw std::invalid_argument("an output would overwrite the scene file");
}

double light_intensity(std::size_t lights) {
  if (lights == 0) return 0;
  const double l = static_cast<double>(lights);
  return std::sqrt(l) / (2 * l);
}

}  // namespace transray::render
