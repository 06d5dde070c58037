#define BOOST_TEST_MODULE accel_skip
#include <boost/mpl/list.hpp>
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "accel/dda.h"
#include "accel/grid.h"
#include "accel/skip.h"

// Empty-space skipping (accel/skip.h) against the cell-by-cell walk: the skip table
// against a brute force, and the kernel's walk loop with and without jumps on random
// occupancies, rays, t_max and grids: the same state at every non-empty cell, at every
// sub-region entry (machine mode: where a worker may hand the ray on), and the same
// cell and sub-region counts at the end.

using namespace transray;
using accel::DdaSetup;
using accel::DdaState;
using accel::DdaStep;
using accel::Grid;
using reals = boost::mpl::list<float, double>;

namespace {

// Sets the cell lists from an occupancy mask (primitive 0 in every occupied cell).
void set_occupancy(accel::CellTable& t, const std::vector<char>& occ) {
  t.offsets.assign(occ.size() + 1, 0);
  t.items.clear();
  for (std::size_t c = 0; c < occ.size(); ++c) {
    if (occ[c]) t.items.push_back(0);
    t.offsets[c + 1] = static_cast<uint32_t>(t.items.size());
  }
  accel::compute_skip(t);
}

bool empty_box(const accel::CellTable& t, const std::vector<char>& occ, int o, int x, int y, int z, int k) {
  // Cells c + s*e for e in [0, k-1]^3, clipped to the grid.
  const int c0[3] = {x, y, z};
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const bool down = (o >> a) & 1;
    lo[a] = down ? std::max(0, c0[a] - k + 1) : c0[a];
    hi[a] = down ? c0[a] : std::min(t.res[a] - 1, c0[a] + k - 1);
  }
  for (int cz = lo[2]; cz <= hi[2]; ++cz)
    for (int cy = lo[1]; cy <= hi[1]; ++cy)
      for (int cx = lo[0]; cx <= hi[0]; ++cx)
        if (occ[static_cast<std::size_t>(t.linear(cx, cy, cz))]) return false;
  return true;
}

// What the kernel's walk reports at one point: its registers and counters.
template <class R>
struct Snap {
  int32_t cell[3];
  int32_t linear;
  R tn[3];
  int32_t left[3];
  uint64_t cells, entries;
  bool operator==(const Snap& o) const { return std::memcmp(this, &o, sizeof *this) == 0; }
};

template <class R>
struct Trace {
  std::vector<Snap<R>> at_full;     // loop top in a non-empty cell
  std::vector<Snap<R>> at_entry;    // just after each sub-region entry (where a worker may forward)
  uint64_t cells = 0, entries = 0;  // totals
  uint64_t jumps = 0;
};

// The kernel's walk (render/kernel.h process_from) without intersections: non-empty
// cells are only recorded.  Jump: use accel::dda_jump; AllLocal: its native mode.
template <bool Jump, bool AllLocal, class R>
Trace<R> walk(const Grid<R>& g, const DdaSetup<R>& s, const DdaState<R>& st0) {
  Trace<R> tr;
  const accel::CellTable& ct = g.cells;
  int32_t cell[3] = {st0.cell[0], st0.cell[1], st0.cell[2]};
  int32_t linear = st0.linear;
  R tn[3] = {st0.t_next[0], st0.t_next[1], st0.t_next[2]};
  int32_t left[3];
  for (int a = 0; a < 3; ++a) {
    const int32_t blk = ct.block[a], sc = s.sub[a][cell[a]];
    left[a] = s.step[a] > 0 ? (sc + 1) * blk - cell[a] : cell[a] - sc * blk + 1;
  }
  auto snap = [&]() {
    Snap<R> x;
    std::memset(&x, 0, sizeof x);
    for (int a = 0; a < 3; ++a) {
      x.cell[a] = cell[a];
      x.tn[a] = tn[a];
      x.left[a] = s.step[a] == 0 ? 0 : left[a];  // a still axis's countdown is never used
    }
    x.linear = linear;
    x.cells = tr.cells;
    x.entries = tr.entries;
    return x;
  };
  const int limit = ct.res[0] + ct.res[1] + ct.res[2] + 3;
  for (int guard = 0;; ++guard) {
    BOOST_REQUIRE(guard <= limit);
    BOOST_REQUIRE_EQUAL(linear, ct.linear(cell));
    ++tr.cells;
    bool crossed;
    const int32_t room = Jump ? accel::dda_room(s, linear) : 0;
    if (room >= 2) {
      BOOST_REQUIRE(ct.offsets[linear + 1] == ct.offsets[linear]);
      ++tr.jumps;
      const DdaStep k = accel::dda_jump<AllLocal>(g, s, room, cell, linear, tn, left, tr.cells, tr.entries);
      if (k == DdaStep::end) break;
      crossed = k == DdaStep::new_subregion;
    } else {
      if (ct.offsets[linear + 1] != ct.offsets[linear]) tr.at_full.push_back(snap());
      const int a = accel::detail::argmin3(tn);
      if (tn[a] > s.t_max) break;
      const int32_t c = cell[a] + s.step[a];
      if (c == s.stop[a]) break;
      cell[a] = c;
      linear += s.dlinear[a];
      tn[a] = accel::detail::plane_t(s.crossing[a][c], s.origin[a], s.inv_dir[a]);
      crossed = --left[a] == 0;
      if (crossed) left[a] = ct.block[a];
    }
    if (crossed) {
      ++tr.entries;
      tr.at_entry.push_back(snap());
    }
  }
  return tr;
}

