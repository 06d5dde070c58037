#define BOOST_TEST_MODULE rt_spd_mesh
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <map>

#include "common/source_dir.h"
#include "rt/intersect.h"
#include "rt/triangulate.h"
#include "scene/nff_reader.h"
#include "test_util.h"

// Watertightness on the SPD meshes themselves, with vertices as the NFF files give them
// (rounded to R once per distinct position, as the renderer's database does):
//   tetra: every polygon quadruple is a closed tetrahedron; rays from its centroid, in
//     random directions and exactly through its vertices and near its edges, must hit it.
//   teapot: every edge shared by two patch triangles that lie on opposite sides of it
//     as seen from a viewpoint; rays from there through points of the edge must hit one.

using namespace transray;
using namespace transray::rt;
using namespace transray::rt::test;

namespace {

template <class R>
constexpr R inf() { return std::numeric_limits<R>::infinity(); }

// Rounds each distinct double position once.
template <class R>
struct VertexPool {
  std::map<std::tuple<double, double, double>, Vec3<R>> map;
  Vec3<R> operator()(const dvec3& p) {
    const auto key = std::make_tuple(p.x, p.y, p.z);
    auto it = map.find(key);
    if (it == map.end()) it = map.emplace(key, to<R>(p)).first;
    return it->second;
  }
};

template <class R>
int hits(const std::vector<Triangle<R>>& tris, const Ray<R>& ray) {
  const PreparedRay<R> pr = prepare_ray(ray);
  int n = 0;
  for (const auto& t : tris) {
    TriangleHit<R> h;
    n += intersect(t, pr, inf<R>(), h);
  }
  return n;
}

// Triangles of one polygon, through the triangulator (as the renderer does).
template <class R>
void add_polygon(const scene::Polygon& poly, VertexPool<R>& pool, std::vector<Triangle<R>>& out) {
  for (const auto& t : triangulate_polygon(poly.vertices))
    out.push_back({pool(poly.vertices[t[0]]), pool(poly.vertices[t[1]]), pool(poly.vertices[t[2]])});
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(tetra_tetrahedra_are_closed, R, reals) {
  const scene::Scene sc = scene::read_nff_file(tb::spd_dir() + "/tetra.nff");
  BOOST_REQUIRE(sc.polygons.size() % 4 == 0);
  BOOST_REQUIRE(sc.polygons.size() >= 1024u);
  VertexPool<R> pool;
  Rng rng(71);
  long rays = 0, leaks = 0;
  for (std::size_t g = 0; g < sc.polygons.size(); g += 4) {
    std::vector<Triangle<R>> tris;
    dvec3 centroid(0);
    std::vector<dvec3> corners;
    for (std::size_t k = 0; k < 4; ++k) {
      add_polygon(sc.polygons[g + k], pool, tris);
      for (const dvec3& v : sc.polygons[g + k].vertices) {
        bool seen = false;
        for (const dvec3& c : corners) seen = seen || c == v;
        if (!seen) corners.push_back(v);
      }
    }
    BOOST_REQUIRE(corners.size() == 4u);
    BOOST_REQUIRE(tris.size() == 4u);
    for (const dvec3& c : corners) centroid += c / 4.0;
    const Vec3<R> o = to<R>(centroid);
    std::vector<Vec3<R>> dirs;
    for (const dvec3& c : corners) dirs.push_back(pool(c) - o);  // exactly at the vertex
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        dirs.push_back(to<R>((corners[i] + corners[j]) * 0.5) - o);  // on (or by) the edge
    for (int i = 0; i < 20; ++i) dirs.push_back(to<R>(rng.unit()));
    for (const Vec3<R>& d : dirs) {
      ++rays;
      leaks += hits(tris, Ray<R>{o, d}) == 0;
    }
  }
  std::printf("%s tetra: %zu tetrahedra, %ld rays from inside, %ld leaks\n", real_name<R>(),
              sc.polygons.size() / 4, rays, leaks);
  BOOST_TEST(leaks == 0);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(teapot_shared_edges, R, reals) {
  const scene::Scene sc = scene::read_nff_file(tb::spd_dir() + "/teapot.nff");
  VertexPool<R> pool;
  std::vector<Triangle<R>> tris;
  std::vector<std::array<dvec3, 3>> dtris;
  for (const auto& poly : sc.polygons) {
    for (const auto& t : triangulate_polygon(poly.vertices)) {
      tris.push_back({pool(poly.vertices[t[0]]), pool(poly.vertices[t[1]]), pool(poly.vertices[t[2]])});
      dtris.push_back({poly.vertices[t[0]], poly.vertices[t[1]], poly.vertices[t[2]]});
    }
  }
  // Edges by exact endpoint positions -> the triangles using them.
  using Key = std::pair<std::tuple<double, double, double>, std::tuple<double, double, double>>;
  std::map<Key, std::vector<std::size_t>> edges;
  auto key = [](const dvec3& a, const dvec3& b) {
    auto ta = std::make_tuple(a.x, a.y, a.z), tb2 = std::make_tuple(b.x, b.y, b.z);
    return ta < tb2 ? Key{ta, tb2} : Key{tb2, ta};
  };
  for (std::size_t i = 0; i < dtris.size(); ++i)
    for (int k = 0; k < 3; ++k) edges[key(dtris[i][k], dtris[i][(k + 1) % 3])].push_back(i);
  Rng rng(72);
  long tested = 0, leaks = 0;
  for (const auto& [k, users] : edges) {
    if (users.size() != 2) continue;
    const dvec3 a(std::get<0>(k.first), std::get<1>(k.first), std::get<2>(k.first));
    const dvec3 b(std::get<0>(k.second), std::get<1>(k.second), std::get<2>(k.second));
    auto third = [&](std::size_t t) {
      for (const dvec3& v : dtris[t]) if (v != a && v != b) return v;
      return dtris[t][0];
    };
    const dvec3 c1 = third(users[0]), c2 = third(users[1]);
    const dvec3 mid = (a + b) * 0.5;
    const double len = glm::length(b - a);
    for (int view = 0; view < 2; ++view) {
      const dvec3 O = mid + 2.0 * len * rng.unit();
      // Both triangles on opposite sides of the edge as seen from O (not a silhouette).
      const double s1 = glm::dot(glm::cross(a - O, b - O), c1 - O), s2 = glm::dot(glm::cross(a - O, b - O), c2 - O);
      if (!(s1 * s2 < 0) || std::fabs(s1) < 1e-3 * len * len * len || std::fabs(s2) < 1e-3 * len * len * len) continue;
      const std::vector<Triangle<R>> pair{tris[users[0]], tris[users[1]]};
      for (const double f : {0.25, 0.5, 0.75}) {
        const Vec3<R> o = to<R>(O);
        const Vec3<R> p = to<R>(a + f * (b - a));
        ++tested;
        leaks += hits(pair, Ray<R>{o, p - o}) == 0;
      }
    }
  }
  std::printf("%s teapot: %zu triangles, %ld rays through shared edges, %ld leaks\n",
              real_name<R>(), tris.size(), tested, leaks);
  BOOST_TEST(tested > 5000);
  BOOST_TEST(leaks == 0);
}
