// numerics_study: the image-accuracy half of the accuracy-versus-time study
// (scripts/study drives it; docs/accuracy.md shows its tables).  Not a test: it
// measures and writes CSV.
//
//   numerics_study --out DIR [--res N] [--ref-spp N] [--spps 1,4,16] [--depths 1,2,3,4,5]
//                  [--clock-mhz 20] SCENE.nff...
//
// For every scene, at N x N pixels:
//   reference   double, --ref-spp jittered samples (seed 1: independent of the runs),
//               depth 5;
//   precision   float and double at 1 spp, depth 5: PSNR and visibly different pixels
//               against the reference and float against double (the precision effect
//               alone), next to the cost;
//   spp sweep   float and double at each --spps (seed 0);
//   depth sweep float and double at each --depths, 1 spp.
// Cost: simulated T800 time = hw::t800::price(cycle table, stats.ops, precision) at the
// clock (one T800 doing the whole frame; the op counts are the renderer's own, exactly
// those the firmware charges), and the host's trace CPU time.
//
// Output: DIR/precision.csv, DIR/spp.csv, DIR/depth.csv.  Exit 2 for bad arguments or a
// scene that does not load.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/native_renderer.h"
#include "render/settings.h"
#include "scene/nff_reader.h"
#include "t800/t800_params.h"
#include "numerics_util.h"  // the tests' speckle rule (compare, Tolerance)

using namespace transray;

namespace {

struct Image {
  std::vector<double> lin;     // linear, clamped to [0, 1]
  std::vector<std::uint8_t> rgb8;
  int res = 0;
};

struct Run {
  Image img;
  render::RenderReport report;
  std::uint64_t cycles = 0;
  double t800_seconds = 0;
};

struct Options {
  std::string out;
  int res = 128;
  int ref_spp = 32;
  std::vector<int> spps{1, 4, 16};
  std::vector<int> depths{1, 2, 3, 4, 5};
  unsigned clock_mhz = 20;
  std::vector<std::string> scenes;
};

std::vector<int> parse_list(const std::string& s, const char* what) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long x = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end || x < 1 || x > 4096)
      throw std::invalid_argument(std::string(what) + ": expected a comma-separated list of positive integers, got '" + s + "'");
    v.push_back(static_cast<int>(x));
  }
  if (v.empty()) throw std::invalid_argument(std::string(what) + ": empty list");
  return v;
}

int parse_int(const std::string& s, const char* what, int lo, int hi) {
  char* end = nullptr;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || x < lo || x > hi)
    throw std::invalid_argument(std::string(what) + ": expected an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got '" + s + "'");
  return static_cast<int>(x);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + ": expected a value");
      return argv[++i];
    };
    if (a == "--out") o.out = value();
    else if (a == "--res") o.res = parse_int(value(), "--res", 4, 4096);
    else if (a == "--ref-spp") o.ref_spp = parse_int(value(), "--ref-spp", 1, 4096);
    else if (a == "--spps") o.spps = parse_list(value(), "--spps");
    else if (a == "--depths") o.depths = parse_list(value(), "--depths");
    else if (a == "--clock-mhz") o.clock_mhz = static_cast<unsigned>(parse_int(value(), "--clock-mhz", 1, 1000));
    else if (!a.empty() && a[0] == '-') throw std::invalid_argument(a + ": unknown option");
    else o.scenes.push_back(a);
  }
  if (o.out.empty()) throw std::invalid_argument("--out: required");
  if (o.scenes.empty()) throw std::invalid_argument("expected at least one SCENE.nff");
  return o;
}

struct Pricing {
  hw::t800::Params params;
  hw::t800::CycleTable table;
  double cycle_seconds;
};

