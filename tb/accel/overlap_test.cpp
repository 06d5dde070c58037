#define BOOST_TEST_MODULE accel_overlap
#include <boost/mpl/list.hpp>
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "accel/dda.h"
#include "accel/grid.h"
#include "accel/overlap.h"

using namespace transray;
using reals = boost::mpl::list<float, double>;

namespace {

template <class R>
rt::Vec3<R> rnd(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return rt::Vec3<R>(R(u(rng)), R(u(rng)), R(u(rng)));
}

template <class R>
bool inside(const rt::Bounds3<R>& b, long double x, long double y, long double z) {
  return b.lo[0] <= x && x <= b.hi[0] && b.lo[1] <= y && y <= b.hi[1] && b.lo[2] <= z && z <= b.hi[2];
}

// Long-double Moeller-Trumbore, closed edges: the reference hit.
template <class R>
bool ref_hit(const rt::Ray<R>& r, const rt::Triangle<R>& t, long double& th) {
  long double o[3], d[3], p0[3], e1[3], e2[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = r.origin[a];
    d[a] = r.direction[a];
    p0[a] = t.p0[a];
    e1[a] = (long double)t.p1[a] - p0[a];
    e2[a] = (long double)t.p2[a] - p0[a];
  }
  const long double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
  const long double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
  if (det == 0) return false;
  const long double tv[3] = {o[0] - p0[0], o[1] - p0[1], o[2] - p0[2]};
  const long double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
  if (u < 0 || u > 1) return false;
  const long double q[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
  const long double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
  if (v < 0 || u + v > 1) return false;
  th = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
  return th > 0;
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(triangle_box_is_conservative_and_useful, R, reals) {
  std::mt19937 rng(11);
  int rejected = 0, cases = 0;
  for (int i = 0; i < 4000; ++i) {
    const rt::Triangle<R> t{rnd<R>(rng, -3, 3), rnd<R>(rng, -3, 3), rnd<R>(rng, -3, 3)};
    rt::Vec3<R> c = rnd<R>(rng, -2, 2), h = rnd<R>(rng, 0.05, 0.8);
    if (i % 10 == 0) h[i % 3] = 0;  // flat boxes too
    const rt::Bounds3<R> b{c - h, c + h};
    const bool ov = accel::triangle_overlaps_box(t, b);
    // Any point of the triangle inside the box forces true.
    const int n = 40;
    bool some_inside = false;
    for (int p = 0; p <= n && !some_inside; ++p)
      for (int q = 0; p + q <= n && !some_inside; ++q) {
        const long double u = (long double)p / n, v = (long double)q / n, w = 1 - u - v;
        long double x[3];
        for (int a = 0; a < 3; ++a) x[a] = w * t.p0[a] + u * t.p1[a] + v * t.p2[a];
        some_inside = inside(b, x[0], x[1], x[2]);
      }
    if (some_inside) BOOST_REQUIRE_MESSAGE(ov, "triangle " << i << " meets the box but was rejected");
    // Bounding boxes overlap yet the triangle misses: the filter's reason to exist.
    bool bb = true;
    for (int a = 0; a < 3; ++a)
      bb = bb && std::min({t.p0[a], t.p1[a], t.p2[a]}) <= b.hi[a] && std::max({t.p0[a], t.p1[a], t.p2[a]}) >= b.lo[a];
    if (bb) {
      ++cases;
      rejected += !ov;
    }
  }
  BOOST_TEST_MESSAGE(rejected << " of " << cases << " bbox-overlapping triangles rejected");
  BOOST_CHECK(rejected > cases / 10);
  // A triangle touching a box only at a vertex, and one in the box's face plane.
  const rt::Bounds3<R> unit{rt::Vec3<R>(0, 0, 0), rt::Vec3<R>(1, 1, 1)};
  BOOST_CHECK(accel::triangle_overlaps_box(rt::Triangle<R>{rt::Vec3<R>(1, 1, 1), rt::Vec3<R>(2, 1, 1), rt::Vec3<R>(1, 2, 3)}, unit));
  BOOST_CHECK(accel::triangle_overlaps_box(rt::Triangle<R>{rt::Vec3<R>(-1, -1, 1), rt::Vec3<R>(3, -1, 1), rt::Vec3<R>(-1, 3, 1)}, unit));
  // Plane x+y+z=2 cuts the unit cube (its edge passes the cube's corner (1,1,0)).
  BOOST_CHECK(accel::triangle_overlaps_box(rt::Triangle<R>{rt::Vec3<R>(2, 0, 0), rt::Vec3<R>(0, 2, 0), rt::Vec3<R>(0, 0, R(2.1))}, unit));
  // In the z=0 face plane but beyond the line x+y=3: bounding boxes overlap, triangle misses.
  BOOST_CHECK(!accel::triangle_overlaps_box(rt::Triangle<R>{rt::Vec3<R>(R(1.6), R(1.6), 0), rt::Vec3<R>(3, 0, 0), rt::Vec3<R>(0, 3, 0)}, unit));
  // Degenerate (collinear) triangle crossing the box is kept.
  BOOST_CHECK(accel::triangle_overlaps_box(rt::Triangle<R>{rt::Vec3<R>(-1, R(0.5), R(0.5)), rt::Vec3<R>(0, R(0.5), R(0.5)), rt::Vec3<R>(2, R(0.5), R(0.5))}, unit));
}

BOOST_AUTO_TEST_CASE_TEMPLATE(sphere_box, R, reals) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.01, 2);
  // Also far from the origin (huge coordinates, coarse ulps): the same rules hold.
  const double far = sizeof(R) == 4 ? 1e4 : 1e9;
  for (int i = 0; i < 4000; ++i) {
    const rt::Vec3<R> off(R(i % 2 ? far : 0.0));
    const rt::Sphere<R> s{rnd<R>(rng, -3, 3) + off, R(u(rng))};
    const rt::Vec3<R> c = rnd<R>(rng, -2, 2), h = rnd<R>(rng, 0.05, 0.8);
    const rt::Bounds3<R> b{c - h, c + h};
    long double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const long double x = s.centre[a];
      const long double d = x < b.lo[a] ? b.lo[a] - x : (x > b.hi[a] ? x - b.hi[a] : 0);
      d2 += d * d;
    }
    const long double r = s.radius;
    const bool ov = accel::sphere_overlaps_box(s, b);
    if (d2 <= r * r) BOOST_REQUIRE(ov);
    if (d2 > r * r * 1.0001L) BOOST_REQUIRE(!ov);
  }
}

