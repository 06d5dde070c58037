#define BOOST_TEST_MODULE firmware_setup
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cstring>
#include <cstdlib>
#include <map>
#include <set>

#include "common/source_dir.h"
#include "firmware/poison.h"
#include "firmware/setup.h"
#include "render/native_renderer.h"
#include "scene/nff_reader.h"

// A worker's restricted database is built from its regions alone; it must be exactly
// what its definition says: the full database with every primitive it does not hold
// poisoned and the list entries of every cell outside its sub-regions poisoned (the
// worker never gets a copy of the whole database, so this is checked here against one
// made in the test).

using namespace transray;

namespace {

template <class A, class B>
bool same_bytes(const A& a, const B& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(typename A::value_type)) == 0);
}

// The definition: copy, poison what is not held: the primitives and the entries of the
// cells outside the owned sub-regions (all bits set: no primitive has that number).
template <class R>
render::Database<R> by_definition(const render::Database<R>& full, const accel::RegionMap& map, int w) {
  render::Database<R> d = full;
  std::vector<char> keep(full.prim_count, 0);
  for (std::uint32_t p : map.primitives_of(w)) keep[p] = 1;
  for (std::uint32_t g : full.globals) keep[g] = 1;
  for (std::uint32_t p = 0; p < full.prim_count; ++p)
    if (!keep[p]) fw::poison_primitive(d, p);
  const accel::CellTable& fc = full.grid.cells;
  accel::CellTable& c = d.grid.cells;
  for (std::int32_t z = 0, lin = 0; z < fc.res[2]; ++z)
    for (std::int32_t y = 0; y < fc.res[1]; ++y)
      for (std::int32_t x = 0; x < fc.res[0]; ++x, ++lin) {
        const std::int32_t cell[3] = {x, y, z};
        BOOST_REQUIRE_EQUAL(fc.linear(cell), lin);
        if (!map.owns(w, fc.subregion_of(cell)))
          std::fill(c.items.begin() + fc.offsets[static_cast<std::size_t>(lin)],
                    c.items.begin() + fc.offsets[static_cast<std::size_t>(lin) + 1], fw::poison_item);
      }
  return d;
}

template <class R>
void check_scene(const std::string& file, int rows, int cols, accel::RegionMode mode) {
  const scene::Scene scene = scene::read_nff_file(tb::spd_dir() + "/" + file);
  render::RenderSettings settings;
  settings.width = settings.height = 8;
  settings.resolution_given = true;
  settings.precision = std::is_same_v<R, double> ? render::Precision::double_ : render::Precision::single_;
  render::resolve(settings, scene);
  fw::SetupOptions so;
  so.regions.mode = mode;
  const fw::SceneSetup<R> s = fw::make_setup<R>(scene, settings, fw::Strategy::distributed, rows, cols, so);
  const render::Database<R>& full = *s.full;
  BOOST_REQUIRE_EQUAL(s.slices.size(), static_cast<std::size_t>(rows * cols));
  std::uint64_t items = 0;
  for (int w = 0; w < rows * cols; ++w) {
    BOOST_TEST_CONTEXT(file << " " << rows << "x" << cols << " worker " << w) {
      const render::Database<R>& got = s.slices[static_cast<std::size_t>(w)];
      const render::Database<R> want = by_definition(full, *s.regions, w);
      BOOST_TEST(same_bytes(got.spheres, want.spheres));
      BOOST_TEST(same_bytes(got.triangles, want.triangles));
      BOOST_TEST(same_bytes(got.patch_normals, want.patch_normals));
      BOOST_TEST(same_bytes(got.cones, want.cones));
      BOOST_TEST(same_bytes(got.material, want.material));
      BOOST_TEST(same_bytes(got.materials, want.materials));
      BOOST_TEST(same_bytes(got.lights, want.lights));
      BOOST_TEST(got.globals == want.globals);
      BOOST_TEST((got.sphere_end == want.sphere_end && got.flat_end == want.flat_end &&
                  got.triangle_end == want.triangle_end && got.prim_count == want.prim_count));
      const accel::CellTable& a = got.grid.cells;
      const accel::CellTable& b = want.grid.cells;
      BOOST_TEST(same_bytes(a.offsets, b.offsets));
      BOOST_TEST(same_bytes(a.items, b.items));
      BOOST_TEST((a.res == b.res && a.sub == b.sub && a.block == b.block && a.stride == b.stride));
      BOOST_TEST((a.sub_coord == b.sub_coord));
      BOOST_TEST((got.grid.planes == want.grid.planes));
      BOOST_TEST(std::memcmp(&got.grid.box, &want.grid.box, sizeof got.grid.box) == 0);
      // No skip table on a worker (the walk is then cell by cell, with the same result).
      BOOST_TEST(a.skip.empty());
      // The modelled footprint: the held primitives (and their material words), the
      // shared tables, the held cells' offsets and lists, the faces (never the skip table).
      std::vector<char> keep(full.prim_count, 0);
      for (std::uint32_t p : s.regions->primitives_of(w)) keep[p] = 1;
      for (std::uint32_t g : full.globals) keep[g] = 1;
      std::uint64_t bytes = 0;
      for (std::uint32_t p = 0; p < full.prim_count; ++p) {
        if (!keep[p]) continue;
        bytes += 4 + (p < full.sphere_end     ? sizeof(rt::Sphere<R>)
                      : p < full.flat_end     ? sizeof(rt::Triangle<R>)
                      : p < full.triangle_end ? sizeof(rt::Triangle<R>) + sizeof(render::PatchNormals<R>)
                                              : sizeof(rt::Cone<R>));
      }
      bytes += full.materials.size() * sizeof(render::ShadeMaterial<R>) +
               full.lights.size() * sizeof(render::ShadeLight<R>) + 4 * full.globals.size();
      std::uint64_t cells = 0, held_items = 0;
      for (std::size_t i = 1; i < b.offsets.size(); ++i) {
        const std::uint32_t n = b.offsets[i] - b.offsets[i - 1];
        if (n == 0 || b.items[b.offsets[i - 1]] == fw::poison_item) continue;  // a poisoned list
        ++cells;
        held_items += n;
      }
      bytes += 4 * (cells + held_items);
      for (const auto& pl : full.grid.planes) bytes += pl.size() * sizeof(R);
      // The eye coverage (render/eye_coverage.h): a bit per slot, when it is on.
      BOOST_REQUIRE(s.kernel.eye_cover);
      bytes += s.kernel.eye_cover->all() ? 0 : (s.layout.slot_count() + 7) / 8;
      BOOST_TEST(s.db_bytes[static_cast<std::size_t>(w)] == bytes);
      items += held_items;
    }
  }
  // Every cell list of the full grid is held somewhere (at least once).
  BOOST_TEST(items >= full.grid.cells.items.size());
}

}  // namespace