Run render_run(const scene::Scene& sc, const std::string& path, int res, render::Precision p, int spp,
               int depth, std::uint64_t seed, const Pricing& pr) {
  render::RenderSettings s;
  s.scene_path = path;
  s.out_path = "unused.png";
  s.width = s.height = res;
  s.resolution_given = true;
  s.precision = p;
  s.spp = spp;
  s.spp_given = true;
  s.depth = depth;
  s.depth_given = true;
  s.seed = seed;
  render::resolve(s, sc);
  render::RenderResult r = render::render_native(sc, s);
  Run run;
  run.img.lin = r.film.resolve_linear();
  for (double& v : run.img.lin) v = std::clamp(v, 0.0, 1.0);
  run.img.rgb8 = r.film.resolve_rgb8();
  run.img.res = res;
  run.report = r.report;
  const runtime::Precision rp =
      p == render::Precision::single_ ? runtime::Precision::single_length : runtime::Precision::double_length;
  run.cycles = hw::t800::price(pr.table, r.report.stats.ops, rp);
  run.t800_seconds = static_cast<double>(run.cycles) * pr.cycle_seconds;
  return run;
}

// PSNR (dB) of b against a over linear [0, 1] channel values; +inf when equal.
double psnr(const Image& a, const Image& b) {
  double se = 0;
  for (std::size_t i = 0; i < a.lin.size(); ++i) {
    const double d = a.lin[i] - b.lin[i];
    se += d * d;
  }
  const double mse = se / static_cast<double>(a.lin.size());
  return mse > 0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}

// Fraction of pixels that differ VISIBLY: some channel differs by more than 2/255 in
// the 8-bit image.
constexpr int visible_steps = 2;
double visible_fraction(const Image& a, const Image& b) {
  std::size_t n = 0, px = a.rgb8.size() / 3;
  for (std::size_t i = 0; i < px; ++i) {
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.rgb8[3 * i + c]) - int(b.rgb8[3 * i + c])));
    n += d > visible_steps;
  }
  return static_cast<double>(n) / static_cast<double>(px);
}

// Float-vs-double pixels that break the tb/numerics rule (numerics_scale_test): a
// differing pixel where the double image is smooth, or far outside its neighbourhood.
// "off-edge/outliers-on-edges".
std::string speckles(const Image& dbl, const Image& flt) {
  const tb::numerics::Image8 a{dbl.res, dbl.res, dbl.rgb8}, b{flt.res, flt.res, flt.rgb8};
  const tb::numerics::Comparison c = tb::numerics::compare(a, b);
  return std::to_string(c.off_edge) + "/" + std::to_string(c.speckles - c.off_edge);
}

std::string fmt(double v, int prec = 4) {
  if (std::isinf(v)) return "inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", prec, v);
  return buf;
}

std::string stem(const std::string& path) {
  std::string s = path.substr(path.find_last_of('/') + 1);
  const auto dot = s.rfind('.');
  return dot == std::string::npos ? s : s.substr(0, dot);
}

std::ofstream open_csv(const std::string& path, const std::string& header) {
  std::ofstream f(path + ".tmp");
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << header << "\n";
  return f;
}
void close_csv(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f || std::rename((path + ".tmp").c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": cannot write");
}

const char* pname(render::Precision p) { return render::precision_name(p); }

}  // namespace

