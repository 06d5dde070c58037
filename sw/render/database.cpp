#include "render/database.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
}  // namespace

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
  db.grid = accel::build_grid<R>(bounds, options.grid);
  R extent = 0;
  auto grow = [&extent](const rt::Vec3<R>& v) {
    for (int a = 0; a < 3; ++a) extent = std::max(extent, std::fabs(v[a]));
  };
  if (db.prim_count > 0) {
    grow(db.grid.box.lo);
    grow(db.grid.box.hi);
  }
  for (const auto& l : db.lights) grow(l.position);
  db.spawn = rt::spawn_scale_for_extent<R>(extent);
  return db;
}

template Database<float> preprocess(const scene::Scene&, const PreprocessOptions&);
template Database<double> preprocess(const scene::Scene&, const PreprocessOptions&);

}  // namespace transray::render
