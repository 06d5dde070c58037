#pragma once
// What every transputer is loaded with before the frame starts (docs/machine.md "Frame
// set-up"): the camera and film layout, the kernel parameters, and per worker either its
// restricted database (distributed: only the primitives of its regions, with the cell
// index of its own sub-regions; primitive order kept, so intersection order and every
// tie are the native renderer's) or a copy of the whole database (farm).  Built on the
// host from the same preprocess() the native renderer runs.
#include <cstdint>
#include <memory>
#include <vector>

#include "accel/region_map.h"
#include "render/camera.h"
#include "render/database.h"
#include "render/film.h"
#include "render/kernel.h"
#include "render/settings.h"
#include "scene/effects.h"

namespace transray::fw {

enum class Strategy { distributed, farm };

// The page images every restricted database of one full database is mapped over
// (accel/paged_vector.h, restrict_database below).
struct SliceImages {
  std::shared_ptr<const accel::PageImage> poison, offsets, material;
};

template <class R>
struct SceneSetup {
  Strategy strategy = Strategy::distributed;
  std::shared_ptr<const render::Database<R>> full;  // the whole database (native preprocess)
  render::CameraFrame camera;
  render::FilmLayout layout;
  render::KernelParams kernel;
  std::uint64_t seed = 0;
  std::uint32_t samples = 1;    // eye rays per slot
  int fx_key = 0;               // effects instantiation (shadows 8, highlights 4, reflect 2, refract 1)
  int rows = 1, cols = 1;
  // Distributed only.
  std::shared_ptr<const accel::RegionMap> regions;
  std::vector<render::Database<R>> slices;              // per worker: restricted database
  SliceImages slice_images;                             // what the restricted databases map
  std::vector<std::vector<std::uint32_t>> owned_slots;  // per worker: slots it collects (film, credit)
  std::vector<std::vector<std::uint32_t>> launch_slots; // per worker: slots whose eye rays it launches
  std::vector<std::uint16_t> slot_owner;                // per slot: its collector
  std::vector<std::int32_t> slot_entry_sub;             // per slot: sub-region its eye ray (sample 0) enters, -1 none
  // Modelled memory of each worker's database (bytes), for allocation and refusal.
  std::vector<std::uint64_t> db_bytes;

  int workers() const { return rows * cols; }
};

struct SetupOptions {
  accel::RegionOptions regions;
  // The machine's grid is a torus (else a mesh): hop counts for the nearest owner of a
  // sub-region, and whether the collector window wraps round or stays inside the grid.
  bool torus = true;
  // Who launches a slot's eye rays: the home of the entry sub-region (eye rays start
  // where they are traced) or interleaved by slot number (eye-ray generation spread evenly).
  bool owner_by_entry = true;
  // Who collects a slot (its film, its credit, the display's reads): the launcher, or
  // interleaved by slot number, so that the reports of a view whose eye rays enter
  // through a few sub-regions do not all go to their few homes.
  bool collect_by_slot = true;
  // With collect_by_slot: the collectors of the slots a worker launches at their entry
  // sub-region lie in a window of collect_window x collect_window workers around it
  // (clipped to the grid), so that on a large machine the reports stay a few hops from
  // where their rays were traced.  0, or a window that covers the grid, spreads them over
  // the whole machine (slot % workers).  A slot launched by slot number (its eye ray
  // misses the grid, or the eye is inside it) is collected by its launcher, slot %
  // workers, in every case.
  int collect_window = 0;
};

// Preprocesses `scene` exactly as render_native does for `settings` (resolved) and
// prepares every worker.
template <class R>
SceneSetup<R> make_setup(const scene::Scene& scene, const render::RenderSettings& settings,
                         Strategy strategy, int rows, int cols, const SetupOptions& options = {});

// Poison (all bits set) as long as the longest per-primitive or cell-list array of
// `full`, and its cell offsets and material words, which every worker's database has
// unchanged.
template <class R>
SliceImages make_slice_images(const render::Database<R>& full);

// The primitives worker `w` holds: its regions' and the global ones, ascending.
template <class R>
std::vector<std::uint32_t> held_primitives(const render::Database<R>& full, const accel::RegionMap& map, int w);

// Worker `w`'s restricted database.  It keeps the full database's layout: primitive
// numbers stay global (a ray message names the global primitive it hit at launch) and so
// do cell-list positions.  It holds the primitives of its regions and the global ones
// (replicated everywhere), and the cell lists of its own sub-regions.  Everything else is
// poisoned (all bits set): a primitive slot it does not hold is NaN in every real, so
// touching one could never produce the native image; an entry of another sub-region's
// cell list names no primitive.  The offsets are the full ones.  Built from the regions
// alone, mapped over `images` so that only what the worker holds costs host memory, and
// without the grid's skip table (the walk goes cell by cell there: same states, counts
// and charged work).
template <class R>
render::Database<R> restrict_database(const render::Database<R>& full, const accel::RegionMap& map, int w,
                                      const SliceImages& images);

// Bytes a database occupies in a worker's memory: primitives, materials, lights and the
// cell index of the cells it holds.
template <class R>
std::uint64_t database_bytes(const render::Database<R>& db);

// The key of trace_dispatch (render/native_trace_impl.h): which kernel instantiation.
int effects_key(const scene::Effects& e, bool has_lights);

extern template SceneSetup<float> make_setup(const scene::Scene&, const render::RenderSettings&, Strategy,
                                             int, int, const SetupOptions&);
extern template SceneSetup<double> make_setup(const scene::Scene&, const render::RenderSettings&, Strategy,
                                              int, int, const SetupOptions&);

}  // namespace transray::fw
