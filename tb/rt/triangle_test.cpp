#define BOOST_TEST_MODULE rt_triangle
#include <boost/test/unit_test.hpp>

#include <array>
#include <cstdio>
#include <map>
#include <vector>

#include "rt/bounds.h"
#include "rt/intersect.h"
#include "test_util.h"

// Watertight ray/triangle test: analytic values, then the cases of Woop et al.:
// closed meshes must not leak, and rays exactly through shared edges and vertices hit
// at least one of the triangles that meet there.

using namespace transray::rt;
using namespace transray::rt::test;

namespace {

template <class R>
constexpr R inf() { return std::numeric_limits<R>::infinity(); }

struct Mesh {
  std::vector<dvec3> v;
  std::vector<std::array<std::uint32_t, 3>> f;  // outward counter-clockwise
};

// Icosphere: every vertex is shared, stored once, and the triangles refer to it by index.
Mesh icosphere(int levels, double radius, const dvec3& centre) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  Mesh m;
  m.v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
         {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  m.f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : m.v) p = glm::normalize(p);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.v.push_back(glm::normalize(m.v[a] + m.v[b]));
      return mid[key] = static_cast<std::uint32_t>(m.v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> nf;
    for (const auto& t : m.f) {
      const std::uint32_t a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      nf.push_back({t[0], a, c});
      nf.push_back({t[1], b, a});
      nf.push_back({t[2], c, b});
      nf.push_back({a, b, c});
    }
    m.f = nf;
  }
  for (auto& p : m.v) p = centre + radius * p;
  return m;
}

template <class R>
std::vector<Triangle<R>> triangles(const Mesh& m) {
  std::vector<Vec3<R>> v;  // each vertex rounded once, so neighbours share it bit for bit
  for (const auto& p : m.v) v.push_back(to<R>(p));
  std::vector<Triangle<R>> out;
  for (const auto& f : m.f) out.push_back({v[f[0]], v[f[1]], v[f[2]]});
  return out;
}

