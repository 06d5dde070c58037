#define BOOST_TEST_MODULE rt_triangulate
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <map>
#include <set>

#include "rt/intersect.h"
#include "rt/triangulate.h"
#include "test_util.h"

// Ear clipping of planar, possibly concave polygons: areas add up, the triangles tile
// the polygon exactly (every interior edge shared by exactly two triangles with
// opposite orientation, no T-junctions), degenerate input gives no degenerate output,
// and rays into the triangulated polygon never slip through (float and double).

using namespace transray::rt;
using namespace transray::rt::test;

namespace {

using Tris = std::vector<std::array<std::uint32_t, 3>>;

struct P2 { double x, y; };

// 36 teeth of 4 vertices: 144 vertices, strongly concave (like the SPD gears' faces).
std::vector<P2> gear2d() {
  std::vector<P2> g;
  const double pi = 3.14159265358979323846;
  for (int k = 0; k < 36; ++k) {
    const double a = k * 2 * pi / 36, s = 2 * pi / 36;
    for (const auto& [r, f] : {std::pair{0.8, 0.0}, {1.0, 0.2}, {1.0, 0.5}, {0.8, 0.7}})
      g.push_back({r * std::cos(a + f * s), r * std::sin(a + f * s)});
  }
  return g;
}

// Embed 2D points in a tilted plane far from the origin.
std::vector<dvec3> embed(const std::vector<P2>& p, const dvec3& origin) {
  const dvec3 u = glm::normalize(dvec3(1, 0.3, -0.4)), n = glm::normalize(glm::cross(u, dvec3(0.2, 1, 0.5)));
  const dvec3 v = glm::cross(n, u);
  std::vector<dvec3> out;
  for (const P2& q : p) out.push_back(origin + q.x * u + q.y * v);
  return out;
}

double area2d(const std::vector<P2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const P2 &s = p[i], &t = p[(i + 1) % p.size()];
    a += s.x * t.y - t.x * s.y;
  }
  return a / 2;
}

bool in_polygon(const std::vector<P2>& p, double x, double y) {  // crossing number
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if ((p[i].y > y) != (p[j].y > y) &&
        x < (p[j].x - p[i].x) * (y - p[i].y) / (p[j].y - p[i].y) + p[i].x)
      in = !in;
  return in;
}

double orient(const P2& a, const P2& b, const P2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

double seg_dist(const P2& a, const P2& b, double x, double y) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  double t = ((x - a.x) * dx + (y - a.y) * dy) / (dx * dx + dy * dy);
  t = std::max(0.0, std::min(1.0, t));
  return std::hypot(a.x + t * dx - x, a.y + t * dy - y);
}

// Tiling check: directed edges of the triangles = boundary edges once each, and every
// other directed edge appears exactly once together with its reverse.
void check_tiling(const Tris& tris, const std::vector<std::uint32_t>& boundary) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> e;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++e[{t[k], t[(k + 1) % 3]}];
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> bnd;
  for (std::size_t i = 0; i < boundary.size(); ++i) ++bnd[{boundary[i], boundary[(i + 1) % boundary.size()]}];
  for (const auto& [k, n] : e) {
    BOOST_TEST(n == 1);
    if (bnd.count(k)) continue;
    const auto rev = e.find({k.second, k.first});
    BOOST_TEST((rev != e.end() && rev->second == 1));
  }
  for (const auto& [k, n] : bnd) BOOST_TEST(e.count(k) == 1u);
}

double tri_area3(const std::vector<dvec3>& v, const std::array<std::uint32_t, 3>& t, const dvec3& n) {
  return 0.5 * glm::dot(glm::cross(v[t[1]] - v[t[0]], v[t[2]] - v[t[0]]), n);  // signed along n
}

std::vector<std::uint32_t> iota(std::size_t n) {
  std::vector<std::uint32_t> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint32_t>(i);
  return b;
}

}  // namespace

