#pragma once
// What a render is asked to do, independent of where it runs (native host renderer or
// the simulated machine).  The command line fills it (add_render_options); resolve()
// applies the scene's defaults and the SPD procedure, after which every driver reads
// the same numbers.
#include <cstdint>
#include <string>

#include "render/shadow_cache.h"

namespace CLI {
class App;
}

namespace transray::scene {
struct Scene;
}

namespace transray::render {

enum class Precision { single_, double_ };
const char* precision_name(Precision p);  // "float" / "double"

struct RenderSettings {
  std::string scene_path;
  std::string out_path;    // PNG; empty -> "<scene stem>.png" (resolve())
  std::string stats_path;  // JSON; empty -> none
  Precision precision = Precision::single_;
  int spp = 1;             // samples per pixel; 1 = pixel centre, >1 = jittered
  int depth = 5;           // recursion limit, eye ray = depth 1
  int width = 0, height = 0;  // 0 = the scene's resolution
  int threads = 1;
  std::uint64_t seed = 0;  // mixed into the jitter hash (spp > 1 only)
  bool spd = false;        // SPD benchmark procedure (corner rays, 512x512, depth 5)
  bool native = false;     // --native: force the host renderer
  // Grid tuning (accel::GridOptions); <= 0 keeps the renderer's default.
  double grid_density = 0;    // cells per primitive (Woo)
  int grid_max_axis = 0;      // cells per axis at most
  // Sub-region division per axis (accel::GridOptions::subregions); 0 keeps the default
  // 8x8x8.  The machine's regions are made of sub-regions, so it must be set the same
  // for the native reference run; on a big machine it should be at least the processor
  // grid along each axis (docs/accel.md 4).
  int grid_subregions[3] = {0, 0, 0};
  bool grid_no_globals = false;  // put every primitive into the grid (database.h)
  bool eye_coverage = true;      // cull eye rays that cannot meet a non-empty cell (eye_coverage.h)
  bool empty_space_skipping = true;  // cross empty boxes of the grid by its skip table (accel/skip.h)
  // --shadow-cache on|origin: each thread or processor keeps the last blocker per light
  // (shadow_cache.h).  Same image and ray counts; the tests then depend on the order.
  ShadowCacheUse shadow_cache = ShadowCacheUse::off;
  // Set by the command line parser so resolve() knows which values were given.
  bool depth_given = false, resolution_given = false, spp_given = false;
};

// Adds SCENE and every render option to `app`, writing into `s`.  Other drivers (the
// platform's --arch ...) add their own options to the same app afterwards.
void add_render_options(CLI::App& app, RenderSettings& s);

// Fills defaults from the scene (resolution, output name) and applies --spd.  Throws
// std::invalid_argument naming the option when the combination is impossible.
void resolve(RenderSettings& s, const scene::Scene& scene);
// Do two output paths name one file (after making them absolute and normal)?  False if
// either is empty.
bool same_file(const std::string& a, const std::string& b);

// Light intensity of every light for a scene with `lights` lights: the SPD rule
// sqrt(L)/(2L) (also the default: NFF itself does not say).
double light_intensity(std::size_t lights);

}  // namespace transray::render
