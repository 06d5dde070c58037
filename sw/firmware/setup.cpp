#include "firmware/setup.h"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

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

namespace {
// A slot array of `full`'s length over the poison image, with the held primitives of
// [begin, end) (`held` ascending) written in.  Only their pages become the worker's.
template <class T>
accel::paged_vector<T> held_slots(const accel::paged_vector<T>& from, const std::vector<std::uint32_t>& held,
                                  std::uint32_t begin, std::uint32_t end, const SliceImages& images) {
  accel::paged_vector<T> to = accel::mapped_array<T>(from.size(), images.poison);
  for (auto it = std::lower_bound(held.begin(), held.end(), begin); it != held.end() && *it < end; ++it)
    to[*it - begin] = from[*it - begin];
  return to;
}
}  // namespace

template <class R>
SliceImages make_slice_images(const render::Database<R>& full) {
  const accel::CellTable& fc = full.grid.cells;
  const std::size_t longest = std::max({full.spheres.size() * sizeof(rt::Sphere<R>),
                                        full.triangles.size() * sizeof(rt::Triangle<R>),
                                        full.patch_normals.size() * sizeof(render::PatchNormals<R>),
                                        full.cones.size() * sizeof(rt::Cone<R>), fc.items.size() * sizeof(std::uint32_t)});
  SliceImages im;
  im.poison = accel::PageImage::filled(longest, poison_byte);
  im.offsets = accel::PageImage::copy_of(fc.offsets.data(), fc.offsets.size() * sizeof(std::uint32_t));
  im.material = accel::PageImage::copy_of(full.material.data(), full.material.size() * sizeof(std::uint32_t));
  return im;
}

template <class R>
std::vector<std::uint32_t> held_primitives(const render::Database<R>& full, const accel::RegionMap& map, int w) {
  std::vector<std::uint32_t> held = map.primitives_of(w);
  held.insert(held.end(), full.globals.begin(), full.globals.end());
  std::sort(held.begin(), held.end());
  held.erase(std::unique(held.begin(), held.end()), held.end());
  return held;
}

// Built from the worker's regions alone, writing only what the worker holds.  Two earlier
// versions made set-up and host memory grow as workers x database: a full copy, then
// poisoned (448 MB at 16x16 for balls), and full-size arrays written per worker (975 MB
// for gears, set-up mostly page faults); docs/machine.md.
template <class R>
render::Database<R> restrict_database(const render::Database<R>& full, const accel::RegionMap& map, int w,
                                      const SliceImages& images) {
  const std::vector<std::uint32_t> held = held_primitives(full, map, w);
  std::vector<char> keep(full.prim_count, 0);
  for (std::uint32_t p : held) keep[p] = 1;

  render::Database<R> d;
  d.spheres = held_slots(full.spheres, held, 0, full.sphere_end, images);
  d.triangles = held_slots(full.triangles, held, full.sphere_end, full.triangle_end, images);
  d.patch_normals = held_slots(full.patch_normals, held, full.flat_end, full.triangle_end, images);
  d.cones = held_slots(full.cones, held, full.triangle_end, full.prim_count, images);
  // A word per slot, never written: the kernel finds a held primitive's material by number.
  d.material = accel::mapped_array<std::uint32_t>(full.material.size(), images.material);
  d.materials = full.materials;
  d.lights = full.lights;
  d.background = full.background;
  d.sphere_end = full.sphere_end;
  d.flat_end = full.flat_end;
  d.triangle_end = full.triangle_end;
  d.prim_count = full.prim_count;
  // d.source stays empty: only preprocess's error messages use it.
  d.globals = full.globals;
  d.world_origin = full.world_origin;
  d.spawn = full.spawn;
  d.grid.box = full.grid.box;
  d.grid.planes = full.grid.planes;
  d.grid.inv_cell = full.grid.inv_cell;
  d.grid.pad = full.grid.pad;
  const accel::CellTable& fc = full.grid.cells;
  accel::CellTable& c = d.grid.cells;
  c.res = fc.res;
  c.sub = fc.sub;
  c.block = fc.block;
  c.stride = fc.stride;
  c.sub_coord = fc.sub_coord;
  // No skip table: the kernel then walks empty cells one by one, which reaches the same
  // states with the same counts (accel/skip.h), so images, statistics and the charged
  // work are unchanged; the table (8 bytes a cell) is a host aid the modelled firmware
  // does not hold (database_bytes never counted it).
  // The full offsets (never written) and the lists of the owned sub-regions' cells, at
  // their full positions.
  c.offsets = accel::mapped_array<std::uint32_t>(fc.offsets.size(), images.offsets);
  c.items = accel::mapped_array<std::uint32_t>(fc.items.size(), images.poison);
  for (std::int32_t sub : map.subregions_of(w))
    for (std::int32_t lin : fc.cells_of_subregion(sub)) {
      const std::size_t l = static_cast<std::size_t>(lin);
      for (std::uint32_t k = fc.offsets[l]; k < fc.offsets[l + 1]; ++k) {
        if (!keep[fc.items[k]]) throw std::logic_error("restricted database: a cell's primitive is not in the region");
        c.items[k] = fc.items[k];
      }
    }
  return d;
}