BOOST_AUTO_TEST_CASE(gear_face_144_vertices) {
  const auto g2 = gear2d();
  BOOST_REQUIRE(g2.size() == 144u);
  for (const dvec3& origin : {dvec3(0), dvec3(1e5, -3e4, 2e2)}) {
    const auto v = embed(g2, origin);
    const Tris tris = triangulate_polygon(v);
    BOOST_TEST(tris.size() == 142u);  // n - 2 for a simple polygon
    const dvec3 n = glm::normalize(glm::cross(v[1] - v[0], v[2] - v[0]));
    const dvec3 nn = glm::normalize(glm::cross(dvec3(1, 0.3, -0.4), dvec3(0.2, 1, 0.5)));
    double area = 0;
    for (const auto& t : tris) {
      const double a = tri_area3(v, t, nn);
      BOOST_TEST(a > 0);  // same orientation as the polygon, no slivers of zero area
      area += a;
    }
    (void)n;
    const double ref = area2d(g2);
    BOOST_TEST(std::fabs(area - ref) <= 1e-9 * ref);
    check_tiling(tris, iota(v.size()));
    // Point-in-polygon agreement (2D, away from the boundary).
    Rng rng(61);
    int tested = 0;
    for (int i = 0; i < 20000; ++i) {
      const double x = rng.uniform(-1.1, 1.1), y = rng.uniform(-1.1, 1.1);
      double dmin = 1e9;
      for (std::size_t k = 0; k < g2.size(); ++k) dmin = std::min(dmin, seg_dist(g2[k], g2[(k + 1) % g2.size()], x, y));
      if (dmin < 1e-9) continue;
      ++tested;
      int covering = 0;
      for (const auto& t : tris) {
        const P2 &a = g2[t[0]], &b = g2[t[1]], &c = g2[t[2]], p{x, y};
        covering += orient(a, b, p) > 0 && orient(b, c, p) > 0 && orient(c, a, p) > 0;
      }
      BOOST_TEST(covering == (in_polygon(g2, x, y) ? 1 : 0));
    }
    BOOST_TEST(tested > 19000);
  }
}