BOOST_AUTO_TEST_CASE(restricted_databases_by_definition) {
  check_scene<float>("balls-s1.nff", 2, 2, accel::RegionMode::uniform);
  check_scene<float>("teapot-s2.nff", 3, 2, accel::RegionMode::adaptive);  // patches
  check_scene<double>("rings-s2.nff", 4, 4, accel::RegionMode::uniform);   // cylinders (cones)
  check_scene<float>("tetra-s2.nff", 1, 1, accel::RegionMode::uniform);
}

// Slot collectors (SetupOptions::collect_window): on a torus larger than the window a
// slot's collector lies within the window centred on its launcher (offsets -(w-1)/2 ..
// w/2 along each axis, wrapped), and a slot launched by slot number is collected by its
// launcher; a window that covers the grid, or 0, means slot number mod workers;
// collect_by_slot=false means the launcher.  And the per-worker lists agree
// with the per-slot owner.
namespace {

struct Collection {
  std::vector<int> launcher;  // per slot
  fw::SceneSetup<float> setup;
};

Collection collect(int rows, int cols, bool by_slot, int window, bool torus = true) {
  scene::Scene scene = scene::read_nff_file(tb::spd_dir() + "/mount-s3.nff");
  render::RenderSettings settings;
  settings.width = settings.height = 40;
  settings.resolution_given = true;
  render::resolve(settings, scene);
  fw::SetupOptions so;
  so.collect_by_slot = by_slot;
  so.collect_window = window;
  so.torus = torus;
  Collection c{{}, fw::make_setup<float>(scene, settings, fw::Strategy::distributed, rows, cols, so)};
  c.launcher.assign(c.setup.slot_owner.size(), -1);
  for (std::size_t w = 0; w < c.setup.launch_slots.size(); ++w)
    for (std::uint32_t slot : c.setup.launch_slots[w]) c.launcher[slot] = static_cast<int>(w);
  for (std::size_t w = 0; w < c.setup.owned_slots.size(); ++w)
    for (std::uint32_t slot : c.setup.owned_slots[w]) BOOST_TEST(c.setup.slot_owner[slot] == w);
  std::size_t owned = 0;
  for (const auto& o : c.setup.owned_slots) owned += o.size();
  BOOST_TEST(owned == c.setup.slot_owner.size());
  return c;
}

// Signed torus offset from a to b along an axis of n, in -(n-1)/2 .. n/2.
int wrapped(int a, int b, int n) {
  int d = ((b - a) % n + n) % n;
  return d > n / 2 ? d - n : d;
}

}  // namespace

