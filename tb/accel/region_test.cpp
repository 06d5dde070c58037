#define BOOST_TEST_MODULE accel_region
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <iostream>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "accel/dda.h"
#include "accel/grid.h"
#include "accel/mailbox.h"
#include "accel/region_map.h"

using namespace transray;
using accel::CellTable;
using accel::RegionMap;
using accel::RegionMode;
using accel::RegionOptions;
using accel::ProcessorGrid;

namespace {

accel::Grid<double> scene(int n, std::array<int32_t, 3> sub, double cluster, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<rt::Bounds3<double>> b;
  // A few big objects spanning the box plus n small ones; `cluster` < 1 packs the small
  // ones into a corner (a scene with load disparities).
  for (int i = 0; i < n; ++i) {
    const double r = 0.05 + 0.2 * u(rng);
    rt::Bounds3<double> x;
    for (int a = 0; a < 3; ++a) {
      const double c = u(rng) * 10 * cluster;
      x.lo[a] = c - r;
      x.hi[a] = c + r;
    }
    b.push_back(x);
  }
  b.push_back({rt::Vec3<double>(0, 0, 0), rt::Vec3<double>(10, 10, 0.01)});  // floor
  accel::GridOptions o;
  o.subregions = sub;
  return accel::build_grid(b, o);
}

std::vector<uint32_t> cell_prims_of_subregion(const CellTable& t, int32_t s) { return t.primitives_of_subregion(s); }

void check_common(const CellTable& t, const RegionMap& m) {
  const int32_t S = t.subregion_count(), P = m.processors().size();
  BOOST_REQUIRE_EQUAL(m.subregion_count(), S);
  // Regions partition the sub-regions; the boxes agree with region_of.
  std::vector<int> covered(S, 0);
  for (int32_t r = 0; r < m.region_count(); ++r) {
    const accel::Region& reg = m.region(r);
    BOOST_REQUIRE(!reg.owners.empty());
    BOOST_REQUIRE(std::is_sorted(reg.owners.begin(), reg.owners.end()));
    for (int32_t z = reg.lo[2]; z < reg.hi[2]; ++z)
      for (int32_t y = reg.lo[1]; y < reg.hi[1]; ++y)
        for (int32_t x = reg.lo[0]; x < reg.hi[0]; ++x) {
          const int32_t s = t.subregion_id(x, y, z);
          ++covered[s];
          BOOST_REQUIRE_EQUAL(m.region_of(s), r);
        }
  }
  for (int c : covered) BOOST_REQUIRE_EQUAL(c, 1);
  // Every sub-region owned; home among the owners; owns() agrees with owners().
  for (int32_t s = 0; s < S; ++s) {
    const auto& o = m.owners(s);
    BOOST_REQUIRE(std::binary_search(o.begin(), o.end(), m.home(s)));
    for (int32_t p = 0; p < P; ++p) BOOST_REQUIRE_EQUAL(m.owns(p, s), std::binary_search(o.begin(), o.end(), p));
    for (int32_t from = 0; from < P; ++from) {
      const int32_t n = m.nearest_owner(s, from);
      BOOST_REQUIRE(m.owns(n, s));
      for (int32_t q : o) BOOST_REQUIRE(m.processors().distance(from, n) <= m.processors().distance(from, q));
    }
  }
  // Restricted databases: every owner of a sub-region holds every primitive of its
  // cells, and nothing outside its regions.
  for (int32_t p = 0; p < P; ++p) {
    const auto& db = m.primitives_of(p);
    BOOST_REQUIRE(std::is_sorted(db.begin(), db.end()));
    std::set<uint32_t> need;
    for (int32_t s : m.subregions_of(p)) {
      BOOST_REQUIRE(m.owns(p, s));
      for (uint32_t q : cell_prims_of_subregion(t, s)) need.insert(q);
    }
    BOOST_REQUIRE(std::vector<uint32_t>(need.begin(), need.end()) == db);
    int32_t nsubs = 0;
    for (int32_t r : m.regions_of(p)) {
      const accel::Region& reg = m.region(r);
      BOOST_REQUIRE(std::binary_search(reg.owners.begin(), reg.owners.end(), p));
      nsubs += (reg.hi[0] - reg.lo[0]) * (reg.hi[1] - reg.lo[1]) * (reg.hi[2] - reg.lo[2]);
    }
    BOOST_REQUIRE_EQUAL(nsubs, static_cast<int32_t>(m.subregions_of(p).size()));
    // db_bytes = per-primitive bytes + cell index (offset word + item words per cell).
    uint64_t index = 0;
    for (int32_t s : m.subregions_of(p)) {
      const auto sc = t.subregion_coords(s);
      for (int32_t z = sc[2] * t.block[2]; z < (sc[2] + 1) * t.block[2]; ++z)
        for (int32_t y = sc[1] * t.block[1]; y < (sc[1] + 1) * t.block[1]; ++y)
          for (int32_t x = sc[0] * t.block[0]; x < (sc[0] + 1) * t.block[0]; ++x) {
            const int32_t c = t.linear(x, y, z);
            index += 4 * (1 + t.offsets[c + 1] - t.offsets[c]);
          }
    }
    BOOST_REQUIRE_EQUAL(m.index_bytes(p), index);
    BOOST_REQUIRE_EQUAL(m.db_bytes(p, [](uint32_t q) { return 40 + q % 3; }),
                        index + std::accumulate(db.begin(), db.end(), uint64_t{0},
                                                [](uint64_t a, uint32_t q) { return a + 40 + q % 3; }));
  }
}

// Face-adjacent sub-regions have homes at torus distance <= 1.
void check_neighbours(const CellTable& t, const RegionMap& m) {
  for (int32_t z = 0; z < t.sub[2]; ++z)
    for (int32_t y = 0; y < t.sub[1]; ++y)
      for (int32_t x = 0; x < t.sub[0]; ++x) {
        const int32_t s = t.subregion_id(x, y, z);
        const int32_t c[3] = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          if (c[a] + 1 >= t.sub[a]) continue;
          int32_t n[3] = {x, y, z};
          ++n[a];
          const int32_t s2 = t.subregion_id(n[0], n[1], n[2]);
          BOOST_REQUIRE_MESSAGE(m.processors().distance(m.home(s), m.home(s2)) <= 1,
                                "sub-regions " << s << " and " << s2 << " are neighbours, homes "
                                               << m.home(s) << " and " << m.home(s2) << " are not");
        }
      }
}

}  // namespace

