#include "firmware/setup.h"

#include <cstring>
#include <stdexcept>

#include "accel/dda.h"
#include "firmware/poison.h"
#include "render/eye_rays.h"
#include "render/native_renderer.h"

namespace transray::fw {

int effects_key(const scene::Effects& e, bool has_lights) {
  const bool sh = e.shadows && has_lights;
  const bool hl = sh && e.highlights;
  return (sh ? 8 : 0) | (hl ? 4 : 0) | (e.reflection ? 2 : 0) | (e.refraction ? 1 : 0);
}

template <class R>
render::Database<R> restrict_database(const render::Database<R>& full, const accel::RegionMap& map, int w) {
  render::Database<R> d = full;
  std::vector<char> keep(full.prim_count, 0);
  for (std::uint32_t p : map.primitives_of(w)) keep[p] = 1;
  for (std::uint32_t g : full.globals) keep[g] = 1;
  for (std::uint32_t p = 0; p < full.prim_count; ++p) {
    if (!keep[p]) poison_primitive(d, p);
  }
  // Cell lists only for the cells of sub-regions this worker holds.
  const accel::CellTable& fc = full.grid.cells;
  accel::CellTable& c = d.grid.cells;
  const std::int32_t n = fc.cell_count();
  c.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  c.items.clear();
  std::vector<char> owned(static_cast<std::size_t>(fc.subregion_count()), 0);
  for (std::int32_t s = 0; s < fc.subregion_count(); ++s) owned[static_cast<std::size_t>(s)] = map.owns(w, s);
  std::vector<char> held(static_cast<std::size_t>(n), 0);
  for (std::int32_t z = 0; z < fc.res[2]; ++z)
    for (std::int32_t y = 0; y < fc.res[1]; ++y)
      for (std::int32_t x = 0; x < fc.res[0]; ++x) {
        const std::int32_t cell[3] = {x, y, z};
        held[static_cast<std::size_t>(fc.linear(cell))] = owned[static_cast<std::size_t>(fc.subregion_of(cell))];
      }
  for (std::int32_t lin = 0; lin < n; ++lin) {
    if (held[static_cast<std::size_t>(lin)])
      for (const std::uint32_t* it = fc.cell_begin(lin); it != fc.cell_end(lin); ++it) {
        if (!keep[*it]) throw std::logic_error("restricted database: a cell's primitive is not in the region");
        c.items.push_back(*it);
      }
    c.offsets[static_cast<std::size_t>(lin) + 1] = static_cast<std::uint32_t>(c.items.size());
  }
  return d;
}

template <class R>
std::uint64_t database_bytes(const render::Database<R>& db, const std::vector<char>* keep_mask) {
  std::uint64_t b = 0;
  for (std::uint32_t p = 0; p < db.prim_count; ++p) {
    if (keep_mask && !(*keep_mask)[p]) continue;
    if (p < db.sphere_end) b += sizeof(rt::Sphere<R>);
    else if (p < db.flat_end) b += sizeof(rt::Triangle<R>);
    else if (p < db.triangle_end) b += sizeof(rt::Triangle<R>) + sizeof(render::PatchNormals<R>);
    else b += sizeof(rt::Cone<R>);
    b += sizeof(std::uint32_t);  // material index
  }
  b += db.materials.size() * sizeof(render::ShadeMaterial<R>);
  b += db.lights.size() * sizeof(render::ShadeLight<R>);
  b += db.globals.size() * sizeof(std::uint32_t);
  // Cell index: an offset per cell that has a list, a word per list entry, the faces.
  std::uint64_t cells = 0;
  const auto& o = db.grid.cells.offsets;
  for (std::size_t i = 1; i < o.size(); ++i) cells += o[i] != o[i - 1];
  b += 4 * (cells + db.grid.cells.items.size());
  for (const auto& p : db.grid.planes) b += p.size() * sizeof(R);
  return b;
}

template <class R>
std::uint64_t database_bytes(const render::Database<R>& db) {
  return database_bytes(db, nullptr);
}

template <class R>
SceneSetup<R> make_setup(const scene::Scene& scene, const render::RenderSettings& settings, Strategy strategy,
                         int rows, int cols, const SetupOptions& options) {
  SceneSetup<R> s;
  s.strategy = strategy;
  s.rows = rows;
  s.cols = cols;
  auto full = std::make_shared<render::Database<R>>(render::preprocess<R>(scene, render::preprocess_options(settings)));
  s.full = full;
  const render::FilmLayout layout = render::film_layout(settings);
  s.camera = render::CameraFrame::from_scene(scene.camera, layout.width, layout.height);
  s.layout = layout;
  s.kernel = render::kernel_params(settings);  // depth and the --spd glass rule, as native
  s.seed = settings.seed;
  s.samples = layout.corners ? 1u : static_cast<std::uint32_t>(layout.spp);
  s.fx_key = effects_key(render::render_effects(scene, settings), !full->lights.empty());
  const int workers = rows * cols;
  if (strategy == Strategy::farm) {
    s.db_bytes.assign(static_cast<std::size_t>(workers), database_bytes(*full));
    return s;
  }
  s.regions = std::make_shared<accel::RegionMap>(full->grid.cells, accel::Torus{rows, cols}, options.regions);
  for (int w = 0; w < workers; ++w) {
    s.slices.push_back(restrict_database(*full, *s.regions, w));
    std::vector<char> keep(full->prim_count, 0);
    for (std::uint32_t p : s.regions->primitives_of(w)) keep[p] = 1;
    for (std::uint32_t g : full->globals) keep[g] = 1;
    s.db_bytes.push_back(database_bytes(s.slices.back(), &keep));
  }
  // Slot owners: the home of the sub-region where the slot's first eye ray enters the
  // grid, so eye rays start on the worker that traces them; rays that miss the grid,
  // and every slot when the eye is inside the grid box (all rays would start in one
  // sub-region), are spread by slot number.
  const std::uint32_t slots = layout.slot_count();
  s.slot_owner.assign(slots, 0);
  s.owned_slots.assign(static_cast<std::size_t>(workers), {});
  const auto& box = full->grid.box;
  const bool eye_inside = box.lo.x <= 0 && box.lo.y <= 0 && box.lo.z <= 0 && box.hi.x >= 0 &&
                          box.hi.y >= 0 && box.hi.z >= 0;
  s.slot_entry_sub.assign(slots, -1);
  for (std::uint32_t slot = 0; slot < slots; ++slot) {
    int owner = static_cast<int>(slot % static_cast<std::uint32_t>(workers));
    {
      render::RayMessage<R> m = render::eye_ray<R>(s.camera, layout, slot, 0, s.seed);
      accel::DdaSetup<R> ds;
      R t_enter;
      if (accel::dda_begin(full->grid, rt::Ray<R>{m.origin, m.direction}, m.t_max, ds, m.dda, t_enter)) {
        const std::int32_t sub = full->grid.cells.subregion_of(m.dda.cell);
        s.slot_entry_sub[slot] = sub;
        if (!eye_inside && options.owner_by_entry) owner = s.regions->home(sub);
      }
    }
    s.slot_owner[slot] = static_cast<std::uint16_t>(owner);
    s.owned_slots[static_cast<std::size_t>(owner)].push_back(slot);
  }
  return s;
}

template render::Database<float> restrict_database(const render::Database<float>&, const accel::RegionMap&, int);
template render::Database<double> restrict_database(const render::Database<double>&, const accel::RegionMap&, int);
template std::uint64_t database_bytes(const render::Database<float>&);
template std::uint64_t database_bytes(const render::Database<double>&);
template SceneSetup<float> make_setup(const scene::Scene&, const render::RenderSettings&, Strategy, int, int,
                                      const SetupOptions&);
template SceneSetup<double> make_setup(const scene::Scene&, const render::RenderSettings&, Strategy, int, int,
                                       const SetupOptions&);

}  // namespace transray::fw
