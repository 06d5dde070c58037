#define BOOST_TEST_MODULE accel_dda
#include <boost/mpl/list.hpp>
#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "accel/dda.h"
#include "accel/region_map.h"

using namespace transray;
using accel::DdaSetup;
using accel::DdaState;
using accel::DdaStep;
using accel::Grid;
using reals = boost::mpl::list<float, double>;

namespace {

template <class R>
struct Visit {
  std::array<int32_t, 3> cell;
  int32_t linear;
  R t_exit;
};

template <class R>
rt::Ray<R> ray(R ox, R oy, R oz, R dx, R dy, R dz) {
  return {rt::Vec3<R>(ox, oy, oz), rt::Vec3<R>(dx, dy, dz)};
}

template <class R>
void check_state(const Grid<R>& g, const DdaState<R>& st) {
  for (int a = 0; a < 3; ++a) {
    BOOST_REQUIRE(st.cell[a] >= 0 && st.cell[a] < g.cells.res[a]);
    BOOST_REQUIRE(!std::isnan(st.t_next[a]));
  }
  BOOST_REQUIRE_EQUAL(st.linear, g.cells.linear(st.cell));
}

// Walks the whole ray; records each cell with its exit t.  Fails on a runaway loop.
template <class T>
struct same { using type = T; };

template <class R>
std::vector<Visit<R>> walk(const Grid<R>& g, const rt::Ray<R>& r, typename same<R>::type t_max,
                           bool* hit = nullptr, typename same<R>::type* t_enter = nullptr,
                           std::vector<DdaStep>* kinds = nullptr) {
  std::vector<Visit<R>> out;
  DdaSetup<R> s;
  DdaState<R> st;
  R te = 0;
  const bool h = accel::dda_begin(g, r, t_max, s, st, te);
  if (hit) *hit = h;
  if (t_enter) *t_enter = te;
  if (!h) return out;
  const int limit = g.cells.res[0] + g.cells.res[1] + g.cells.res[2] + 3;
  for (;;) {
    check_state(g, st);
    out.push_back({{st.cell[0], st.cell[1], st.cell[2]}, st.linear, accel::dda_exit(st)});
    BOOST_REQUIRE(static_cast<int>(out.size()) <= limit);
    const DdaStep k = accel::dda_step(g, s, st);
    if (k == DdaStep::end) break;
    if (kinds) kinds->push_back(k);
  }
  return out;
}

template <class R>
std::vector<std::array<int32_t, 3>> cells_of(const std::vector<Visit<R>>& v) {
  std::vector<std::array<int32_t, 3>> c;
  for (const auto& x : v) c.push_back(x.cell);
  return c;
}

// Brute force, in long double: the parameter interval of the ray inside one closed cell,
// clipped to [0, t_max]; returns (t1 - t0) * |d| (negative: the gap to the cell).
template <class R>
long double overlap_length(const Grid<R>& g, const rt::Ray<R>& r, R t_max, int x, int y, int z) {
  const int c[3] = {x, y, z};
  long double t0 = 0, t1 = t_max;
  long double len2 = 0;
  for (int a = 0; a < 3; ++a) len2 += (long double)r.direction[a] * r.direction[a];
  for (int a = 0; a < 3; ++a) {
    const long double lo = g.planes[a][c[a]], hi = g.planes[a][c[a] + 1];
    const long double o = r.origin[a], d = r.direction[a];
    if (d == 0) {
      if (o < lo) return -(lo - o);
      if (o > hi) return -(o - hi);
      // On a face with a zero component the ray belongs to the upper cell only (the
      // documented rule), except on the grid's top face.
      if (o == hi && c[a] + 1 < g.cells.res[a]) return -std::numeric_limits<long double>::infinity();
      continue;
    }
    long double tn = (lo - o) / d, tf = (hi - o) / d;
    if (tn > tf) std::swap(tn, tf);
    t0 = std::max(t0, tn);
    t1 = std::min(t1, tf);
  }
  return (t1 - t0) * std::sqrt(len2);
}

template <class R>
void compare_with_brute_force(const Grid<R>& g, const rt::Ray<R>& r, R t_max) {
  bool hit = false;
  const auto v = walk(g, r, t_max, &hit);
  // Tolerance: a few dozen roundings of the coordinate scale (docs/accel.md).
  long double scale = 0;
  for (int a = 0; a < 3; ++a)
    scale = std::max({scale, std::fabs((long double)r.origin[a]), std::fabs((long double)g.box.lo[a]),
                      std::fabs((long double)g.box.hi[a]), (long double)g.box.hi[a] - g.box.lo[a]});
  const long double tol = 64 * (long double)std::numeric_limits<R>::epsilon() * scale;
  std::set<int32_t> seen;
  for (std::size_t i = 0; i < v.size(); ++i) {
    BOOST_REQUIRE_MESSAGE(seen.insert(v[i].linear).second, "cell visited twice");
    if (i > 0) {
      int diff = 0, sum = 0;
      for (int a = 0; a < 3; ++a) {
        const int d = v[i].cell[a] - v[i - 1].cell[a];
        diff += d != 0;
        sum += std::abs(d);
      }
      BOOST_REQUIRE_MESSAGE(diff == 1 && sum == 1, "consecutive cells are not face neighbours");
      BOOST_REQUIRE(v[i].t_exit >= v[i - 1].t_exit);
    }
    const long double len = overlap_length(g, r, t_max, v[i].cell[0], v[i].cell[1], v[i].cell[2]);
    BOOST_REQUIRE_MESSAGE(len >= -tol, "visited a cell the ray misses by " << (double)len);
  }
  for (int z = 0; z < g.cells.res[2]; ++z)
    for (int y = 0; y < g.cells.res[1]; ++y)
      for (int x = 0; x < g.cells.res[0]; ++x) {
        const long double len = overlap_length(g, r, t_max, x, y, z);
        if (len > tol)
          BOOST_REQUIRE_MESSAGE(seen.count(g.cells.linear(x, y, z)),
                                "gap: cell (" << x << "," << y << "," << z << ") crossed over length "
                                              << (double)len << " not visited; ray o=(" << r.origin[0] << ","
                                              << r.origin[1] << "," << r.origin[2] << ") d=(" << r.direction[0]
                                              << "," << r.direction[1] << "," << r.direction[2] << ") t_max "
                                              << t_max << " res " << g.cells.res[0] << "x" << g.cells.res[1]
                                              << "x" << g.cells.res[2] << " visited " << v.size());
      }
}

template <class R>
Grid<R> cube8() {
  return accel::make_grid<R>({rt::Vec3<R>(0, 0, 0), rt::Vec3<R>(8, 8, 8)}, {8, 8, 8}, {2, 2, 2});
}

using C3 = std::array<int32_t, 3>;

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(axis_aligned_rays, R, reals) {
  const Grid<R> g = cube8<R>();
  const R inf = std::numeric_limits<R>::infinity();
  R te;
  bool hit;
  auto v = walk(g, ray<R>(2.5, 3.5, -1, 0, 0, 1), inf, &hit, &te);
  BOOST_REQUIRE(hit);
  BOOST_CHECK_EQUAL(te, R(1));
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    BOOST_CHECK(v[k].cell == (C3{2, 3, k}));
    BOOST_CHECK_EQUAL(v[k].t_exit, R(k + 2));
  }
  BOOST_CHECK(v.back().t_exit == R(9));
  v = walk(g, ray<R>(2.5, 3.5, 9, 0, 0, -1), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{2, 3, 7 - k}));
  // Non-unit direction, the Forceflow/cpu_voxel_raycaster #3 case scaled to the grid.
  v = walk(g, ray<R>(3.92, 3.92, -8, 0, 0, 16), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{3, 3, k}));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(rays_on_cell_faces, R, reals) {
  const Grid<R> g = cube8<R>();
  const R inf = std::numeric_limits<R>::infinity();
  // x exactly on face 3, y on face 4: the cell the ray is "in" is the upper one on a zero
  // axis, whichever way the ray runs along z.
  for (R dz : {R(1), R(-1)}) {
    const auto v = walk(g, ray<R>(3, 4, dz > 0 ? -1 : 9, 0, 0, dz), inf);
    BOOST_REQUIRE_EQUAL(v.size(), 8u);
    for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{3, 4, dz > 0 ? k : 7 - k}));
  }
  // Along x on the y=4, z=4 planes (a cell edge).
  auto v = walk(g, ray<R>(-1, 4, 4, 1, 0, 0), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{k, 4, 4}));
  // On the grid's outer faces: the top face belongs to the last cell, the bottom to the first.
  v = walk(g, ray<R>(-1, 8, 2.5, 1, 0, 0), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{k, 7, 2}));
  v = walk(g, ray<R>(9, 0, 2.5, -1, 0, 0), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{7 - k, 0, 2}));
  // Origin exactly on an interior face, moving across it: starts in the cell it moves into.
  v = walk(g, ray<R>(5, 2.5, 2.5, -1, 0, 0), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 5u);
  BOOST_CHECK(v[0].cell == (C3{4, 2, 2}));
  BOOST_CHECK_EQUAL(v[0].t_exit, R(1));
  v = walk(g, ray<R>(5, 2.5, 2.5, 1, 0, 0), inf);
  BOOST_REQUIRE_EQUAL(v.size(), 3u);
  BOOST_CHECK(v[0].cell == (C3{5, 2, 2}));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(rays_through_corners_tie_x_then_y_then_z, R, reals) {
  const Grid<R> g = cube8<R>();
  const R inf = std::numeric_limits<R>::infinity();
  R te;
  auto v = walk(g, ray<R>(-1, -1, -1, 1, 1, 1), inf, nullptr, &te);
  BOOST_CHECK_EQUAL(te, R(1));
  std::vector<C3> want;
  for (int k = 0; k < 8; ++k) {
    want.push_back({k, k, k});
    if (k < 7) {
      want.push_back({k + 1, k, k});
      want.push_back({k + 1, k + 1, k});
    }
  }
  BOOST_CHECK(cells_of(v) == want);
  v = walk(g, ray<R>(9, 9, 9, -1, -1, -1), inf);
  want.clear();
  for (int k = 7; k >= 0; --k) {
    want.push_back({k, k, k});
    if (k > 0) {
      want.push_back({k - 1, k, k});
      want.push_back({k - 1, k - 1, k});
    }
  }
  BOOST_CHECK(cells_of(v) == want);
  // Mixed signs through the corner (4,4,z): x steps before y.
  v = walk(g, ray<R>(2, 6, 0.5, 1, -1, 0), inf);
  // The origin (2,6) is a corner: y starts below its face (the ray moves down), then
  // every crossing is a tie, x first; it leaves through x = 8 and y = 0 at once.
  want = {{2, 5, 0}, {3, 5, 0}, {3, 4, 0}, {4, 4, 0}, {4, 3, 0}, {5, 3, 0},
          {5, 2, 0}, {6, 2, 0}, {6, 1, 0}, {7, 1, 0}, {7, 0, 0}};
  BOOST_CHECK(cells_of(v) == want);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(negative_coordinates_floor_not_truncate, R, reals) {
  const Grid<R> g = accel::make_grid<R>({rt::Vec3<R>(-8, -8, -8), rt::Vec3<R>(0, 0, 0)}, {8, 8, 8}, {1, 1, 1});
  const auto v = walk(g, ray<R>(-3.5, -0.5, -7.25, 1, 0, 0), std::numeric_limits<R>::infinity());
  BOOST_REQUIRE_EQUAL(v.size(), 4u);
  for (int k = 0; k < 4; ++k) BOOST_CHECK(v[k].cell == (C3{4 + k, 7, 0}));
  BOOST_CHECK_EQUAL(v[0].t_exit, R(0.5));
  const auto w = walk(g, ray<R>(-3.5, -0.5, -7.25, -2, 0, 0), std::numeric_limits<R>::infinity());
  BOOST_REQUIRE_EQUAL(w.size(), 5u);
  for (int k = 0; k < 5; ++k) BOOST_CHECK(w[k].cell == (C3{4 - k, 7, 0}));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(origins_on_boundary_and_near_misses, R, reals) {
  const Grid<R> g = cube8<R>();
  const R inf = std::numeric_limits<R>::infinity();
  bool hit;
  R te;
  auto v = walk(g, ray<R>(0, 2.5, 2.5, 1, 0, 0), inf, &hit, &te);
  BOOST_REQUIRE(hit);
  BOOST_CHECK_EQUAL(te, R(0));
  BOOST_CHECK_EQUAL(v.size(), 8u);
  // On the boundary moving out: only the touched cell, of zero length.
  v = walk(g, ray<R>(0, 2.5, 2.5, -1, 0, 0), inf, &hit);
  BOOST_REQUIRE(hit);
  BOOST_REQUIRE_EQUAL(v.size(), 1u);
  BOOST_CHECK(v[0].cell == (C3{0, 2, 2}));
  // On an outer corner, going in along the diagonal.
  v = walk(g, ray<R>(8, 8, 8, -1, -1, -1), inf, &hit, &te);
  BOOST_REQUIRE(hit);
  BOOST_CHECK_EQUAL(v.size(), 22u);
  BOOST_CHECK(v[0].cell == (C3{7, 7, 7}));
  // Just missing: above the top face, beside an edge, beyond a corner, behind the origin.
  walk(g, ray<R>(-1, R(8.001), 2.5, 1, 0, 0), inf, &hit);
  BOOST_CHECK(!hit);
  walk(g, ray<R>(-1, R(7.001), 2.5, 1, 1, 0), inf, &hit);  // passes the (0, 8) edge outside
  BOOST_CHECK(!hit);
  walk(g, ray<R>(-1, R(6.999), 2.5, 1, 1, 0), inf, &hit);  // and just inside it
  BOOST_CHECK(hit);
  walk(g, ray<R>(9, 2, 2, 1, 0, 0), inf, &hit);
  BOOST_CHECK(!hit);
  walk(g, ray<R>(-1, 2, 2, 1, 0, 0), R(0.999), &hit);  // t_max ends before the box
  BOOST_CHECK(!hit);
  // Degenerate directions never give NaN: rejected.
  walk(g, ray<R>(2, 2, 2, 0, 0, 0), inf, &hit);
  BOOST_CHECK(!hit);
  walk(g, ray<R>(2, 2, 2, std::numeric_limits<R>::quiet_NaN(), 0, 1), inf, &hit);
  BOOST_CHECK(!hit);
  walk(g, ray<R>(2, 2, 2, inf, 0, 1), inf, &hit);
  BOOST_CHECK(!hit);
  walk(g, ray<R>(2, inf, 2, 1, 0, 1), inf, &hit);
  BOOST_CHECK(!hit);
  // Grazing exactly along an outer edge is not culled.
  v = walk(g, ray<R>(-1, 0, 8, 1, 0, 0), inf, &hit);
  BOOST_REQUIRE(hit);
  BOOST_CHECK_EQUAL(v.size(), 8u);
  BOOST_CHECK(v[0].cell == (C3{0, 0, 7}));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(subnormal_components_act_as_zero, R, reals) {
  const Grid<R> g = cube8<R>();
  const R tiny = std::numeric_limits<R>::denorm_min();  // 1/tiny overflows
  // On the x = 3 face with a tiny negative x component: no NaN, stays in column 3.
  const auto v = walk(g, ray<R>(3, 4, -1, -tiny, 0, 1), std::numeric_limits<R>::infinity());
  BOOST_REQUIRE_EQUAL(v.size(), 8u);
  for (int k = 0; k < 8; ++k) BOOST_CHECK(v[k].cell == (C3{3, 4, k}));
  // Only tiny components: rejected like a zero direction.
  bool hit = true;
  walk(g, ray<R>(3, 4, 4, tiny, -tiny, tiny), std::numeric_limits<R>::infinity(), &hit);
  BOOST_CHECK(!hit);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(t_max_stops_inside, R, reals) {
  const Grid<R> g = cube8<R>();
  auto v = walk(g, ray<R>(-1, 2.5, 2.5, 1, 0, 0), R(3.5));
  BOOST_REQUIRE_EQUAL(v.size(), 3u);
  BOOST_CHECK(v[2].cell == (C3{2, 2, 2}));
  v = walk(g, ray<R>(2.5, 2.5, 2.5, 1, 0, 0), R(0.25));
  BOOST_REQUIRE_EQUAL(v.size(), 1u);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(random_rays_match_brute_force, R, reals) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd(0, 1);
  int rays = 0, hits = 0;
  for (int gi = 0; gi < 40; ++gi) {
    rt::Bounds3<R> box;
    std::array<int32_t, 3> res, sub;
    for (int a = 0; a < 3; ++a) {
      const double lo = (u(rng) - 0.5) * 40, ext = 0.5 + u(rng) * 20;
      box.lo[a] = R(lo);
      box.hi[a] = R(lo + ext);
      sub[a] = 1 + static_cast<int>(u(rng) * 3);
      res[a] = sub[a] * (1 + static_cast<int>(u(rng) * 5));
    }
    const Grid<R> g = accel::make_grid<R>(box, res, sub);
    for (int ri = 0; ri < 150; ++ri) {
      rt::Vec3<R> o, d;
      const double kind = u(rng);
      for (int a = 0; a < 3; ++a) {
        const double lo = g.box.lo[a], hi = g.box.hi[a], ext = hi - lo;
        o[a] = R(kind < 0.4 ? lo + u(rng) * ext : lo - ext + u(rng) * 3 * ext);
        d[a] = R(nd(rng));
      }
      if (kind > 0.8) {  // an origin coordinate exactly on a face
        const int a = static_cast<int>(u(rng) * 3);
        o[a] = g.planes[a][static_cast<int>(u(rng) * (res[a] + 1))];
      }
      const double zk = u(rng);
      if (zk < 0.25) d[static_cast<int>(u(rng) * 3)] = 0;
      else if (zk < 0.35) { const int a = static_cast<int>(u(rng) * 3); d[(a + 1) % 3] = 0; d[(a + 2) % 3] = 0; }
      if (d[0] == 0 && d[1] == 0 && d[2] == 0) d[0] = 1;
      const R t_max = u(rng) < 0.2 ? R(u(rng) * 3) : std::numeric_limits<R>::infinity();
      const rt::Ray<R> r{o, d};
      compare_with_brute_force(g, r, t_max);
      bool hit;
      walk(g, r, t_max, &hit);
      ++rays;
      hits += hit;
    }
  }
  BOOST_TEST_MESSAGE(rays << " random rays, " << hits << " entered the grid");
  BOOST_CHECK(hits > rays / 5);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(resumed_copy_continues_identically, R, reals) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(0, 1);
  const Grid<R> g = accel::make_grid<R>({rt::Vec3<R>(-3, -1, 2), rt::Vec3<R>(7, 4, 13)}, {20, 10, 22}, {4, 2, 2});
  int resumed = 0;
  for (int i = 0; i < 300; ++i) {
    const rt::Ray<R> r{rt::Vec3<R>(R(-5 + 14 * u(rng)), R(-3 + 9 * u(rng)), R(0 + 15 * u(rng))),
                       rt::Vec3<R>(R(u(rng) - 0.5), R(u(rng) - 0.5), R(u(rng) - 0.5))};
    const R t_max = std::numeric_limits<R>::infinity();
    std::vector<DdaStep> kinds_all;
    const auto all = walk(g, r, t_max, nullptr, nullptr, &kinds_all);
    if (all.size() < 2) continue;
    const std::size_t k = 1 + static_cast<std::size_t>(u(rng) * (all.size() - 1));
    DdaSetup<R> s;
    DdaState<R> st;
    R te;
    BOOST_REQUIRE(accel::dda_begin(g, r, t_max, s, st, te));
    for (std::size_t j = 0; j < k; ++j) BOOST_REQUIRE(accel::dda_step(g, s, st) != DdaStep::end);
    // "Send" the ray: bytes of the state only; the receiver recomputes the setup.
    unsigned char msg[sizeof(DdaState<R>)];
    std::memcpy(msg, &st, sizeof st);
    DdaState<R> st2;
    std::memcpy(&st2, msg, sizeof st2);
    DdaSetup<R> s2;
    accel::dda_resume(g, r, t_max, s2);
    // dda_begin builds its setup after the slab test (from the reciprocals it already
    // has): it must be dda_setup's, field for field.
    for (int a = 0; a < 3; ++a) {
      BOOST_REQUIRE(std::memcmp(&s.origin[a], &s2.origin[a], sizeof(R)) == 0);
      BOOST_REQUIRE(std::memcmp(&s.dir[a], &s2.dir[a], sizeof(R)) == 0);
      BOOST_REQUIRE(std::memcmp(&s.inv_dir[a], &s2.inv_dir[a], sizeof(R)) == 0);
      BOOST_REQUIRE(s.step[a] == s2.step[a]);
      BOOST_REQUIRE(s.face[a] == s2.face[a]);
      BOOST_REQUIRE(s.stop[a] == s2.stop[a]);
      BOOST_REQUIRE(s.dlinear[a] == s2.dlinear[a]);
      BOOST_REQUIRE(s.crossing[a] == s2.crossing[a]);
      BOOST_REQUIRE(s.sub[a] == s2.sub[a]);
    }
    BOOST_REQUIRE(s.skip == s2.skip);
    BOOST_REQUIRE(std::memcmp(&s.t_max, &s2.t_max, sizeof(R)) == 0);
    // The cell alone is enough: the restored state is the same bits.
    const DdaState<R> st3 = accel::dda_restore(g, s2, st2.cell);
    BOOST_REQUIRE(std::memcmp(&st3, &st2, sizeof st3) == 0);
    std::size_t j = k;
    for (;;) {
      BOOST_REQUIRE(j < all.size());
      BOOST_CHECK(all[j].cell == (C3{st2.cell[0], st2.cell[1], st2.cell[2]}));
      const R e = accel::dda_exit(st2);
      BOOST_CHECK(std::memcmp(&e, &all[j].t_exit, sizeof e) == 0);
      ++j;
      if (accel::dda_step(g, s2, st2) == DdaStep::end) break;
    }
    BOOST_CHECK_EQUAL(j, all.size());
    ++resumed;
  }
  BOOST_CHECK(resumed > 100);
}

// A ray on a sub-region face (and one through a sub-region corner) walked by several
// "processors" that hand the state on at every foreign sub-region: the sequence of
// sub-regions and the hand-overs are those of one uninterrupted walk, each hand-over to
// exactly one next sub-region.
BOOST_AUTO_TEST_CASE_TEMPLATE(grazing_ray_handed_over_once, R, reals) {
  const Grid<R> g = accel::make_grid<R>({rt::Vec3<R>(0, 0, 0), rt::Vec3<R>(16, 16, 16)}, {16, 16, 16}, {4, 4, 4});
  const accel::RegionMap map(g.cells, accel::ProcessorGrid{2, 2});
  const R inf = std::numeric_limits<R>::infinity();
  struct Case {
    rt::Ray<R> r;
    std::vector<int32_t> subs;
  };
  const std::vector<Case> cases = {
      // On the y = 8 and z = 8 faces (a sub-region edge), both directions: upper side.
      {ray<R>(-1, 8, 8, 1, 0, 0), {g.cells.subregion_id(0, 2, 2), g.cells.subregion_id(1, 2, 2),
                                   g.cells.subregion_id(2, 2, 2), g.cells.subregion_id(3, 2, 2)}},
      {ray<R>(17, 8, 8, -1, 0, 0), {g.cells.subregion_id(3, 2, 2), g.cells.subregion_id(2, 2, 2),
                                    g.cells.subregion_id(1, 2, 2), g.cells.subregion_id(0, 2, 2)}},
      // Through the sub-region corner (4,4,z) exactly: x is handed over first, then y.
      {ray<R>(2, 2, 1.5, 1, 1, 0), {g.cells.subregion_id(0, 0, 0), g.cells.subregion_id(1, 0, 0),
                                    g.cells.subregion_id(1, 1, 0), g.cells.subregion_id(2, 1, 0),
                                    g.cells.subregion_id(2, 2, 0), g.cells.subregion_id(3, 2, 0),
                                    g.cells.subregion_id(3, 3, 0)}},
  };
  for (const Case& c : cases) {
    // One uninterrupted walk.
    std::vector<DdaStep> kinds;
    const auto all = walk(g, c.r, inf, nullptr, nullptr, &kinds);
    std::vector<int32_t> subs{g.cells.subregion_of(all[0].cell.data())};
    for (std::size_t i = 1; i < all.size(); ++i) {
      const int32_t s = g.cells.subregion_of(all[i].cell.data());
      BOOST_CHECK_EQUAL(kinds[i - 1] == DdaStep::new_subregion, s != subs.back());
      if (s != subs.back()) subs.push_back(s);
    }
    BOOST_CHECK(subs == c.subs);
    // Distributed walk.
    DdaSetup<R> s;
    DdaState<R> st;
    R te;
    BOOST_REQUIRE(accel::dda_begin(g, c.r, inf, s, st, te));
    int32_t proc = map.home(g.cells.subregion_of(st.cell));
    std::vector<int32_t> dsubs{g.cells.subregion_of(st.cell)};
    std::size_t cells = 1;
    int handovers = 0, expected_handovers = 0;
    for (std::size_t i = 1; i < subs.size(); ++i) expected_handovers += !map.owns(map.home(subs[i - 1]), subs[i]);
    for (;;) {
      const DdaStep k = accel::dda_step(g, s, st);
      if (k == DdaStep::end) break;
      ++cells;
      if (k == DdaStep::new_subregion) {
        const int32_t sr = g.cells.subregion_of(st.cell);
        dsubs.push_back(sr);
        if (!map.owns(proc, sr)) {
          DdaState<R> copy;
          std::memcpy(&copy, &st, sizeof st);
          proc = map.nearest_owner(sr, proc);
          BOOST_REQUIRE(map.owns(proc, sr));
          accel::dda_resume(g, c.r, inf, s);
          st = copy;
          ++handovers;
        }
      }
    }
    BOOST_CHECK_EQUAL(cells, all.size());
    BOOST_CHECK(dsubs == c.subs);
    BOOST_CHECK_EQUAL(handovers, expected_handovers);
    BOOST_CHECK(handovers > 0);
  }
}