BOOST_AUTO_TEST_CASE(torus_distance_wraps) {
  const ProcessorGrid t{4, 8};
  BOOST_CHECK_EQUAL(t.distance(t.id(0, 0), t.id(0, 7)), 1);
  BOOST_CHECK_EQUAL(t.distance(t.id(0, 0), t.id(3, 0)), 1);
  BOOST_CHECK_EQUAL(t.distance(t.id(1, 1), t.id(3, 5)), 6);
  BOOST_CHECK_EQUAL(t.distance(5, 5), 0);
}

BOOST_AUTO_TEST_CASE(mesh_distance_does_not_wrap) {
  const ProcessorGrid m{4, 8, false};
  BOOST_CHECK_EQUAL(m.distance(m.id(0, 0), m.id(0, 7)), 7);
  BOOST_CHECK_EQUAL(m.distance(m.id(0, 0), m.id(3, 0)), 3);
  BOOST_CHECK_EQUAL(m.distance(m.id(1, 1), m.id(3, 5)), 6);
}

namespace {
// Face-adjacent sub-region pairs whose homes differ: the rays that must leave a worker.
int cut_pairs(const CellTable& t, const RegionMap& m) {
  int cut = 0;
  for (int32_t s = 0; s < t.subregion_count(); ++s) {
    const auto c = t.subregion_coords(s);
    for (int a = 0; a < 3; ++a) {
      if (c[a] + 1 >= t.sub[a]) continue;
      auto n = c;
      ++n[a];
      cut += m.home(s) != m.home(t.subregion_id(n[0], n[1], n[2]));
    }
  }
  return cut;
}
}  // namespace