extern "C" int sc_main(int argc, char** argv) {  // SystemC calls it (extern "C")
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::cerr << "numerics_study: " << e.what() << "\n";
    return 2;
  }
  Pricing pr;
  pr.params.clock_mhz = o.clock_mhz;
  hw::t800::validate(pr.params);
  pr.table = hw::t800::cycle_table(pr.params);
  pr.cycle_seconds = static_cast<double>(hw::t800::cycle_ps(pr.params)) * 1e-12;

  std::vector<scene::Scene> scenes;
  for (const std::string& path : o.scenes) {
    try {
      scenes.push_back(scene::read_nff_file(path));
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 2;
    }
  }
  const std::string f_prec = o.out + "/precision.csv", f_spp = o.out + "/spp.csv", f_depth = o.out + "/depth.csv";
  try {
    std::ofstream prec = open_csv(
        f_prec,
        "scene,primitives,res,precision,spp,depth,rays,psnr_vs_ref_db,visible_vs_ref,psnr_vs_double_db,"
        "visible_vs_double,speckles_vs_double_off_edge/on_edge,t800_cycles,t800_seconds,t800_us_per_ray,host_cpu_seconds,host_us_per_ray,ref_spp");
    std::ofstream spp = open_csv(f_spp, "scene,precision,spp,rays,psnr_vs_ref_db,visible_vs_ref,t800_seconds,host_cpu_seconds");
    std::ofstream dep = open_csv(f_depth, "scene,precision,depth,rays,psnr_vs_ref_db,visible_vs_ref,t800_seconds,host_cpu_seconds");
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      const scene::Scene& sc = scenes[k];
      const std::string& path = o.scenes[k];
      const std::string name = stem(path);
      std::fprintf(stderr, "study: %s (%zu primitives) at %dx%d: reference %d spp ...\n", name.c_str(),
                   sc.primitive_count(), o.res, o.res, o.ref_spp);
      const Run ref = render_run(sc, path, o.res, render::Precision::double_, o.ref_spp, 5, 1, pr);
      Run one[2];
      for (int pi = 0; pi < 2; ++pi)
        one[pi] = render_run(sc, path, o.res, pi ? render::Precision::double_ : render::Precision::single_, 1, 5, 0, pr);
      for (int pi = 0; pi < 2; ++pi) {
        const Run& r = one[pi];
        const double rays = static_cast<double>(r.report.stats.total_rays());
        prec << name << "," << sc.primitive_count() << "," << o.res << "," << (pi ? "double" : "float") << ",1,5,"
             << r.report.stats.total_rays() << "," << fmt(psnr(ref.img, r.img)) << ","
             << fmt(visible_fraction(ref.img, r.img)) << "," << fmt(psnr(one[1].img, r.img)) << ","
             << fmt(visible_fraction(one[1].img, r.img)) << "," << speckles(one[1].img, r.img) << "," << r.cycles << "," << fmt(r.t800_seconds) << ","
             << fmt(r.t800_seconds / rays * 1e6) << "," << fmt(r.report.trace_cpu_seconds) << ","
             << fmt(r.report.trace_cpu_seconds / rays * 1e6) << "," << o.ref_spp << "\n";
      }
      for (int pi = 0; pi < 2; ++pi) {
        const render::Precision p = pi ? render::Precision::double_ : render::Precision::single_;
        for (int n : o.spps) {
          const Run r = n == 1 ? one[pi] : render_run(sc, path, o.res, p, n, 5, 0, pr);
          spp << name << "," << pname(p) << "," << n << "," << r.report.stats.total_rays() << ","
              << fmt(psnr(ref.img, r.img)) << "," << fmt(visible_fraction(ref.img, r.img)) << ","
              << fmt(r.t800_seconds) << "," << fmt(r.report.trace_cpu_seconds) << "\n";
        }
        for (int d : o.depths) {
          const Run r = d == 5 ? one[pi] : render_run(sc, path, o.res, p, 1, d, 0, pr);
          dep << name << "," << pname(p) << "," << d << "," << r.report.stats.total_rays() << ","
              << fmt(psnr(ref.img, r.img)) << "," << fmt(visible_fraction(ref.img, r.img)) << ","
              << fmt(r.t800_seconds) << "," << fmt(r.report.trace_cpu_seconds) << "\n";
        }
      }
      std::fprintf(stderr, "study: %s float PSNR %s dB vs ref, %s dB vs double; T800 %.3f s float, %.3f s double\n",
                   name.c_str(), fmt(psnr(ref.img, one[0].img)).c_str(), fmt(psnr(one[1].img, one[0].img)).c_str(),
                   one[0].t800_seconds, one[1].t800_seconds);
    }
    close_csv(prec, f_prec);
    close_csv(spp, f_spp);
    close_csv(dep, f_depth);
  } catch (const std::exception& e) {
    std::cerr << "numerics_study: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
