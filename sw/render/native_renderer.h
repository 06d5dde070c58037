#pragma once
// The native (host) reference renderer: the message kernel (kernel.h) with every
// sub-region local, driven by a per-thread depth-first work stack, tiles of sample
// slots handed to --threads threads.  Results are independent of the thread count:
// each slot's contributions come from its own eye rays only, and they are summed in
// fixed point.
#include <array>
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "render/film.h"
#include "render/kernel.h"
#include "render/settings.h"
#include "render/stats.h"
#include "scene/effects.h"
#include "scene/scene.h"

namespace transray::render {

// The shape of the (whole) database a frame was traced over: the stats JSON's "grid" and
// "primitives".  The simulated machine reports its full database's shape, so both
// drivers' documents agree (database_shape.h builds it).
struct DatabaseShape {
  std::array<std::int32_t, 3> grid_res{0, 0, 0}, grid_subregions{0, 0, 0};
  std::uint64_t grid_items = 0;  // (primitive, cell) pairs
  std::uint64_t spheres = 0, triangles = 0, patch_triangles = 0, cones = 0;
  std::uint64_t globals = 0;  // primitives kept out of the grid (database.h)
};

// Everything the stats JSON reports that is not a ray counter.
struct RenderReport {
  FilmLayout layout;
  RayStats stats;
  scene::Effects effects;
  bool supersampling = false;
  // preprocess_seconds: the database (rendering space, triangulation, grid, skip table)
  // and the film's allocation and zeroing.  trace_seconds: camera frame, every eye ray
  // and its ray tree, contributions into the film.  Neither holds reading the scene file
  // or writing the image and statistics.
  double preprocess_seconds = 0, trace_seconds = 0;
  double trace_cpu_seconds = 0;  // process CPU time of the trace (robust on a busy machine)
  double eye_coverage_seconds = 0;  // of trace_seconds: building the frame's eye coverage
  DatabaseShape database;
  std::uint64_t scene_polygons = 0, lights = 0;
};

struct RenderResult {
  Film film;
  RenderReport report;
};

// `settings` must be resolve()d against `scene`.
RenderResult render_native(const scene::Scene& scene, const RenderSettings& settings);

// What every driver must use for a resolved setting (shared with the simulated machine):
// the film layout, the kernel parameters, and the effects the kernel is instantiated
// with (scene::analyse_effects, plus reflection for T > 0 surfaces under --spd).
FilmLayout film_layout(const RenderSettings& settings);
KernelParams kernel_params(const RenderSettings& settings);
scene::Effects render_effects(const scene::Scene& scene, const RenderSettings& settings);

// The stats document (docs/renderer.md lists the keys); drivers add their own keys.
nlohmann::json stats_json(const RenderSettings& settings, const RenderReport& report);

}  // namespace transray::render