template <class R>
void check_same(const Trace<R>& ref, const Trace<R>& got, bool entries_too) {
  BOOST_REQUIRE_EQUAL(ref.cells, got.cells);
  BOOST_REQUIRE_EQUAL(ref.entries, got.entries);
  BOOST_REQUIRE_EQUAL(ref.at_full.size(), got.at_full.size());
  for (std::size_t i = 0; i < ref.at_full.size(); ++i) BOOST_REQUIRE(ref.at_full[i] == got.at_full[i]);
  if (entries_too) {
    BOOST_REQUIRE_EQUAL(ref.at_entry.size(), got.at_entry.size());
    for (std::size_t i = 0; i < ref.at_entry.size(); ++i) BOOST_REQUIRE(ref.at_entry[i] == got.at_entry[i]);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(skip_table_is_the_largest_empty_forward_box) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int gi = 0; gi < 12; ++gi) {
    const std::array<int32_t, 3> res{1 + static_cast<int32_t>(u(rng) * 12), 1 + static_cast<int32_t>(u(rng) * 9),
                                     1 + static_cast<int32_t>(u(rng) * 10)};
    Grid<double> g = accel::make_grid<double>({rt::Vec3<double>(0, 0, 0), rt::Vec3<double>(1, 2, 3)}, res, {1, 1, 1});
    accel::CellTable& t = g.cells;
    for (uint8_t v : t.skip) BOOST_REQUIRE_EQUAL(v, 0);  // make_grid: no skipping
    const double fill = gi == 0 ? 0.0 : u(rng) * 0.3;
    std::vector<char> occ(static_cast<std::size_t>(t.cell_count()));
    for (auto& o : occ) o = u(rng) < fill;
    set_occupancy(t, occ);
    BOOST_REQUIRE_EQUAL(t.skip.size(), 8u * static_cast<std::size_t>(t.cell_count()));
    for (int o = 0; o < 8; ++o)
      for (int z = 0; z < res[2]; ++z)
        for (int y = 0; y < res[1]; ++y)
          for (int x = 0; x < res[0]; ++x) {
            const int32_t c = t.linear(x, y, z);
            const int k = t.skip[static_cast<std::size_t>(o) * t.cell_count() + c];
            if (occ[static_cast<std::size_t>(c)]) {
              BOOST_REQUIRE_EQUAL(k, 0);
              continue;
            }
            BOOST_REQUIRE(k >= 1);
            BOOST_REQUIRE(empty_box(t, occ, o, x, y, z, k));
            if (k < 255) BOOST_REQUIRE(!empty_box(t, occ, o, x, y, z, k + 1));
          }
  }
}

