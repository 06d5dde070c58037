#include "render/native_renderer.h"

#include <chrono>

#include <nlohmann/json.hpp>

#include "render/build_info.h"
#include "render/kernel.h"
#include "render/kernel_ops.h"
#include "render/native_trace.h"

namespace transray::render {

const char* ray_kind_name(RayKind k) {
  switch (k) {
    case RayKind::eye: return "eye";
    case RayKind::shadow: return "shadow";
    case RayKind::reflected: return "reflected";
    case RayKind::refracted: return "refracted";
  }
  return "?";
}

bool operator==(const RayStats& a, const RayStats& b) {
  return a.eye == b.eye && a.eye_hits == b.eye_hits && a.shadow == b.shadow &&
         a.shadow_blocked == b.shadow_blocked && a.reflected == b.reflected &&
         a.reflected_hits == b.reflected_hits && a.refracted == b.refracted &&
         a.refracted_hits == b.refracted_hits &&
         a.total_internal_reflections == b.total_internal_reflections &&
         a.intersection_tests == b.intersection_tests && a.sphere_tests == b.sphere_tests &&
         a.triangle_tests == b.triangle_tests && a.cone_tests == b.cone_tests &&
         a.cells_visited == b.cells_visited && a.subregion_entries == b.subregion_entries &&
         a.contributions == b.contributions && a.sphere_hits == b.sphere_hits &&
         a.triangle_hits == b.triangle_hits && a.cone_hits == b.cone_hits &&
         a.global_tests == b.global_tests && a.mailbox_skips == b.mailbox_skips &&
         a.highlights == b.highlights && a.processed == b.processed && a.prepared == b.prepared &&
         a.light_samples == b.light_samples && a.shaded[0] == b.shaded[0] &&
         a.shaded[1] == b.shaded[1] && a.shaded[2] == b.shaded[2] &&
         a.spawn_normals == b.spawn_normals && a.coverage_checks == b.coverage_checks &&
         a.eye_culled == b.eye_culled && a.shadow_cache_lookups == b.shadow_cache_lookups &&
         a.shadow_cache_tests == b.shadow_cache_tests && a.shadow_cache_hits == b.shadow_cache_hits &&
         a.shadow_cache_stores == b.shadow_cache_stores && a.ops == b.ops;
}

const char* shadow_cache_use_name(ShadowCacheUse u) {
  switch (u) {
    case ShadowCacheUse::off: return "off";
    case ShadowCacheUse::on: return "on";
    case ShadowCacheUse::origin: return "origin";
  }
  return "?";
}

FilmLayout film_layout(const RenderSettings& s) {
  FilmLayout l;
  l.width = s.width;
  l.height = s.height;
  l.spp = s.spd ? 1 : s.spp;
  l.corners = s.spd;
  return l;
}

KernelParams kernel_params(const RenderSettings& s) {
  KernelParams k;
  k.max_depth = s.depth;
  k.glass_reflects = s.spd;
  k.shadow_cache = s.shadow_cache;
  return k;
}

scene::Effects render_effects(const scene::Scene& scene, const RenderSettings& s) {
  scene::Effects e = scene::analyse_effects(scene);
  if (s.spd && e.refraction) e.reflection = true;
  return e;
}

RenderResult render_native(const scene::Scene& scene, const RenderSettings& settings) {
  // The film (one zeroed 24-byte slot per pixel or corner: 6.3 MB at 512x512) is set-up:
  // allocating and first touching it is counted in preprocess_seconds, so the trace
  // timer holds the tracing only (docs/benchmarks.md says what each timer covers).
  const auto f0 = std::chrono::steady_clock::now();
  RenderResult out{Film(film_layout(settings)), RenderReport{}};
  const double film_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
  RenderReport& r = out.report;
  r.layout = out.film.layout();
  r.effects = render_effects(scene, settings);
  r.supersampling = r.layout.spp > 1;
  r.scene_polygons = scene.polygons.size();
  r.lights = scene.lights.size();
  if (settings.precision == Precision::single_)
    detail::render_native_typed<float>(scene, settings, out.film, r);
  else
    detail::render_native_typed<double>(scene, settings, out.film, r);
  r.preprocess_seconds += film_seconds;
  finalise(r.stats);
  return out;
}

nlohmann::json stats_json(const RenderSettings& settings, const RenderReport& r) {
  using nlohmann::json;
  const RayStats& s = r.stats;
  json j;
  j["build"] = {{"version", build_version()}, {"commit", build_commit()}};
  j["scene"] = settings.scene_path;
  j["resolution"] = {r.layout.width, r.layout.height};
  j["spp"] = r.layout.spp;
  j["sampling"] = r.layout.corners ? "pixel corners (SPD)" : (r.layout.spp > 1 ? "jittered" : "pixel centres");
  j["spd"] = settings.spd;
  j["depth"] = settings.depth;
  j["precision"] = precision_name(settings.precision);
  j["threads"] = settings.threads;
  j["seed"] = settings.seed;
  j["rays"] = {{"eye", s.eye},
               {"eye_hits", s.eye_hits},
               {"shadow", s.shadow},
               {"shadow_blocked", s.shadow_blocked},
               {"reflected", s.reflected},
               {"reflected_hits", s.reflected_hits},
               {"refracted", s.refracted},
               {"refracted_hits", s.refracted_hits},
               {"total_internal_reflections", s.total_internal_reflections},
               {"total", s.total_rays()}};
  j["intersection_tests"] = s.intersection_tests;
  j["intersection_tests_by_kind"] = {
      {"sphere", s.sphere_tests}, {"triangle", s.triangle_tests}, {"cone", s.cone_tests}};
  j["cells_visited"] = s.cells_visited;
  j["subregion_entries"] = s.subregion_entries;
  j["contributions"] = s.contributions;
  j["kernel"] = {{"sphere_hits", s.sphere_hits},     {"triangle_hits", s.triangle_hits},
                 {"cone_hits", s.cone_hits},         {"global_tests", s.global_tests},
                 {"mailbox_skips", s.mailbox_skips}, {"highlights", s.highlights},
                 {"processed", s.processed},         {"prepared", s.prepared},
                 {"light_samples", s.light_samples},   {"spawn_normals", s.spawn_normals},
                 {"coverage_checks", s.coverage_checks}, {"eye_culled", s.eye_culled},
                 {"shaded", {{"sphere", s.shaded[0]}, {"triangle", s.shaded[1]}, {"cone", s.shaded[2]}}}};
  j["preprocess_seconds"] = r.preprocess_seconds;
  j["trace_seconds"] = r.trace_seconds;
  j["trace_cpu_seconds"] = r.trace_cpu_seconds;
  j["eye_coverage_seconds"] = r.eye_coverage_seconds;
  j["rays_per_second"] = r.trace_seconds > 0 ? static_cast<double>(s.total_rays()) / r.trace_seconds : 0.0;
  j["effects"] = {{"shadows", r.effects.shadows},
                  {"reflection", r.effects.reflection},
                  {"refraction", r.effects.refraction},
                  {"highlights", r.effects.highlights && r.effects.shadows},
                  {"supersampling", r.supersampling}};
  j["shadow_cache"] = {{"enabled", settings.shadow_cache != ShadowCacheUse::off},
                       {"use", shadow_cache_use_name(settings.shadow_cache)},
                       {"lookups", s.shadow_cache_lookups},
                       {"tests", s.shadow_cache_tests},
                       {"hits", s.shadow_cache_hits},
                       {"stores", s.shadow_cache_stores},
                       {"hit_ratio", s.shadow_cache_lookups ? static_cast<double>(s.shadow_cache_hits) /
                                                                  static_cast<double>(s.shadow_cache_lookups)
                                                            : 0.0}};
  const DatabaseShape& d = r.database;
  j["grid"] = {{"resolution", d.grid_res},
               {"subregions", d.grid_subregions},
               {"cells", static_cast<std::int64_t>(d.grid_res[0]) * d.grid_res[1] * d.grid_res[2]},
               {"items", d.grid_items},
               {"global_primitives", d.globals}};
  j["primitives"] = {{"spheres", d.spheres},
                     {"triangles", d.triangles},
                     {"patch_triangles", d.patch_triangles},
                     {"cones", d.cones},
                     {"total", d.spheres + d.triangles + d.patch_triangles + d.cones},
                     {"scene_polygons", r.scene_polygons},
                     {"lights", r.lights}};
  json ops = json::object();
  for (std::size_t i = 0; i < rt::op_count; ++i)
    ops[rt::op_name(static_cast<rt::Op>(i))] = s.ops.n[i];
  j["ops"] = ops;
  return j;
}

}  // namespace transray::render