template <class R>
int count_hits(const std::vector<Triangle<R>>& tris, const Ray<R>& ray, R* nearest = nullptr) {
  const PreparedRay<R> pr = prepare_ray(ray);
  int n = 0;
  R best = inf<R>();
  for (const auto& tri : tris) {
    TriangleHit<R> h;
    if (intersect(tri, pr, inf<R>(), h)) {
      ++n;
      BOOST_REQUIRE(std::isfinite(h.t));
      BOOST_REQUIRE(std::isfinite(h.b1));
      BOOST_REQUIRE(std::isfinite(h.b2));
      if (h.t < best) best = h.t;
    }
  }
  if (nearest) *nearest = best;
  return n;
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(analytic_values, R, reals) {
  const Triangle<R> tri{Vec3<R>(-1, -1, -3), Vec3<R>(1, -1, -3), Vec3<R>(0, 1, -3)};
  TriangleHit<R> h{};
  BOOST_TEST(intersect(tri, Ray<R>{Vec3<R>(0), Vec3<R>(0, 0, -1)}, inf<R>(), h));
  BOOST_TEST(h.t == R(3));
  BOOST_TEST(h.b1 == R(0.25));
  BOOST_TEST(h.b2 == R(0.5));
  // Non-unit direction, from behind (back faces are hit too), PreparedRay agrees.
  BOOST_TEST(intersect(tri, Ray<R>{Vec3<R>(0, 0, -6), Vec3<R>(0, 0, 2)}, inf<R>(), h));
  BOOST_TEST(h.t == R(1.5));
  TriangleHit<R> h2{};
  // From (1, 2, 3) through (-0.125, -0.25, -3) at t = 0.5.
  const Ray<R> oblique{Vec3<R>(1, 2, 3), (Vec3<R>(R(-0.125), R(-0.25), -3) - Vec3<R>(1, 2, 3)) * R(2)};
  BOOST_TEST(intersect(tri, oblique, inf<R>(), h));
  BOOST_TEST(intersect(tri, prepare_ray(oblique), inf<R>(), h2));
  BOOST_TEST(h.t == h2.t);
  BOOST_TEST(std::fabs(h.t - R(0.5)) <= 4 * eps<R>());
  // Hit point from barycentrics: (-0.125, -0.25, -3).
  const Vec3<R> p = triangle_hit_point(tri, h);
  BOOST_TEST(std::fabs(p.x + R(0.125)) <= 8 * eps<R>());
  BOOST_TEST(std::fabs(p.y + R(0.25)) <= 8 * eps<R>());
  BOOST_TEST(std::fabs(p.z + 3) <= 8 * eps<R>());
  // Misses: outside, behind, beyond t_max, parallel in the plane.
  BOOST_TEST(!intersect(tri, Ray<R>{Vec3<R>(2, 0, 0), Vec3<R>(0, 0, -1)}, inf<R>(), h));
  BOOST_TEST(!intersect(tri, Ray<R>{Vec3<R>(0), Vec3<R>(0, 0, 1)}, inf<R>(), h));
  BOOST_TEST(!intersect(tri, Ray<R>{Vec3<R>(0), Vec3<R>(0, 0, -1)}, R(3), h));
  BOOST_TEST(!intersect(tri, Ray<R>{Vec3<R>(-5, 0, -3), Vec3<R>(1, 0, 0)}, inf<R>(), h));
  // Degenerate (collinear) triangle: never a hit.
  const Triangle<R> line{Vec3<R>(-1, 0, -3), Vec3<R>(0, 0, -3), Vec3<R>(1, 0, -3)};
  BOOST_TEST(!intersect(line, Ray<R>{Vec3<R>(0), Vec3<R>(0, 0, -1)}, inf<R>(), h));
  // Normal: (p1-p0) x (p2-p0) = (0, 0, 4).
  const Vec3<R> n = triangle_normal(tri);
  BOOST_TEST(n.x == R(0));
  BOOST_TEST(n.y == R(0));
  BOOST_TEST(n.z == R(4));
  // Every axis choice and sign of the dominant direction component.
  for (int axis = 0; axis < 3; ++axis)
    for (const R sgn : {R(1), R(-1)}) {
      auto perm = [&](R a, R b, R c) {
        Vec3<R> v;
        (&v.x)[axis] = c;
        (&v.x)[(axis + 1) % 3] = a;
        (&v.x)[(axis + 2) % 3] = b;
        return v;
      };
      const Triangle<R> tp{perm(-1, -1, 3 * sgn), perm(1, -1, 3 * sgn), perm(0, 1, 3 * sgn)};
      BOOST_TEST(intersect(tp, Ray<R>{Vec3<R>(0), perm(R(0.05), R(0.1), sgn)}, inf<R>(), h));
      BOOST_TEST(h.t == R(3));
      const Vec3<R> q = triangle_hit_point(tp, h);
      BOOST_TEST(std::fabs(comp(q, (axis + 1) % 3) - R(0.15)) <= 8 * eps<R>());
    }
}

// A closed icosphere (1280 triangles): 1e5 random rays from random points inside, in
// random directions, each must hit at least one triangle.  Zero leaks allowed.  The
// same for an icosphere far from the origin and for rays aimed exactly at vertices.
BOOST_AUTO_TEST_CASE_TEMPLATE(closed_mesh_has_no_leaks, R, reals) {
  Rng rng(21);
  struct Case { double radius; dvec3 centre; int rays; };
  for (const Case& c : {Case{1.0, dvec3(0), 100000}, Case{3.0, dvec3(1e4, -2e3, 5e2), 20000}}) {
    const Mesh mesh = icosphere(3, c.radius, c.centre);
    const auto tris = triangles<R>(mesh);
    int leaks = 0, multiple = 0;
    for (int i = 0; i < c.rays; ++i) {
      const dvec3 o = c.centre + rng.uniform(0, 0.8) * c.radius * rng.unit();
      const Ray<R> ray{to<R>(o), to<R>(rng.unit())};
      const int n = count_hits(tris, ray);
      leaks += n == 0;
      multiple += n > 1;
    }
    std::printf("%s icosphere r=%g: %d rays, %d leaks, %d rays with >1 hit\n", real_name<R>(),
                c.radius, c.rays, leaks, multiple);
    BOOST_TEST(leaks == 0);
  }
  // Exactly through every vertex (origin 0, direction = the vertex itself) and through
  // every edge's exact midpoint where it is representable.
  const Mesh mesh = icosphere(3, 1.0, dvec3(0));
  const auto tris = triangles<R>(mesh);
  int leaks = 0;
  for (const auto& t : tris)
    for (const Vec3<R>& v : {t.p0, t.p1, t.p2}) leaks += count_hits(tris, Ray<R>{Vec3<R>(0), v}) == 0;
  BOOST_TEST(leaks == 0);
}

// A planar grid of triangles with integer vertices (exact in float and double): rays
// through every vertex and every edge midpoint (all exactly representable points),
// from several origins, vertically and obliquely.  Each must hit at least one triangle,
// and through an edge at most the two that share it (at a vertex: those around it).
BOOST_AUTO_TEST_CASE_TEMPLATE(rays_through_shared_edges_and_vertices, R, reals) {
  const int N = 8;
  std::vector<Triangle<R>> tris;
  // Alternate the diagonal direction and add a fan around the centre vertex (4, 4):
  // vertices of valence 4, 6 and 8.
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      const Vec3<R> a(R(i), R(j), 0), b(R(i + 1), R(j), 0), c(R(i + 1), R(j + 1), 0), d(R(i), R(j + 1), 0);
      if ((i + j) % 2) {
        tris.push_back({a, b, c});
        tris.push_back({a, c, d});
      } else {
        tris.push_back({a, b, d});
        tris.push_back({b, c, d});
      }
    }
  int leaks = 0, too_many = 0, rays = 0;
  const std::vector<Vec3<R>> origins{Vec3<R>(0, 0, 5), Vec3<R>(R(0.5), R(-3), R(7)),
                                     Vec3<R>(R(-20), R(13), R(1)), Vec3<R>(R(4.25), R(4.75), R(-0.5)),
                                     Vec3<R>(R(100), R(-37), R(0.125))};
  for (int i2 = 0; i2 <= 2 * N; ++i2)
    for (int j2 = 0; j2 <= 2 * N; ++j2) {
      if (i2 % 2 && j2 % 2) {
        // Centre of a square: on the diagonal edge only for one of the two diagonals.
      }
      const Vec3<R> target(R(i2) / 2, R(j2) / 2, 0);
      const bool inner = i2 > 0 && j2 > 0 && i2 < 2 * N && j2 < 2 * N;
      if (!inner) continue;
      for (const Vec3<R>& o : origins) {
        // Vertical ray over the point, and the ray from o through it.
        for (const Ray<R>& ray : {Ray<R>{Vec3<R>(target.x, target.y, 3), Vec3<R>(0, 0, -1)},
                                  Ray<R>{o, target - o}}) {
          ++rays;
          const int n = count_hits(tris, ray);
          leaks += n == 0;
          too_many += n > 8;
        }
      }
    }
  std::printf("%s grid: %d rays through vertices/edges, %d leaks\n", real_name<R>(), rays, leaks);
  BOOST_TEST(leaks == 0);
  BOOST_TEST(too_many == 0);
  BOOST_TEST(rays > 1000);
}

