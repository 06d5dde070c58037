#pragma once
// The renderer's scene database in RENDERING SPACE: the world translated (in double) by
// -camera.from, then rounded to the real type R.  One flat primitive index space, ordered
// by kind so the kind of primitive p is two comparisons away:
//   [0, sphere_end)            spheres
//   [sphere_end, flat_end)     triangles of "p" polygons
//   [flat_end, triangle_end)   triangles of "pp" patches (vertex normals in patch_normals)
//   [triangle_end, prim_count) cones
// The grid's cells hold these indices; the distributed machine's restricted databases
// are subsets of the same arrays (same indices), so every worker intersects exactly the
// same numbers as the native renderer.
#include <array>
#include <cstdint>
#include <vector>

#include "accel/grid.h"
#include "render/camera.h"
#include "render/settings.h"
#include "rt/shapes.h"
#include "rt/spawn.h"
#include "rt/vec.h"
#include "scene/scene.h"

namespace transray::render {

template <class R>
struct ShadeMaterial {
  rt::Vec3<R> diffuse;  // Kd * colour
  R ks, shine, t, ior;
};

template <class R>
struct ShadeLight {
  rt::Vec3<R> position;   // rendering space
  rt::Vec3<R> intensity;  // colour * light_intensity(L)
};

template <class R>
struct PatchNormals {
  rt::Vec3<R> n0, n1, n2;  // unit, as given in the file (outward by the file's convention)
};

template <class R>
struct Database {
  // Per-primitive arrays (paged: a worker's restricted database maps them over a poison
  // image, accel/paged_vector.h).
  accel::paged_vector<rt::Sphere<R>> spheres;
  accel::paged_vector<rt::Triangle<R>> triangles;       // flat ones first, then patch triangles
  accel::paged_vector<PatchNormals<R>> patch_normals;  // index p - flat_end
  accel::paged_vector<rt::Cone<R>> cones;
  accel::paged_vector<std::uint32_t> material;         // per primitive
  std::vector<ShadeMaterial<R>> materials;
  std::vector<ShadeLight<R>> lights;
  rt::Vec3<R> background{0, 0, 0};
  std::uint32_t sphere_end = 0, flat_end = 0, triangle_end = 0, prim_count = 0;
  // Per primitive: the scene primitive it came from (sphere i, polygon i, cone i in
  // scene order, as one index: spheres, then polygons, then cones).
  std::vector<std::uint32_t> source;
  accel::Grid<R> grid;
  // GLOBAL primitives: the few that are huge compared with the rest of the scene (the
  // SPD floors).  They are kept out of the grid (its box is the box of the others, so
  // the grid is fine where the detail is) and tested once per ray at launch; the
  // distributed machine replicates them on every worker.  Ascending.
  std::vector<std::uint32_t> globals;
  rt::dvec3 world_origin{0, 0, 0};  // camera.from: rendering space = world - world_origin
  // Secondary-ray origin offset constants scaled to the rendering space's extent
  // (largest |coordinate| of the grid box, the lights and the eye), so a scene scaled by
  // 1e-3 or 1e4 spawns its rays alike.
  rt::SpawnScale<R> spawn = rt::default_spawn_scale<R>();

  const rt::Triangle<R>& triangle(std::uint32_t p) const { return triangles[p - sphere_end]; }
  const rt::Cone<R>& cone(std::uint32_t p) const { return cones[p - triangle_end]; }
};

struct PreprocessOptions {
  // Density 12 cells per primitive (accel's default is 8): measured over the SPD scenes
  // with instruction counts, it trades cell steps for intersection tests best overall.
  PreprocessOptions() { grid.density = 12; }
  accel::GridOptions grid;
  bool globals = true;  // false: every primitive goes into the grid
  bool skip = true;     // false: the grid holds no skip table (accel/skip.h), walks go cell by cell
  double light_intensity = -1;  // < 0: light_intensity(L) (settings.h)
};

// The options a resolved RenderSettings asks for (--grid-density, --grid-max-axis,
// --no-globals): every driver must build its database with these.
PreprocessOptions preprocess_options(const RenderSettings& settings);

// Builds the database (and the grid over it).  Polygons with zero area produce no
// triangles.  Throws std::invalid_argument for a primitive that cannot be represented
// (non-finite after conversion to R).
template <class R>
Database<R> preprocess(const scene::Scene& scene, const PreprocessOptions& options = {});

extern template Database<float> preprocess(const scene::Scene&, const PreprocessOptions&);
extern template Database<double> preprocess(const scene::Scene&, const PreprocessOptions&);

}  // namespace transray::render