// The surface test: a box that holds a point of the sphere's surface is kept (points
// sampled on the surface, inside the box); a box whose farthest corner is clearly inside
// the ball, or that misses the ball, is left out.
BOOST_AUTO_TEST_CASE_TEMPLATE(sphere_surface_box, R, reals) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(0.01, 2);
  std::normal_distribution<double> nd(0, 1);
  int inside = 0, kept = 0;
  // Also far from the origin (huge coordinates, coarse ulps): the same rules hold.
  const double far = sizeof(R) == 4 ? 1e4 : 1e9;
  for (int i = 0; i < 4000; ++i) {
    const rt::Vec3<R> off(R(i % 2 ? far : 0.0));
    const rt::Sphere<R> s{rnd<R>(rng, -3, 3) + off, R(u(rng))};
    const rt::Vec3<R> c = s.centre + rnd<R>(rng, -1.3, 1.3) * s.radius, h = rnd<R>(rng, 0.02, 0.4) * s.radius;
    const rt::Bounds3<R> b{c - h, c + h};
    long double f2 = 0;
    for (int a = 0; a < 3; ++a) {
      const long double x = s.centre[a];
      const long double f = std::max(std::fabs(x - (long double)b.lo[a]), std::fabs((long double)b.hi[a] - x));
      f2 += f * f;
    }
    const long double r = s.radius;
    const bool ov = accel::sphere_surface_overlaps_box(s, b);
    if (ov) BOOST_REQUIRE(accel::sphere_overlaps_box(s, b));
    if (f2 < r * r * 0.9999L) {
      BOOST_REQUIRE(!ov);
      ++inside;
    }
    if (ov) ++kept;
    // Surface points in the box keep it (a hit there must find the sphere listed).
    for (int k = 0; k < 64; ++k) {
      rt::Vec3<double> d(nd(rng), nd(rng), nd(rng));
      const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      if (!(len > 0)) continue;
      bool in = true;
      for (int a = 0; a < 3; ++a) {
        const double p = double(s.centre[a]) + double(s.radius) * d[a] / len;
        in = in && p >= double(b.lo[a]) && p <= double(b.hi[a]);
      }
      if (in) BOOST_REQUIRE(ov);
    }
  }
  BOOST_TEST(inside > 100);  // the cases the test is about occur
  BOOST_TEST(kept > 100);
  // The cell at the centre of a large sphere: left out; one across its surface: kept.
  const rt::Sphere<R> big{rt::Vec3<R>(0, 0, 0), R(4)};
  BOOST_TEST(!accel::sphere_surface_overlaps_box(big, rt::Bounds3<R>{rt::Vec3<R>(-1), rt::Vec3<R>(1)}));
  BOOST_TEST(accel::sphere_surface_overlaps_box(big, rt::Bounds3<R>{rt::Vec3<R>(3, -1, -1), rt::Vec3<R>(5, 1, 1)}));
  // A box whose far corner is just on or beyond the surface: kept.
  const R k = R(4) / std::sqrt(R(3)) * (1 + 4 * std::numeric_limits<R>::epsilon());
  BOOST_TEST(accel::sphere_surface_overlaps_box(big, rt::Bounds3<R>{rt::Vec3<R>(0), rt::Vec3<R>(k, k, k)}));
}