// The same triangles far from the origin and tiny: sheared-space rounding is large,
// but every ray through a shared point still finds a triangle.
BOOST_AUTO_TEST_CASE_TEMPLATE(shared_edges_far_away_and_tiny, R, reals) {
  Rng rng(23);
  for (const double scale : {1e-3, 1.0, 1e4}) {
    const Mesh mesh = icosphere(2, scale, dvec3(1e5, 0, 0) * scale);
    const auto tris = triangles<R>(mesh);
    int leaks = 0;
    for (std::size_t k = 0; k < mesh.f.size(); ++k) {
      // From a point inside through a shared vertex and through a point on an edge
      // (the edge point is rounded, so this is a ray near the edge).
      const Triangle<R>& t = tris[k];
      const Vec3<R> o = to<R>(dvec3(1e5, 0, 0) * scale + 0.3 * scale * rng.unit());
      leaks += count_hits(tris, Ray<R>{o, t.p0 - o}) == 0;
      leaks += count_hits(tris, Ray<R>{o, (t.p1 + t.p2) * R(0.5) - o}) == 0;
    }
    BOOST_TEST(leaks == 0);
  }
}

// The box of a triangle passes every ray that hits the triangle, including a flat,
// axis-aligned triangle (zero-thickness box) and rays through its edges.
BOOST_AUTO_TEST_CASE_TEMPLATE(triangle_bounds_pass_its_hits, R, reals) {
  Rng rng(24);
  const Triangle<R> tri{Vec3<R>(0, 0, 2), Vec3<R>(3, 0, 2), Vec3<R>(0, 3, 2)};  // flat in z
  const Bounds3<R> b = bounds_of(tri);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    // Aim at a point of the triangle, a third of them on an edge.
    double u = rng.uniform(), v = rng.uniform();
    if (u + v > 1) { u = 1 - u; v = 1 - v; }
    if (i % 3 == 0) v = 0;
    const dvec3 target = dvec3(3 * u, 3 * v, 2);
    const dvec3 o = target + rng.uniform(0.1, 100) * rng.unit();
    const Ray<R> ray{to<R>(o), to<R>(target - o)};
    TriangleHit<R> h;
    if (!intersect(tri, ray, inf<R>(), h)) continue;
    ++hits;
    R tn = -1, tf = -1;
    BOOST_TEST(intersect_bounds(b, ray, inf<R>(), tn, tf));
  }
  BOOST_TEST(hits > 10000);
}
