#include "render/database.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

#include "accel/overlap.h"
#include "render/settings.h"
#include "rt/bounds.h"
#include "rt/triangulate.h"
#include "scene/polygon_area.h"

namespace transray::render {

namespace {
template <class R>
rt::Vec3<R> to_r(const rt::dvec3& v) {
  return rt::Vec3<R>(static_cast<R>(v.x), static_cast<R>(v.y), static_cast<R>(v.z));
}
template <class R>
bool finite(const rt::Vec3<R>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
rt::dvec3 unit(const rt::dvec3& v) {
  const double l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return l > 0 ? v / l : v;
}

// Conservative cone/cell test: the cone lies inside the capsule around its axis segment
// with its larger radius, and the cell inside the sphere around its centre through its
// corners; reject only when that sphere and that capsule are certainly apart (in double,
// with a relative slack far above the rounding of these few operations).
template <class R>
bool cone_may_overlap_box(const rt::Cone<R>& c, const rt::Bounds3<R>& box) {
  rt::dvec3 lo(box.lo), hi(box.hi);
  const rt::dvec3 centre = 0.5 * (lo + hi);
  const double half_diag = 0.5 * glm::length(hi - lo);
  const rt::dvec3 b(c.base), axis(c.axis);
  const double len = c.length;
  const double h = std::clamp(glm::dot(centre - b, axis), 0.0, len);
  const double dist = glm::length(centre - (b + h * axis));
  const double r = std::max<double>(c.base_radius, c.apex_radius);
  const double slack = 1e-6 * (r + half_diag + len + glm::length(centre) + glm::length(b));
  return dist <= r + half_diag + slack;
}

// Largest extent of a box.
template <class R>
double extent_of(const rt::Bounds3<R>& b) {
  double e = 0;
  for (int a = 0; a < 3; ++a) e = std::max(e, static_cast<double>(b.hi[a]) - static_cast<double>(b.lo[a]));
  return e;
}

// Primitives at least a quarter of the (remaining) scene's extent, taken away as long
// as that at least halves the extent of the rest; at most 64 in all, and never all.
template <class R>
std::vector<std::uint32_t> select_globals(const std::vector<rt::Bounds3<R>>& bounds) {
  constexpr std::size_t max_globals = 64;
  std::vector<char> taken(bounds.size(), 0);
  std::vector<std::uint32_t> out;
  for (;;) {
    rt::Bounds3<R> all{};
    std::size_t left = 0;
    for (std::size_t p = 0; p < bounds.size(); ++p)
      if (!taken[p]) {
        all = left ? rt::Bounds3<R>{glm::min(all.lo, bounds[p].lo), glm::max(all.hi, bounds[p].hi)} : bounds[p];
        ++left;
      }
    if (left < 2) break;
    const double e = extent_of(all);
    std::vector<std::uint32_t> big;
    for (std::size_t p = 0; p < bounds.size(); ++p)
      if (!taken[p] && extent_of(bounds[p]) >= 0.25 * e) big.push_back(static_cast<std::uint32_t>(p));
    if (big.empty() || big.size() >= left || out.size() + big.size() > max_globals) break;
    rt::Bounds3<R> rest{};
    bool any = false;
    for (std::size_t p = 0; p < bounds.size(); ++p)
      if (!taken[p] && !std::binary_search(big.begin(), big.end(), static_cast<std::uint32_t>(p))) {
        rest = any ? rt::Bounds3<R>{glm::min(rest.lo, bounds[p].lo), glm::max(rest.hi, bounds[p].hi)} : bounds[p];
        any = true;
      }
    if (!(extent_of(rest) <= 0.5 * e)) break;
    for (std::uint32_t p : big) {
      taken[p] = 1;
      out.push_back(p);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

PreprocessOptions preprocess_options(const RenderSettings& settings) {
  PreprocessOptions po;
  if (settings.grid_density > 0) po.grid.density = settings.grid_density;
  if (settings.grid_max_axis > 0) po.grid.max_axis_cells = settings.grid_max_axis;
  for (int a = 0; a < 3; ++a)
    if (settings.grid_subregions[a] > 0) po.grid.subregions[a] = settings.grid_subregions[a];
  po.globals = !settings.grid_no_globals;
  po.skip = settings.empty_space_skipping;
  return po;
}

template <class R>
Database<R> preprocess(const scene::Scene& scene, const PreprocessOptions& options) {
  Database<R> db;
  const rt::dvec3 o = scene.camera.from;
  db.world_origin = o;
  db.background = to_r<R>(scene.background);

  const double li = options.light_intensity >= 0 ? options.light_intensity
                                                 : light_intensity(scene.lights.size());
  for (const auto& l : scene.lights) db.lights.push_back({to_r<R>(l.position - o), to_r<R>(l.colour * li)});
  for (const auto& m : scene.materials)
    db.materials.push_back({to_r<R>(m.colour * m.kd), static_cast<R>(m.ks), static_cast<R>(m.shine),
                            static_cast<R>(m.t), static_cast<R>(m.ior)});

  std::uint32_t src = 0;
  for (const auto& s : scene.spheres) {
    db.spheres.push_back({to_r<R>(s.centre - o), static_cast<R>(s.radius)});
    db.material.push_back(s.material);
    db.source.push_back(src++);
  }
  db.sphere_end = static_cast<std::uint32_t>(db.spheres.size());

  // Flat polygons, then patches, so the two triangle kinds are contiguous ranges.
  std::vector<std::uint32_t> patch_src;
  for (int pass = 0; pass < 2; ++pass) {
    std::uint32_t poly_src = src;
    for (const auto& poly : scene.polygons) {
      const std::uint32_t this_src = poly_src++;
      const bool patch = !poly.normals.empty();
      if (patch != (pass == 1)) continue;
      if (scene::polygon_is_degenerate(poly.vertices)) continue;
      std::vector<rt::dvec3> v(poly.vertices.size());
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = poly.vertices[i] - o;
      for (const auto& t : rt::triangulate_polygon(poly.vertices)) {
        db.triangles.push_back({to_r<R>(v[t[0]]), to_r<R>(v[t[1]]), to_r<R>(v[t[2]])});
        if (patch)
          db.patch_normals.push_back({to_r<R>(unit(poly.normals[t[0]])), to_r<R>(unit(poly.normals[t[1]])),
                                      to_r<R>(unit(poly.normals[t[2]]))});
        db.material.push_back(poly.material);
        db.source.push_back(this_src);
      }
    }
    if (pass == 0) db.flat_end = db.sphere_end + static_cast<std::uint32_t>(db.triangles.size());
  }
  src += static_cast<std::uint32_t>(scene.polygons.size());
  db.triangle_end = db.sphere_end + static_cast<std::uint32_t>(db.triangles.size());

  for (const auto& c : scene.cones) {
    const rt::dvec3 b = c.base - o, a = c.apex - o;
    const rt::dvec3 axis = a - b;
    const double len = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
    if (!(len > 0)) {
      ++src;
      continue;  // the reader rejects these; never divide by zero here
    }
    db.cones.push_back({to_r<R>(b), to_r<R>(axis / len), static_cast<R>(len),
                        static_cast<R>(std::fabs(c.base_radius)), static_cast<R>(std::fabs(c.apex_radius))});
    db.material.push_back(c.material);
    db.source.push_back(src++);
  }
  db.prim_count = db.triangle_end + static_cast<std::uint32_t>(db.cones.size());

  std::vector<rt::Bounds3<R>> bounds;
  bounds.reserve(db.prim_count);
  for (const auto& s : db.spheres) bounds.push_back(rt::bounds_of(s));
  for (const auto& t : db.triangles) bounds.push_back(rt::bounds_of(t));
  for (const auto& c : db.cones) bounds.push_back(rt::bounds_of(c));
  for (std::uint32_t p = 0; p < db.prim_count; ++p)
    if (!finite(bounds[p].lo) || !finite(bounds[p].hi))
      throw std::invalid_argument("primitive " + std::to_string(db.source[p]) +
                                  " is not representable in " + (sizeof(R) == 4 ? "float" : "double"));
  // Spawned rays start at hit points, so the fixed near-zero origin offset is scaled to
  // where hit points can be: the primitives' box (globals included), never the lights
  // (a far SPD light would otherwise inflate every offset; tb/numerics far_light_test).
  R hit_extent = 0;
  for (const auto& b : bounds)
    for (int a = 0; a < 3; ++a) hit_extent = std::max({hit_extent, std::fabs(b.lo[a]), std::fabs(b.hi[a])});
  if (options.globals) db.globals = select_globals(bounds);
  std::vector<char> is_global(db.prim_count, 0);
  for (std::uint32_t g : db.globals) is_global[g] = 1;
  if (!db.globals.empty()) {
    // The grid sees a global primitive as a point inside the others' box (so the box is
    // theirs), and the filter keeps it out of every cell.
    rt::Bounds3<R> rest{};
    bool any = false;
    for (std::uint32_t p = 0; p < db.prim_count; ++p)
      if (!is_global[p]) {
        rest = any ? rt::Bounds3<R>{glm::min(rest.lo, bounds[p].lo), glm::max(rest.hi, bounds[p].hi)} : bounds[p];
        any = true;
      }
    for (std::uint32_t g : db.globals) bounds[g] = {rest.lo, rest.lo};
  }
  // Cells get a primitive only if it really crosses them (accel/overlap.h: spheres and
  // triangles; cones by their box), and never a global one.
  const accel::CellFilter<R> filter = [&db, &is_global](std::uint32_t prim, const rt::Bounds3<R>& cell) {
    if (is_global[prim]) return false;
    if (prim < db.sphere_end) return accel::sphere_surface_overlaps_box(db.spheres[prim], cell);
    if (prim < db.triangle_end) return accel::triangle_overlaps_box(db.triangles[prim - db.sphere_end], cell);
    return cone_may_overlap_box(db.cones[prim - db.triangle_end], cell);
  };
  db.grid = accel::build_grid<R>(bounds, options.grid, filter);
  if (!options.skip) db.grid.cells.skip.clear();
  db.spawn = rt::spawn_scale_for_extent<R>(hit_extent);
  return db;
}

template Database<float> preprocess(const scene::Scene&, const PreprocessOptions&);
template Database<double> preprocess(const scene::Scene&, const PreprocessOptions&);

}  // namespace transray::render