BOOST_AUTO_TEST_CASE(collinear_repeated_and_clockwise) {
  // Unit square with midpoints on every edge, a repeated vertex and the closing vertex
  // repeated: area 1, every distinct vertex used (so neighbours sharing the midpoints
  // meet without T-junctions), no zero-area triangle.
  const std::vector<P2> sq{{0, 0}, {0.5, 0}, {1, 0}, {1, 0}, {1, 0.5}, {1, 1}, {0.5, 1}, {0, 1}, {0, 0.5}, {0, 0}};
  const auto v = embed(sq, dvec3(3, 4, 5));
  const dvec3 nn = glm::normalize(glm::cross(dvec3(1, 0.3, -0.4), dvec3(0.2, 1, 0.5)));
  const Tris tris = triangulate_polygon(v);
  double area = 0;
  std::set<std::uint32_t> used;
  for (const auto& t : tris) {
    BOOST_TEST(tri_area3(v, t, nn) > 1e-12);
    area += tri_area3(v, t, nn);
    used.insert(t.begin(), t.end());
  }
  BOOST_TEST(std::fabs(area - 1) <= 1e-12);
  BOOST_TEST(tris.size() == 6u);  // 8 distinct vertices
  for (const std::uint32_t k : {1u, 4u, 6u, 8u}) BOOST_TEST(used.count(k) == 1u);
  check_tiling(tris, {0, 1, 2, 4, 5, 6, 7, 8});
  // Clockwise input: triangles keep the polygon's (clockwise) orientation.
  std::vector<dvec3> cw(v.rbegin(), v.rend());
  double a2 = 0;
  for (const auto& t : triangulate_polygon(cw)) {
    BOOST_TEST(tri_area3(cw, t, nn) < 0);
    a2 += tri_area3(cw, t, nn);
  }
  BOOST_TEST(std::fabs(a2 + 1) <= 1e-12);
  // A reflex vertex lying exactly on a candidate diagonal: the L shape
  // (0,0) (2,0) (2,1) (1,1) (1,2) (0,2): ear (2,1)-(1,1)... must not skip (1,1).
  const std::vector<P2> L{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const auto vl = embed(L, dvec3(0));
  const Tris tl = triangulate_polygon(vl);
  double al = 0;
  for (const auto& t : tl) al += tri_area3(vl, t, nn);
  BOOST_TEST(std::fabs(al - 3) <= 1e-12);
  check_tiling(tl, iota(6));
}

// A square with a square hole joined by a bridge (the bridge's two vertices each appear
// twice): area 12, and the hole stays empty.
BOOST_AUTO_TEST_CASE(keyhole_polygon) {
  const std::vector<P2> k{{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 0}, {1, 1}, {1, 3}, {3, 3}, {3, 1}, {1, 1}};
  const auto v = embed(k, dvec3(0));
  const dvec3 nn = glm::normalize(glm::cross(dvec3(1, 0.3, -0.4), dvec3(0.2, 1, 0.5)));
  const Tris tris = triangulate_polygon(v);
  double area = 0;
  for (const auto& t : tris) {
    BOOST_TEST(tri_area3(v, t, nn) > 0);
    area += tri_area3(v, t, nn);
  }
  BOOST_TEST(std::fabs(area - 12) <= 1e-12);
  for (const P2& q : {P2{2, 2}, P2{1.5, 2.5}, P2{2.9, 1.1}}) {
    int covering = 0;
    for (const auto& t : tris)
      covering += orient(k[t[0]], k[t[1]], q) > 0 && orient(k[t[1]], k[t[2]], q) > 0 && orient(k[t[2]], k[t[0]], q) > 0;
    BOOST_TEST(covering == 0);
  }
}

BOOST_AUTO_TEST_CASE(zero_area_polygons) {
  BOOST_TEST(triangulate_polygon({}).empty());
  BOOST_TEST(triangulate_polygon({dvec3(0), dvec3(1, 0, 0)}).empty());
  BOOST_TEST(triangulate_polygon({dvec3(1), dvec3(1), dvec3(1), dvec3(1)}).empty());
  BOOST_TEST(triangulate_polygon({dvec3(0), dvec3(1, 1, 1), dvec3(2, 2, 2), dvec3(3, 3, 3)}).empty());
  BOOST_TEST(triangulate_polygon({dvec3(0), dvec3(1, 2, 0), dvec3(2, 4, 0), dvec3(1, 2, 0)}).empty());
  // A spike (there and back along a line) attached to a triangle adds no area.
  const Tris t = triangulate_polygon({dvec3(0), dvec3(1, 0, 0), dvec3(2, 0, 0), dvec3(1, 0, 0), dvec3(0, 1, 0)});
  double a = 0;
  const std::vector<dvec3> vs{dvec3(0), dvec3(1, 0, 0), dvec3(2, 0, 0), dvec3(1, 0, 0), dvec3(0, 1, 0)};
  for (const auto& tr : t) a += tri_area3(vs, tr, dvec3(0, 0, 1));
  BOOST_TEST(std::fabs(a - 0.5) <= 1e-12);
}

// The triangulated gear as the renderer sees it (vertices rounded to R once): every ray
// through a point of the polygon hits at least one triangle, points outside none.
BOOST_AUTO_TEST_CASE_TEMPLATE(triangulated_gear_is_watertight, R, reals) {
  const auto g2 = gear2d();
  const dvec3 origin(1.5, -2, 0.5);
  const auto v = embed(g2, origin);
  const Tris tris = triangulate_polygon(v);
  std::vector<Vec3<R>> vr;
  for (const auto& p : v) vr.push_back(to<R>(p));
  std::vector<Triangle<R>> tr;
  for (const auto& t : tris) tr.push_back({vr[t[0]], vr[t[1]], vr[t[2]]});
  const dvec3 u = glm::normalize(dvec3(1, 0.3, -0.4)), n = glm::normalize(glm::cross(u, dvec3(0.2, 1, 0.5)));
  const dvec3 w = glm::cross(n, u);
  Rng rng(62);
  int leaks = 0, ghosts = 0, inside = 0;
  for (int i = 0; i < 20000; ++i) {
    // Half the targets are polygon vertices or points on the triangulation's diagonals.
    double x, y;
    if (i % 2) {
      x = rng.uniform(-1.05, 1.05);
      y = rng.uniform(-1.05, 1.05);
    } else {
      const auto& t = tris[rng.next() % tris.size()];
      const double f = rng.uniform();
      const P2 &a = g2[t[0]], &b = g2[t[1 + rng.next() % 2]];
      x = a.x + f * (b.x - a.x);
      y = a.y + f * (b.y - a.y);
    }
    double dmin = 1e9;
    for (std::size_t k = 0; k < g2.size(); ++k) dmin = std::min(dmin, seg_dist(g2[k], g2[(k + 1) % g2.size()], x, y));
    const bool in = in_polygon(g2, x, y);
    if (dmin < 1e-4) continue;  // the outer boundary itself is not shared with anything here
    const dvec3 target = origin + x * u + y * w;
    const dvec3 o = target + 3.0 * glm::normalize(n + 0.7 * rng.unit());
    const PreparedRay<R> pr = prepare_ray(Ray<R>{to<R>(o), to<R>(target - o)});
    int hits = 0;
    for (const auto& t : tr) {
      TriangleHit<R> h;
      hits += intersect(t, pr, std::numeric_limits<R>::infinity(), h);
    }
    if (in) {
      ++inside;
      leaks += hits == 0;
    } else {
      ghosts += hits != 0;
    }
  }
  std::printf("%s gear: %d rays into the polygon, %d leaks, %d hits outside\n", real_name<R>(), inside, leaks, ghosts);
  BOOST_TEST(inside > 5000);
  BOOST_TEST(leaks == 0);
  BOOST_TEST(ghosts == 0);
}
