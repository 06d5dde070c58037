#define BOOST_TEST_MODULE accel_grid
#include <boost/mpl/list.hpp>
#include <boost/test/unit_test.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "accel/dda.h"
#include "accel/grid.h"
#include "accel/mailbox.h"

using namespace transray;
using accel::Grid;
using reals = boost::mpl::list<float, double>;

namespace {

template <class R>
std::vector<rt::Bounds3<R>> random_spheres(std::mt19937& rng, int n, double offset, double scale, double rmax) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<rt::Bounds3<R>> b;
  for (int i = 0; i < n; ++i) {
    const double r = (0.01 + u(rng) * rmax) * scale;
    rt::Bounds3<R> x;
    for (int a = 0; a < 3; ++a) {
      const double c = offset + (u(rng) * 10 - 5) * scale;
      x.lo[a] = R(c - r);
      x.hi[a] = R(c + r);
    }
    b.push_back(x);
  }
  return b;
}

template <class R>
bool overlaps_closed(const rt::Bounds3<R>& a, const rt::Bounds3<R>& b) {
  for (int k = 0; k < 3; ++k)
    if (a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k]) return false;
  return true;
}

template <class R>
void check_structure(const Grid<R>& g, const std::vector<rt::Bounds3<R>>& b) {
  const accel::CellTable& t = g.cells;
  for (int a = 0; a < 3; ++a) {
    BOOST_REQUIRE_EQUAL(t.res[a] % t.sub[a], 0);
    BOOST_REQUIRE_EQUAL(t.block[a] * t.sub[a], t.res[a]);
    BOOST_REQUIRE_EQUAL(g.planes[a].size(), static_cast<std::size_t>(t.res[a] + 1));
    BOOST_REQUIRE_EQUAL(g.planes[a].front(), g.box.lo[a]);
    BOOST_REQUIRE_EQUAL(g.planes[a].back(), g.box.hi[a]);
    for (int j = 0; j < t.res[a]; ++j) BOOST_REQUIRE(g.planes[a][j] <= g.planes[a][j + 1]);
  }
  BOOST_REQUIRE_EQUAL(t.offsets.size(), static_cast<std::size_t>(t.cell_count() + 1));
  BOOST_REQUIRE_EQUAL(t.offsets.back(), t.items.size());
  for (int c = 0; c < t.cell_count(); ++c)
    for (const uint32_t* p = t.cell_begin(c); p != t.cell_end(c); ++p) {
      BOOST_REQUIRE(*p < b.size());
      if (p + 1 != t.cell_end(c)) BOOST_REQUIRE(p[0] < p[1]);  // ascending, unique
    }
  // Conservative and tight to within the pad: a primitive is in exactly the cells its
  // closed bounds touch, give or take cells within the pad.
  for (uint32_t i = 0; i < b.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      BOOST_REQUIRE(g.box.lo[a] < b[i].lo[a]);
      BOOST_REQUIRE(g.box.hi[a] > b[i].hi[a]);
    }
    rt::Bounds3<R> padded = b[i];
    for (int a = 0; a < 3; ++a) {
      padded.lo[a] -= R(2) * g.pad;
      padded.hi[a] += R(2) * g.pad;
    }
    for (int z = 0; z < t.res[2]; ++z)
      for (int y = 0; y < t.res[1]; ++y)
        for (int x = 0; x < t.res[0]; ++x) {
          const int c = t.linear(x, y, z);
          const bool in = std::binary_search(t.cell_begin(c), t.cell_end(c), i);
          const rt::Bounds3<R> cb = g.cell_bounds(x, y, z);
          if (overlaps_closed(cb, b[i])) BOOST_REQUIRE_MESSAGE(in, "primitive " << i << " missing from a cell it touches");
          if (!overlaps_closed(cb, padded)) BOOST_REQUIRE_MESSAGE(!in, "primitive " << i << " in a far cell");
        }
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(woo_resolution_follows_density_and_aspect) {
  accel::GridOptions o;
  o.density = 8;
  auto r = accel::woo_resolution({1, 1, 1}, 1000, o);
  BOOST_CHECK(r == (std::array<int32_t, 3>{20, 20, 20}));
  r = accel::woo_resolution({4, 2, 1}, 1000, o);
  BOOST_CHECK_EQUAL(r[0], 2 * r[1]);
  BOOST_CHECK_EQUAL(r[1], 2 * r[2]);
  BOOST_CHECK(std::abs(double(r[0]) * r[1] * r[2] - 8000) < 1500);
  r = accel::woo_resolution({10, 10, 1e-9}, 800, o);  // flat: a square grid one cell thick
  BOOST_CHECK_EQUAL(r[2], 1);
  BOOST_CHECK_EQUAL(r[0], 80);
  o.max_axis_cells = 16;
  r = accel::woo_resolution({1, 1, 1}, 1000000, o);
  BOOST_CHECK(r == (std::array<int32_t, 3>{16, 16, 16}));
  o = accel::GridOptions{};
  o.max_cells = 1000;
  r = accel::woo_resolution({1, 1, 1}, 1000000, o);
  BOOST_CHECK(int64_t(r[0]) * r[1] * r[2] <= 1000);
  BOOST_CHECK(r[0] >= 9);
  BOOST_CHECK(accel::woo_resolution({0, 0, 0}, 5, o) == (std::array<int32_t, 3>{1, 1, 1}));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(insertion_is_conservative, R, reals) {
  std::mt19937 rng(5);
  for (double offset : {0.0, -37.0, 1000.0}) {
    const auto b = random_spheres<R>(rng, 300, offset, 1.0, 0.8);
    accel::GridOptions o;
    o.subregions = {4, 3, 2};
    const Grid<R> g = accel::build_grid(b, o);
    check_structure(g, b);
    for (int a = 0; a < 3; ++a) BOOST_CHECK_EQUAL(g.cells.sub[a], o.subregions[a]);
  }
  // A flat scene (all bounds in one plane) and a single primitive.
  std::vector<rt::Bounds3<R>> flat;
  for (int i = 0; i < 50; ++i) flat.push_back({rt::Vec3<R>(R(i), R(0), R(2)), rt::Vec3<R>(R(i + 1), R(i % 7), R(2))});
  const Grid<R> gf = accel::build_grid(flat);
  check_structure(gf, flat);
  BOOST_CHECK_EQUAL(gf.cells.res[2], 1);
  const std::vector<rt::Bounds3<R>> one{{rt::Vec3<R>(1, 1, 1), rt::Vec3<R>(1, 1, 1)}};
  const Grid<R> g1 = accel::build_grid(one);
  check_structure(g1, one);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(empty_bad_and_filtered_input, R, reals) {
  const Grid<R> g = accel::build_grid(std::vector<rt::Bounds3<R>>{});
  BOOST_CHECK_EQUAL(g.cells.cell_count(), 1);
  BOOST_CHECK(g.cells.items.empty());
  std::vector<rt::Bounds3<R>> bad{{rt::Vec3<R>(0, 0, 0), rt::Vec3<R>(1, 1, 1)},
                                  {rt::Vec3<R>(0, std::numeric_limits<R>::quiet_NaN(), 0), rt::Vec3<R>(1, 1, 1)}};
  BOOST_CHECK_THROW(accel::build_grid(bad), std::invalid_argument);
  bad[1] = {rt::Vec3<R>(2, 0, 0), rt::Vec3<R>(1, 1, 1)};
  BOOST_CHECK_THROW(accel::build_grid(bad), std::invalid_argument);
  BOOST_CHECK_THROW(accel::make_grid<R>({rt::Vec3<R>(0, 0, 0), rt::Vec3<R>(1, 1, 1)}, {6, 6, 6}, {4, 1, 1}),
                    std::invalid_argument);
  // The filter is consulted per (primitive, cell) and can drop pairs.
  std::mt19937 rng(9);
  const auto b = random_spheres<R>(rng, 100, 0, 1, 2);
  const Grid<R> all = accel::build_grid(b);
  const accel::CellFilter<R> even = [](uint32_t prim, const rt::Bounds3<R>&) { return prim % 2 == 0; };
  const Grid<R> half = accel::build_grid(b, accel::GridOptions{}, even);
  BOOST_CHECK(half.cells.items.size() < all.cells.items.size());
  for (uint32_t p : half.cells.items) BOOST_CHECK_EQUAL(p % 2, 0u);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(subregion_ids, R, reals) {
  std::mt19937 rng(3);
  const auto b = random_spheres<R>(rng, 2000, 0, 1, 0.3);
  const Grid<R> g = accel::build_grid(b);
  const accel::CellTable& t = g.cells;
  BOOST_CHECK(t.sub == (std::array<int32_t, 3>{8, 8, 8}));
  std::vector<int> count(t.subregion_count(), 0);
  for (int z = 0; z < t.res[2]; ++z)
    for (int y = 0; y < t.res[1]; ++y)
      for (int x = 0; x < t.res[0]; ++x) {
        const int32_t c[3] = {x, y, z};
        const int32_t s = t.subregion_of(c);
        BOOST_REQUIRE_EQUAL(s, t.subregion_id(x / t.block[0], y / t.block[1], z / t.block[2]));
        ++count[s];
        const std::vector<uint32_t> prims = t.primitives_of_subregion(s);
        const int32_t lc = t.linear(x, y, z);
        for (const uint32_t* p = t.cell_begin(lc); p != t.cell_end(lc); ++p)
          BOOST_REQUIRE(std::binary_search(prims.begin(), prims.end(), *p));
      }
  for (int n : count) BOOST_REQUIRE_EQUAL(n, t.block[0] * t.block[1] * t.block[2]);
}

// End to end: walking the grid never misses a primitive whose bounds the ray touches,
// and finds it in a cell that contains the ray's entry point into those bounds (so the
// renderer's "t <= cell exit" rule cannot lose the nearest hit).  Offset and scaled
// scenes included.
BOOST_AUTO_TEST_CASE_TEMPLATE(traversal_finds_every_touched_primitive, R, reals) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd(0, 1);
  const bool is_float = sizeof(R) == 4;
  for (double offset : {0.0, is_float ? 1e3 : 1e5}) {
    for (double scale : {1e-3, 1.0, 1e4}) {
      const auto b = random_spheres<R>(rng, 400, offset, scale, 0.4);
      const Grid<R> g = accel::build_grid(b);
      for (int ri = 0; ri < 200; ++ri) {
        rt::Ray<R> r;
        for (int a = 0; a < 3; ++a) {
          r.origin[a] = R(offset + (u(rng) * 14 - 7) * scale);
          r.direction[a] = R(nd(rng));
        }
        if (ri % 5 == 0) r.direction[ri % 3] = 0;
        if (ri % 7 == 0) {  // aim at a primitive's bounds corner: grazing
          const auto& t = b[static_cast<std::size_t>(u(rng) * b.size())];
          for (int a = 0; a < 3; ++a) r.direction[a] = (a == 1 ? t.hi[a] : t.lo[a]) - r.origin[a];
        }
        accel::DdaSetup<R> s;
        accel::DdaState<R> st;
        R te;
        struct V { long double t0, t1; int32_t cell; };
        std::vector<V> visited;
        if (accel::dda_begin(g, r, std::numeric_limits<R>::infinity(), s, st, te)) {
          long double t_in = te;
          for (;;) {
            const R e = accel::dda_exit(st);
            visited.push_back({t_in, e, st.linear});
            t_in = e;
            if (accel::dda_step(g, s, st) == accel::DdaStep::end) break;
          }
        }
        long double len = 0, omax = 0;
        for (int a = 0; a < 3; ++a) {
          len += (long double)r.direction[a] * r.direction[a];
          omax = std::max({omax, std::fabs((long double)r.origin[a]), std::fabs((long double)g.box.lo[a]),
                           std::fabs((long double)g.box.hi[a])});
        }
        len = std::sqrt(len);
        const long double tol_t = 64 * (long double)std::numeric_limits<R>::epsilon() * omax / len;
        for (uint32_t i = 0; i < b.size(); ++i) {
          long double t0 = 0, t1 = std::numeric_limits<long double>::infinity();
          bool hit = true;
          for (int a = 0; a < 3 && hit; ++a) {
            const long double o = r.origin[a], d = r.direction[a], lo = b[i].lo[a], hi = b[i].hi[a];
            if (d == 0) { hit = lo <= o && o <= hi; continue; }
            long double tn = (lo - o) / d, tf = (hi - o) / d;
            if (tn > tf) std::swap(tn, tf);
            t0 = std::max(t0, tn);
            t1 = std::min(t1, tf);
            hit = t0 <= t1;
          }
          if (!hit) continue;
          bool found = false;
          for (const V& v : visited) {
            if (v.t0 > t0 + tol_t || v.t1 < t0 - tol_t) continue;
            if (std::binary_search(g.cells.cell_begin(v.cell), g.cells.cell_end(v.cell), i)) { found = true; break; }
          }
          BOOST_REQUIRE_MESSAGE(found, "primitive " << i << " touched at t=" << (double)t0 << " not found (offset "
                                                    << offset << ", scale " << scale << ", ray " << ri << ")");
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(mailbox_stamps) {
  accel::Mailbox m(10);
  m.next();
  BOOST_CHECK(m.first_visit(3));
  BOOST_CHECK(!m.first_visit(3));
  BOOST_CHECK(m.first_visit(4));
  m.next();
  BOOST_CHECK(m.first_visit(3));
  BOOST_CHECK(!m.first_visit(3));
  m.resize(2);
  BOOST_CHECK_EQUAL(m.size(), 2u);
  BOOST_CHECK(m.first_visit(1));
}

// Build and traversal figures (printed, never asserted).
BOOST_AUTO_TEST_CASE_TEMPLATE(build_10k_primitives, R, reals) {
  std::mt19937 rng(42);
  const auto b = random_spheres<R>(rng, 10000, 0, 1, 0.1);
  const auto t0 = std::chrono::steady_clock::now();
  const Grid<R> g = accel::build_grid(b);
  const auto t1 = std::chrono::steady_clock::now();
  BOOST_CHECK_EQUAL(g.cells.offsets.back(), g.cells.items.size());
  BOOST_CHECK(g.cells.items.size() >= b.size());
  // Traversal rate over the whole grid.
  std::uniform_real_distribution<double> u(-1, 1);
  accel::DdaSetup<R> s;
  accel::DdaState<R> st;
  R te;
  uint64_t steps = 0, items = 0;
  const auto t2 = std::chrono::steady_clock::now();
  for (int i = 0; i < 20000; ++i) {
    const rt::Ray<R> r{rt::Vec3<R>(R(u(rng) * 4), R(u(rng) * 4), R(u(rng) * 4)), rt::Vec3<R>(R(u(rng)), R(u(rng)), R(u(rng)))};
    if (!accel::dda_begin(g, r, std::numeric_limits<R>::infinity(), s, st, te)) continue;
    do {
      ++steps;
      items += g.cells.offsets[st.linear + 1] - g.cells.offsets[st.linear];
    } while (accel::dda_step(g, s, st) != accel::DdaStep::end);
  }
  const auto t3 = std::chrono::steady_clock::now();
  const double build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double walk_s = std::chrono::duration<double>(t3 - t2).count();
  std::cout << "accel build " << (sizeof(R) == 4 ? "float" : "double") << ": 10000 primitives, " << g.cells.res[0]
            << "x" << g.cells.res[1] << "x" << g.cells.res[2] << " cells, " << g.cells.items.size() << " refs, "
            << build_ms << " ms; DDA " << steps / walk_s / 1e6 << " Mcells/s (" << items << " refs seen)\n";
}