namespace {
// The primitives `held` (all when null) and the cell lists of the sub-regions `subs`
// (all cells when null).
template <class R>
std::uint64_t database_bytes(const render::Database<R>& db, const std::vector<std::uint32_t>* held,
                             const std::vector<std::int32_t>* subs) {
  std::uint64_t b = 0;
  auto add = [&](std::uint32_t p) {
    if (p < db.sphere_end) b += sizeof(rt::Sphere<R>);
    else if (p < db.flat_end) b += sizeof(rt::Triangle<R>);
    else if (p < db.triangle_end) b += sizeof(rt::Triangle<R>) + sizeof(render::PatchNormals<R>);
    else b += sizeof(rt::Cone<R>);
    b += sizeof(std::uint32_t);  // material index
  };
  if (held) for (std::uint32_t p : *held) add(p);
  else for (std::uint32_t p = 0; p < db.prim_count; ++p) add(p);
  b += db.materials.size() * sizeof(render::ShadeMaterial<R>);
  b += db.lights.size() * sizeof(render::ShadeLight<R>);
  b += db.globals.size() * sizeof(std::uint32_t);
  // Cell index: an offset per cell that has a list, a word per list entry, the faces.
  const accel::CellTable& ct = db.grid.cells;
  const auto& o = ct.offsets;
  std::uint64_t cells = 0, items = 0;
  if (!subs) {
    for (std::size_t i = 1; i < o.size(); ++i) cells += o[i] != o[i - 1];
    items = ct.items.size();
  } else {
    for (std::int32_t sub : *subs)
      for (std::int32_t lin : ct.cells_of_subregion(sub)) {
        const std::uint32_t n = o[static_cast<std::size_t>(lin) + 1] - o[static_cast<std::size_t>(lin)];
        cells += n != 0;
        items += n;
      }
  }
  b += 4 * (cells + items);
  for (const auto& p : db.grid.planes) b += p.size() * sizeof(R);
  return b;
}
}  // namespace