// Every allocation on tori and meshes: a partition with owners everywhere, neighbours'
// homes one hop apart where the allocation promises it (region_map.h), every processor
// working.
BOOST_AUTO_TEST_CASE(every_allocation_on_tori_and_meshes) {
  using accel::Allocation;
  const auto g = scene(3000, {8, 8, 8}, 1.0);
  const CellTable& t = g.cells;
  for (const Allocation a : {Allocation::wrapped, Allocation::folded, Allocation::blocked})
    for (const bool torus : {true, false})
      for (auto [rows, cols] : {std::pair{1, 1}, {2, 2}, {4, 4}, {8, 8}, {2, 8}, {3, 5}, {16, 16}}) {
        BOOST_TEST_CONTEXT("allocation " << static_cast<int>(a) << (torus ? " torus " : " mesh ") << rows << "x"
                                         << cols) {
          RegionOptions o;
          o.allocation = a;
          const ProcessorGrid grid{rows, cols, torus};
          const RegionMap m(t, grid, o);
          check_common(t, m);
          // Blocked replicas are runs of lines: neighbours are a run apart when an axis
          // has fewer keys (8 rows of sub-regions) than the grid has lines.
          const bool adjacent = (torus || a != Allocation::wrapped) && (a != Allocation::blocked || rows <= 8);
          if (adjacent) check_neighbours(t, m);
          for (int32_t p = 0; p < grid.size(); ++p) BOOST_CHECK(!m.subregions_of(p).empty());
        }
      }
}

// Blocked keeps neighbours on one worker: far fewer face-adjacent pairs are split than
// with the spreading allocations, and each worker's homes are one box of the lattice.
BOOST_AUTO_TEST_CASE(blocked_keeps_neighbours_together) {
  using accel::Allocation;
  const auto g = scene(3000, {16, 8, 1}, 1.0);
  const CellTable& t = g.cells;
  BOOST_REQUIRE(t.sub == (std::array<int32_t, 3>{16, 8, 1}));
  RegionOptions o;
  o.allocation = Allocation::blocked;
  const ProcessorGrid grid{4, 8, false};
  const RegionMap blocked(t, grid, o);
  check_common(t, blocked);
  for (int32_t y = 0; y < 8; ++y)
    for (int32_t x = 0; x < 16; ++x) {
      const int32_t p = blocked.home(t.subregion_id(x, y, 0));
      BOOST_CHECK_EQUAL(grid.col(p), x / 2);
      BOOST_CHECK_EQUAL(grid.row(p), y / 2);
    }
  o.allocation = Allocation::wrapped;
  const RegionMap wrapped(t, ProcessorGrid{4, 8}, o);
  o.allocation = Allocation::folded;
  const RegionMap folded(t, grid, o);
  // 16x8 sub-regions: 15*8 + 16*7 = 232 face-adjacent pairs.  Blocked in 2x2 blocks
  // splits 7*8 + 16*3 of them; the spreading allocations split every one, but where a
  // fold keeps the two on one processor (8 per row at columns 7|8 for folded).
  BOOST_CHECK_EQUAL(cut_pairs(t, blocked), 7 * 8 + 16 * 3);
  BOOST_CHECK_EQUAL(cut_pairs(t, wrapped), 232);
  BOOST_CHECK_EQUAL(cut_pairs(t, folded), 232 - 8 - 16 * 1);
}

// Folded spreads like figure 3 without a wrap-around link: the 8 columns of sub-regions
// 0..7 and those of 8..15 each cover all 8 processor columns, mirrored (the scene's
// sub-regions 7 and 8 sit on the same processor), and neighbours are one mesh hop apart.
BOOST_AUTO_TEST_CASE(folded_mapping_mirrors_at_the_edges) {
  const auto g = scene(4000, {16, 8, 1}, 1.0);
  const CellTable& t = g.cells;
  RegionOptions o;
  o.allocation = accel::Allocation::folded;
  const ProcessorGrid mesh{4, 8, false};
  const RegionMap m(t, mesh, o);
  check_common(t, m);
  check_neighbours(t, m);
  for (int32_t y = 0; y < 8; ++y)
    for (int32_t x = 0; x < 16; ++x) {
      const int32_t p = m.home(t.subregion_id(x, y, 0));
      BOOST_CHECK_EQUAL(mesh.col(p), x < 8 ? x : 15 - x);
      BOOST_CHECK_EQUAL(mesh.row(p), y % 8 < 4 ? y % 8 : 7 - y % 8);
    }
  // Load spreading: the 8x4 windows at multiples of the grid cover all 32 processors.
  for (int32_t y0 : {0, 4})
    for (int32_t x0 : {0, 8}) {
      std::set<int32_t> procs;
      for (int32_t y = y0; y < y0 + 4; ++y)
        for (int32_t x = x0; x < x0 + 8; ++x) procs.insert(m.home(t.subregion_id(x, y, 0)));
      BOOST_CHECK_EQUAL(procs.size(), 32u);
    }
}