// On a mesh the window does not wrap round: it is moved inside the grid, so a collector
// is never across an edge from its launcher, and it is still window x window workers.
BOOST_AUTO_TEST_CASE(mesh_collector_window_stays_inside_the_grid) {
  const int rows = 6, cols = 8;
  for (int window : {2, 3, 4}) {
    BOOST_TEST_CONTEXT("window " << window) {
      const Collection c = collect(rows, cols, true, window, false);
      std::map<int, std::set<int>> collectors;  // per launcher
      std::map<int, std::size_t> launched;
      for (std::size_t slot = 0; slot < c.launcher.size(); ++slot) {
        const int l = c.launcher[slot], o = c.setup.slot_owner[slot];
        if (c.setup.slot_entry_sub[slot] < 0) continue;  // launched by slot number
        // Plain offsets: at most a window apart, no wrapping.
        BOOST_TEST(std::abs(o / cols - l / cols) < window);
        BOOST_TEST(std::abs(o % cols - l % cols) < window);
        collectors[l].insert(o);
        ++launched[l];
      }
      int edge = 0;
      for (const auto& [l, n] : launched) {
        if (n < static_cast<std::size_t>(8 * window * window)) continue;
        BOOST_TEST(collectors[l].size() == static_cast<std::size_t>(window * window));
        const int lr = l / cols, lc = l % cols;
        // A launcher on an edge has its window on the inside.
        if (lr == 0 || lc == 0 || lr == rows - 1 || lc == cols - 1) {
          ++edge;
          for (int o : collectors[l]) {
            if (lr == 0) BOOST_TEST(o / cols < window);
            if (lc == 0) BOOST_TEST(o % cols < window);
            if (lr == rows - 1) BOOST_TEST(o / cols >= rows - window);
            if (lc == cols - 1) BOOST_TEST(o % cols >= cols - window);
          }
        }
      }
      BOOST_TEST(edge > 0);
    }
  }
}

BOOST_AUTO_TEST_CASE(slot_collectors_stay_in_their_window) {
  const int rows = 6, cols = 8;
  for (int window : {2, 3, 4}) {
    BOOST_TEST_CONTEXT("window " << window) {
      const Collection c = collect(rows, cols, true, window);
      std::map<int, std::set<int>> collectors;  // per launcher
      std::map<int, std::size_t> launched;
      std::size_t missed = 0;
      for (std::size_t slot = 0; slot < c.launcher.size(); ++slot) {
        const int l = c.launcher[slot], o = c.setup.slot_owner[slot];
        BOOST_REQUIRE(l >= 0);
        const int dr = wrapped(l / cols, o / cols, rows), dc = wrapped(l % cols, o % cols, cols);
        BOOST_TEST((dr >= -(window - 1) / 2 && dr <= window / 2));
        BOOST_TEST((dc >= -(window - 1) / 2 && dc <= window / 2));
        collectors[l].insert(o);
        ++launched[l];
        // Launched by slot number (the eye ray misses the grid): collected there.
        if (c.setup.slot_entry_sub[slot] < 0) {
          ++missed;
          BOOST_TEST(o == static_cast<int>(slot % (rows * cols)));
          BOOST_TEST(o == l);
        }
      }
      BOOST_TEST(missed > 0);
      // Spread: a launcher of many slots has them collected by its whole window.
      int busy = 0;
      for (const auto& [l, n] : launched)
        if (n >= static_cast<std::size_t>(8 * window * window)) {
          ++busy;
          BOOST_TEST(collectors[l].size() == static_cast<std::size_t>(window * window));
        }
      BOOST_TEST(busy > 0);
    }
  }
  // A window as large as the grid, and 0: slot number mod workers.
  for (int window : {0, 8, 100}) {
    const Collection c = collect(rows, cols, true, window);
    for (std::size_t slot = 0; slot < c.launcher.size(); ++slot)
      BOOST_TEST(c.setup.slot_owner[slot] == slot % (rows * cols));
  }
  // Not by slot: the launcher, whatever the window.
  const Collection c = collect(rows, cols, false, 2);
  for (std::size_t slot = 0; slot < c.launcher.size(); ++slot) BOOST_TEST(c.setup.slot_owner[slot] == c.launcher[slot]);
}