// End to end with the filter: a ray's (reference) hit on a triangle is in a visited cell
// whose t range contains the hit, in scenes of long thin triangles (gear-like fans).
BOOST_AUTO_TEST_CASE_TEMPLATE(filtered_grid_keeps_every_hit, R, reals) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd(0, 1);
  for (double offset : {0.0, sizeof(R) == 4 ? 100.0 : 1e5}) {
    std::vector<rt::Triangle<R>> tris;
    std::vector<rt::Bounds3<R>> bounds;
    for (int i = 0; i < 600; ++i) {
      const rt::Vec3<R> off{R(offset), R(offset), R(offset)};
      const rt::Vec3<R> a = rnd<R>(rng, -4, 4) + off;
      const rt::Triangle<R> t{a, a + rnd<R>(rng, -3, 3), a + rnd<R>(rng, -0.2, 0.2)};
      tris.push_back(t);
      rt::Bounds3<R> b;
      for (int k = 0; k < 3; ++k) {
        b.lo[k] = std::min({t.p0[k], t.p1[k], t.p2[k]});
        b.hi[k] = std::max({t.p0[k], t.p1[k], t.p2[k]});
      }
      bounds.push_back(b);
    }
    const accel::CellFilter<R> f = [&](uint32_t p, const rt::Bounds3<R>& cell) {
      return accel::triangle_overlaps_box(tris[p], cell);
    };
    const accel::Grid<R> plain = accel::build_grid(bounds);
    const accel::Grid<R> g = accel::build_grid(bounds, accel::GridOptions{}, f);
    BOOST_TEST_MESSAGE("references: " << plain.cells.items.size() << " by bounds, " << g.cells.items.size() << " exact");
    BOOST_CHECK(g.cells.items.size() < plain.cells.items.size() * 3 / 4);
    int hits = 0;
    for (int ri = 0; ri < 400; ++ri) {
      rt::Ray<R> r;
      for (int a = 0; a < 3; ++a) {
        r.origin[a] = R(offset + u(rng) * 16 - 8);
        r.direction[a] = R(nd(rng));
      }
      if (ri % 4 == 0) {  // aim at a triangle vertex or edge midpoint: grazing
        const auto& t = tris[static_cast<std::size_t>(u(rng) * tris.size())];
        for (int a = 0; a < 3; ++a) r.direction[a] = (ri % 8 ? t.p0[a] : R(0.5) * (t.p1[a] + t.p2[a])) - r.origin[a];
      }
      accel::DdaSetup<R> s;
      accel::DdaState<R> st;
      R te;
      struct V { long double t0, t1; int32_t cell; };
      std::vector<V> vis;
      if (accel::dda_begin(g, r, std::numeric_limits<R>::infinity(), s, st, te)) {
        long double t_in = te;
        do {
          const R e = accel::dda_exit(st);
          vis.push_back({t_in, e, st.linear});
          t_in = e;
        } while (accel::dda_step(g, s, st) != accel::DdaStep::end);
      }
      long double len = 0;
      for (int a = 0; a < 3; ++a) len += (long double)r.direction[a] * r.direction[a];
      const long double tol = 64 * (long double)std::numeric_limits<R>::epsilon() * (std::fabs(offset) + 20) / std::sqrt(len);
      for (uint32_t i = 0; i < tris.size(); ++i) {
        long double th;
        if (!ref_hit(r, tris[i], th)) continue;
        ++hits;
        bool found = false;
        for (const V& v : vis)
          if (v.t0 <= th + tol && v.t1 >= th - tol &&
              std::binary_search(g.cells.cell_begin(v.cell), g.cells.cell_end(v.cell), i)) {
            found = true;
            break;
          }
        BOOST_REQUIRE_MESSAGE(found, "hit on triangle " << i << " at t=" << (double)th << " not in its cell (ray " << ri << ")");
      }
    }
    BOOST_CHECK(hits > 100);
  }
}