BOOST_AUTO_TEST_CASE_TEMPLATE(jumps_reproduce_the_cell_walk, R, reals) {
  std::mt19937 rng(4321);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd(0, 1);
  uint64_t rays = 0, jumps = 0, cells = 0, entries = 0;
  for (int gi = 0; gi < 60; ++gi) {
    rt::Bounds3<R> box;
    std::array<int32_t, 3> res, sub;
    for (int a = 0; a < 3; ++a) {
      const double lo = (u(rng) - 0.5) * 40, ext = 0.5 + u(rng) * 20;
      box.lo[a] = R(lo);
      box.hi[a] = R(lo + ext);
      sub[a] = 1 + static_cast<int>(u(rng) * 4);
      res[a] = sub[a] * (1 + static_cast<int>(u(rng) * 7));
    }
    Grid<R> g = accel::make_grid<R>(box, res, sub);
    // Sparse, clustered or empty occupancies.
    std::vector<char> occ(static_cast<std::size_t>(g.cells.cell_count()), 0);
    const double fill = gi % 5 == 0 ? 0.0 : u(rng) * 0.15;
    for (auto& o : occ) o = u(rng) < fill;
    if (gi % 3 == 1) {  // a solid slab of cells
      const int a = gi % 3, at = static_cast<int>(u(rng) * res[a]);
      for (int z = 0; z < res[2]; ++z)
        for (int y = 0; y < res[1]; ++y)
          for (int x = 0; x < res[0]; ++x)
            if ((a == 0 ? x : a == 1 ? y : z) == at) occ[static_cast<std::size_t>(g.cells.linear(x, y, z))] = 1;
    }
    set_occupancy(g.cells, occ);
    for (int ri = 0; ri < 200; ++ri) {
      rt::Vec3<R> o, d;
      const double kind = u(rng);
      for (int a = 0; a < 3; ++a) {
        const double lo = g.box.lo[a], hi = g.box.hi[a], ext = hi - lo;
        o[a] = R(kind < 0.5 ? lo + u(rng) * ext : lo - ext + u(rng) * 3 * ext);
        d[a] = R(nd(rng));
      }
      if (kind > 0.8) {  // origin coordinates exactly on faces
        for (int a = 0; a < 3; ++a)
          if (u(rng) < 0.6) o[a] = g.planes[a][static_cast<int>(u(rng) * (res[a] + 1))];
      }
      const double zk = u(rng);
      if (zk < 0.2) {
        d[static_cast<int>(u(rng) * 3)] = 0;
      } else if (zk < 0.3) {
        const int a = static_cast<int>(u(rng) * 3);
        d[(a + 1) % 3] = 0;
        d[(a + 2) % 3] = 0;
      } else if (zk < 0.45) {  // diagonal directions: crossings tie across axes
        const R v = R(nd(rng));
        for (int a = 0; a < 3; ++a) d[a] = u(rng) < 0.5 ? v : -v;
        if (kind > 0.8) {
          for (int a = 0; a < 3; ++a) o[a] = g.planes[a][0];
          if (u(rng) < 0.5) {  // exact cubes and a corner: every crossing of the three axes ties
            g = accel::make_grid<R>({rt::Vec3<R>(0, 0, 0), rt::Vec3<R>(R(res[0]), R(res[0]), R(res[0]))},
                                    {res[0], res[0], res[0]}, {sub[0], sub[0], sub[0]});
            occ.assign(static_cast<std::size_t>(g.cells.cell_count()), 0);
            for (auto& c : occ) c = u(rng) < fill;
            set_occupancy(g.cells, occ);
            for (int a = 0; a < 3; ++a) {
              o[a] = R(d[a] > 0 ? 0 : res[0]);
              d[a] = d[a] > 0 ? R(1) : R(-1);
            }
          }
        }
      }
      if (d[0] == 0 && d[1] == 0 && d[2] == 0) d[0] = 1;
      R t_max = u(rng) < 0.3 ? R(u(rng) * 20) : std::numeric_limits<R>::infinity();
      DdaSetup<R> s;
      DdaState<R> st;
      R te;
      if (!accel::dda_begin(g, rt::Ray<R>{o, d}, t_max, s, st, te)) continue;
      if (u(rng) < 0.3) {  // t_max exactly on a crossing: the walk still takes it
        const int a = static_cast<int>(u(rng) * 3);
        if (s.step[a] != 0) {
          const R t = accel::detail::plane_t(g.planes[a][static_cast<int>(u(rng) * (g.cells.res[a] + 1))], s.origin[a],
                                             s.inv_dir[a]);
          if (t > te && accel::dda_begin(g, rt::Ray<R>{o, d}, t, s, st, te)) t_max = t;
          else BOOST_REQUIRE(accel::dda_begin(g, rt::Ray<R>{o, d}, t_max, s, st, te));
        }
      }
      ++rays;
      const Trace<R> ref = walk<false, true>(g, s, st);
      const Trace<R> native = walk<true, true>(g, s, st);
      const Trace<R> machine = walk<true, false>(g, s, st);
      check_same(ref, native, false);
      check_same(ref, machine, true);
      jumps += native.jumps;
      cells += ref.cells;
      entries += ref.entries;
    }
  }
  BOOST_TEST_MESSAGE(rays << " rays, " << cells << " cells, " << entries << " sub-region entries, " << jumps
                          << " native jumps");
  BOOST_CHECK(rays > 5000u);
  BOOST_CHECK(jumps > rays);  // the skipping really happens
}