template <class R>
std::uint64_t database_bytes(const render::Database<R>& db) {
  return database_bytes(db, nullptr, nullptr);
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
  // The eye coverage (render/eye_coverage.h), as native: every worker holds the table.
  if (settings.eye_coverage)
    s.kernel.eye_cover = std::make_shared<const render::EyeCoverage>(
        render::EyeCoverage::build(full->grid, s.camera, layout));
  const std::uint64_t cover_bytes = s.kernel.eye_cover ? s.kernel.eye_cover->modelled_bytes() : 0;
  s.seed = settings.seed;
  s.samples = layout.corners ? 1u : static_cast<std::uint32_t>(layout.spp);
  s.fx_key = effects_key(render::render_effects(scene, settings), !full->lights.empty());
  const int workers = rows * cols;
  if (strategy == Strategy::farm) {
    s.db_bytes.assign(static_cast<std::size_t>(workers), database_bytes(*full) + cover_bytes);
    return s;
  }
  s.regions = std::make_shared<accel::RegionMap>(full->grid.cells, accel::ProcessorGrid{rows, cols, options.torus},
                                                 options.regions);
  s.slice_images = make_slice_images(*full);
  // Moved, never copied: a copy of a mapped array is a full-size heap array.
  static_assert(std::is_nothrow_move_constructible_v<render::Database<R>>);
  s.slices.reserve(static_cast<std::size_t>(workers));
  for (int w = 0; w < workers; ++w) {
    s.slices.push_back(restrict_database(*full, *s.regions, w, s.slice_images));
    const std::vector<std::uint32_t> held = held_primitives(*full, *s.regions, w);
    s.db_bytes.push_back(database_bytes(s.slices.back(), &held, &s.regions->subregions_of(w)) + cover_bytes);
  }
  // Slot owners: the home of the sub-region where the slot's first eye ray enters the
  // grid, so eye rays start on the worker that traces them; rays that miss the grid,
  // and every slot when the eye is inside the grid box (all rays would start in one
  // sub-region), are spread by slot number.
  const std::uint32_t slots = layout.slot_count();
  s.slot_owner.assign(slots, 0);
  s.owned_slots.assign(static_cast<std::size_t>(workers), {});
  s.launch_slots.assign(static_cast<std::size_t>(workers), {});
  const auto& box = full->grid.box;
  const bool eye_inside = box.lo.x <= 0 && box.lo.y <= 0 && box.lo.z <= 0 && box.hi.x >= 0 &&
                          box.hi.y >= 0 && box.hi.z >= 0;
  s.slot_entry_sub.assign(slots, -1);
  // The collector window: slot numbers cycle through the window's workers, centred on the
  // launcher (offsets -(w-1)/2 .. w/2 along each axis, wrapped on a torus; on a mesh
  // the window is moved inside the grid), for the slots launched at their entry
  // sub-region.
  const int win_r = options.collect_window > 0 ? std::min(options.collect_window, rows) : rows;
  const int win_c = options.collect_window > 0 ? std::min(options.collect_window, cols) : cols;
  const bool windowed = win_r < rows || win_c < cols;
  auto window_line = [&](int at, int k, int win, int dim) {
    const int first = at - (win - 1) / 2;
    if (options.torus) return (first + k + dim) % dim;
    return std::clamp(first, 0, dim - win) + k;
  };
  auto window_collector = [&](int launcher, std::uint32_t slot) {
    const int k = static_cast<int>(slot % static_cast<std::uint32_t>(win_r * win_c));
    return window_line(launcher / cols, k / win_c, win_r, rows) * cols +
           window_line(launcher % cols, k % win_c, win_c, cols);
  };
  for (std::uint32_t slot = 0; slot < slots; ++slot) {
    const int by_slot = static_cast<int>(slot % static_cast<std::uint32_t>(workers));
    int launcher = by_slot;
    bool by_entry = false;  // launched by its entry sub-region's home (else by slot number)
    {
      render::RayMessage<R> m = render::eye_ray<R>(s.camera, layout, slot, 0, s.seed);
      accel::DdaSetup<R> ds;
      R t_enter;
      if (accel::dda_begin(full->grid, rt::Ray<R>{m.origin, m.direction}, m.t_max, ds, m.dda, t_enter)) {
        const std::int32_t sub = full->grid.cells.subregion_of(m.dda.cell);
        s.slot_entry_sub[slot] = sub;
        if (!eye_inside && options.owner_by_entry) {
          launcher = s.regions->home(sub);
          by_entry = true;
        }
      }
    }
    // A slot launched by slot number is collected where it is launched: spread already,
    // and its reports (often just the background of a ray that missed) need no hop.
    const int collector = !options.collect_by_slot ? launcher
                          : windowed && by_entry   ? window_collector(launcher, slot)
                                                   : by_slot;
    s.slot_owner[slot] = static_cast<std::uint16_t>(collector);
    s.owned_slots[static_cast<std::size_t>(collector)].push_back(slot);
    s.launch_slots[static_cast<std::size_t>(launcher)].push_back(slot);
  }
  return s;
}

template std::vector<std::uint32_t> held_primitives(const render::Database<float>&, const accel::RegionMap&, int);
template std::vector<std::uint32_t> held_primitives(const render::Database<double>&, const accel::RegionMap&, int);
template SliceImages make_slice_images(const render::Database<float>&);
template SliceImages make_slice_images(const render::Database<double>&);
template render::Database<float> restrict_database(const render::Database<float>&, const accel::RegionMap&, int,
                                                   const SliceImages&);
template render::Database<double> restrict_database(const render::Database<double>&, const accel::RegionMap&, int,
                                                    const SliceImages&);
template std::uint64_t database_bytes(const render::Database<float>&);
template std::uint64_t database_bytes(const render::Database<double>&);
template SceneSetup<float> make_setup(const scene::Scene&, const render::RenderSettings&, Strategy, int, int,
                                      const SetupOptions&);
template SceneSetup<double> make_setup(const scene::Scene&, const render::RenderSettings&, Strategy, int, int,
                                       const SetupOptions&);

}  // namespace transray::fw