BOOST_AUTO_TEST_CASE(uniform_allocation_on_many_tori) {
  const auto g = scene(3000, {8, 8, 8}, 1.0);
  const CellTable& t = g.cells;
  for (const ProcessorGrid tor : {ProcessorGrid{1, 1}, ProcessorGrid{2, 2}, ProcessorGrid{4, 4}, ProcessorGrid{8, 8}, ProcessorGrid{2, 8}, ProcessorGrid{3, 5}, ProcessorGrid{16, 16}}) {
    BOOST_TEST_CONTEXT("torus " << tor.rows << "x" << tor.cols) {
      const RegionMap m(t, tor);
      check_common(t, m);
      check_neighbours(t, m);
      BOOST_CHECK_EQUAL(m.region_count(), t.subregion_count());
      // Sub-region count a multiple of the processor count: perfectly balanced homes,
      // and no replication.
      if (8 % tor.rows == 0 && 8 % tor.cols == 0) {
        std::vector<int> homes(tor.size(), 0);
        for (int32_t s = 0; s < t.subregion_count(); ++s) {
          ++homes[m.home(s)];
          BOOST_CHECK_EQUAL(m.owners(s).size(), 1u);
        }
        for (int h : homes) BOOST_CHECK_EQUAL(h, t.subregion_count() / tor.size());
      }
      // More processors than sub-regions along an axis: replicated, every processor used.
      for (int32_t p = 0; p < tor.size(); ++p) BOOST_CHECK(!m.subregions_of(p).empty());
    }
  }
}

// Figure 3: consecutive regions along a row of the scene go to consecutive processors of a
// torus row, wrapping, so regions sub-region 7 and 8 of a 16-wide scene sit on the first
// and last processors (opposite edges, joined by the torus).
BOOST_AUTO_TEST_CASE(wrapped_mapping_like_figure_3) {
  const auto g = scene(4000, {16, 8, 1}, 1.0);
  const CellTable& t = g.cells;
  BOOST_REQUIRE(t.sub == (std::array<int32_t, 3>{16, 8, 1}));
  const ProcessorGrid tor{4, 8};
  const RegionMap m(t, tor);
  check_common(t, m);
  check_neighbours(t, m);
  BOOST_CHECK(m.axes()[0] == 0 && m.axes()[1] == 1);
  for (int32_t y = 0; y < 8; ++y)
    for (int32_t x = 0; x < 16; ++x) {
      const int32_t p = m.home(t.subregion_id(x, y, 0));
      BOOST_CHECK_EQUAL(tor.col(p), x % 8);
      BOOST_CHECK_EQUAL(tor.row(p), y % 4);
    }
  // Load spreading: any 8x4 window of sub-regions covers all 32 processors.
  for (int32_t y0 = 0; y0 + 4 <= 8; ++y0)
    for (int32_t x0 = 0; x0 + 8 <= 16; ++x0) {
      std::set<int32_t> procs;
      for (int32_t y = y0; y < y0 + 4; ++y)
        for (int32_t x = x0; x < x0 + 8; ++x) procs.insert(m.home(t.subregion_id(x, y, 0)));
      BOOST_CHECK_EQUAL(procs.size(), 32u);
    }
}

BOOST_AUTO_TEST_CASE(uniform_fixed_blocks) {
  const auto g = scene(3000, {8, 8, 8}, 1.0);
  const CellTable& t = g.cells;
  RegionOptions o;
  o.block = {2, 2, 2};
  const RegionMap m(t, ProcessorGrid{4, 4}, o);
  check_common(t, m);
  BOOST_CHECK_EQUAL(m.region_count(), 64);
  for (int32_t r = 0; r < m.region_count(); ++r) {
    const auto& reg = m.region(r);
    for (int a = 0; a < 3; ++a) BOOST_CHECK_EQUAL(reg.hi[a] - reg.lo[a], 2);
    BOOST_CHECK_EQUAL(reg.owners.size(), 1u);
  }
  for (int32_t p = 0; p < 16; ++p) BOOST_CHECK_EQUAL(m.regions_of(p).size(), 4u);
  BOOST_CHECK_THROW(RegionMap(t, ProcessorGrid{0, 4}), std::invalid_argument);
  o.block = {0, 1, 1};
  BOOST_CHECK_THROW(RegionMap(t, ProcessorGrid{2, 2}, o), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(adaptive_merges_sparse_space_and_replicates) {
  const auto g = scene(2000, {8, 8, 8}, 0.3);  // objects packed into one corner
  const CellTable& t = g.cells;
  RegionOptions o;
  o.mode = RegionMode::adaptive;
  o.adaptive_max_primitives = 8;
  for (const ProcessorGrid tor : {ProcessorGrid{2, 2}, ProcessorGrid{4, 4}, ProcessorGrid{8, 8}}) {
    const RegionMap m(t, tor, o);
    check_common(t, m);
    check_neighbours(t, m);
    BOOST_CHECK(m.region_count() < t.subregion_count());
    int merged = 0;
    for (int32_t r = 0; r < m.region_count(); ++r) {
      const auto& reg = m.region(r);
      const int n = (reg.hi[0] - reg.lo[0]) * (reg.hi[1] - reg.lo[1]) * (reg.hi[2] - reg.lo[2]);
      if (n > 1) {
        ++merged;
        BOOST_CHECK(reg.primitives <= o.adaptive_max_primitives);
      }
      // A region is held by the home of each of its sub-regions.
      for (int32_t z = reg.lo[2]; z < reg.hi[2]; ++z)
        for (int32_t y = reg.lo[1]; y < reg.hi[1]; ++y)
          for (int32_t x = reg.lo[0]; x < reg.hi[0]; ++x)
            BOOST_CHECK(std::binary_search(reg.owners.begin(), reg.owners.end(), m.home(t.subregion_id(x, y, z))));
    }
    BOOST_CHECK(merged > 0);
    // The dense corner keeps single sub-regions.
    BOOST_CHECK_EQUAL(m.owners(t.subregion_id(0, 0, 0)).size(), 1u);
    std::size_t max_db = 0, max_uni = 0;
    const RegionMap uni(t, tor);
    for (int32_t p = 0; p < tor.size(); ++p) {
      max_db = std::max(max_db, m.primitives_of(p).size());
      max_uni = std::max(max_uni, uni.primitives_of(p).size());
    }
    std::cout << "adaptive " << tor.rows << "x" << tor.cols << ": " << m.region_count() << " regions for "
              << t.subregion_count() << " sub-regions; largest restricted database " << max_db
              << " primitives (uniform " << max_uni << ")\n";
  }
}

// The machine's walk, simulated: each processor tests only primitives of its restricted
// database, with its own mailbox, and forwards (ray, DDA state) at a foreign sub-region.
// The number of tests and the hit equal those of one uninterrupted native walk, for any
// torus and both region modes.
namespace {

struct Walk {
  uint64_t tests = 0;
  double t = std::numeric_limits<double>::infinity();
  int32_t prim = -1;
  int handovers = 0;
};

bool hit_sphere(const rt::Bounds3<double>& b, const rt::Ray<double>& r, double& t) {
  // The primitive is the sphere inscribed in its (cubic-ish) bounds.
  double c[3], rad = 0.5 * (b.hi[0] - b.lo[0]);
  for (int a = 0; a < 3; ++a) c[a] = 0.5 * (b.lo[a] + b.hi[a]);
  double oc[3], bq = 0, cq = 0, aq = 0;
  for (int a = 0; a < 3; ++a) {
    oc[a] = r.origin[a] - c[a];
    aq += r.direction[a] * r.direction[a];
    bq += oc[a] * r.direction[a];
    cq += oc[a] * oc[a];
  }
  cq -= rad * rad;
  const double disc = bq * bq - aq * cq;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  double t0 = (-bq - s) / aq, t1 = (-bq + s) / aq;
  t = t0 > 0 ? t0 : t1;
  return t > 0;
}

template <class Owner>
Walk walk_machine(const accel::Grid<double>& g, const std::vector<rt::Bounds3<double>>& prims, const rt::Ray<double>& r,
                  std::vector<accel::Mailbox>& boxes, const Owner& owner_of, const RegionMap* map) {
  Walk w;
  accel::DdaSetup<double> s;
  accel::DdaState<double> st;
  double te;
  if (!accel::dda_begin(g, r, std::numeric_limits<double>::infinity(), s, st, te)) return w;
  int32_t proc = owner_of(g.cells.subregion_of(st.cell), 0);
  boxes[proc].next();
  double best = std::numeric_limits<double>::infinity();
  int32_t best_p = -1;
  for (;;) {
    for (const uint32_t* it = g.cells.cell_begin(st.linear); it != g.cells.cell_end(st.linear); ++it) {
      if (map) BOOST_REQUIRE(std::binary_search(map->primitives_of(proc).begin(), map->primitives_of(proc).end(), *it));
      if (!boxes[proc].first_visit(*it)) continue;
      ++w.tests;
      double t;
      if (hit_sphere(prims[*it], r, t) && t < best) {
        best = t;
        best_p = static_cast<int32_t>(*it);
      }
    }
    if (best <= accel::dda_exit(st)) break;
    const accel::DdaStep k = accel::dda_step(g, s, st);
    if (k == accel::DdaStep::end) break;
    if (k == accel::DdaStep::new_subregion) {
      const int32_t sub = g.cells.subregion_of(st.cell);
      const int32_t next = owner_of(sub, proc);
      if (next != proc) {  // hand over: the state travels, the setup is recomputed
        accel::DdaState<double> msg;
        std::memcpy(&msg, &st, sizeof st);
        proc = next;
        accel::dda_resume(g, r, std::numeric_limits<double>::infinity(), s);
        st = msg;
        ++w.handovers;
      }
      boxes[proc].next();
      best = std::numeric_limits<double>::infinity();  // a hit counts only inside its sub-region
      best_p = -1;
    }
  }
  w.t = best;
  w.prim = best_p;
  return w;
}

}  // namespace

BOOST_AUTO_TEST_CASE(intersection_tests_do_not_depend_on_allocation) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<rt::Bounds3<double>> prims;
  for (int i = 0; i < 1500; ++i) {
    const double r = 0.05 + 0.6 * u(rng) * u(rng);
    rt::Bounds3<double> b;
    for (int a = 0; a < 3; ++a) {
      const double c = u(rng) * 10;
      b.lo[a] = c - r;
      b.hi[a] = c + r;
    }
    prims.push_back(b);
  }
  const accel::Grid<double> g = accel::build_grid(prims);
  std::vector<rt::Ray<double>> rays;
  for (int i = 0; i < 300; ++i) {
    rt::Ray<double> r;
    for (int a = 0; a < 3; ++a) {
      r.origin[a] = -2 + 14 * u(rng);
      r.direction[a] = u(rng) - 0.5;
    }
    if (i % 10 == 0) { r.origin[1] = g.planes[1][g.cells.block[1] * 3]; r.direction[1] = 0; }  // on a sub-region face
    rays.push_back(r);
  }
  std::vector<accel::Mailbox> one(1, accel::Mailbox(prims.size()));
  std::vector<Walk> native;
  for (const auto& r : rays) {
    native.push_back(walk_machine(g, prims, r, one, [](int32_t, int32_t) { return 0; }, nullptr));
    // The walk finds the nearest hit of all (brute force over every primitive).
    double bt = std::numeric_limits<double>::infinity();
    int32_t bp = -1;
    for (std::size_t p = 0; p < prims.size(); ++p) {
      double t;
      if (hit_sphere(prims[p], r, t) && t < bt) { bt = t; bp = static_cast<int32_t>(p); }
    }
    BOOST_REQUIRE_EQUAL(native.back().prim, bp);
  }
  int handovers = 0, hits = 0;
  for (const ProcessorGrid tor : {ProcessorGrid{2, 2}, ProcessorGrid{4, 4}, ProcessorGrid{3, 5}, ProcessorGrid{8, 8}}) {
    for (const RegionMode mode : {RegionMode::uniform, RegionMode::adaptive}) {
      RegionOptions o;
      o.mode = mode;
      const RegionMap m(g.cells, tor, o);
      std::vector<accel::Mailbox> boxes(tor.size(), accel::Mailbox(prims.size()));
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const Walk w = walk_machine(g, prims, rays[i], boxes,
                                    [&m](int32_t sub, int32_t from) { return m.nearest_owner(sub, from); }, &m);
        BOOST_REQUIRE_EQUAL(w.tests, native[i].tests);
        BOOST_REQUIRE_EQUAL(w.prim, native[i].prim);
        BOOST_REQUIRE(w.t == native[i].t || (std::isinf(w.t) && std::isinf(native[i].t)));
        handovers += w.handovers;
        hits += w.prim >= 0;
      }
    }
  }
  BOOST_TEST_MESSAGE(handovers << " hand-overs, " << hits << " hits");
  BOOST_CHECK(handovers > 100);
  BOOST_CHECK(hits > 100);
}
