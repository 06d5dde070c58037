#define BOOST_TEST_MODULE numerics_leak
#include <boost/test/unit_test.hpp>

// Issue 5 item 5 (c): the closed tessellated sphere (scenes/tess-sphere.nff, 2208
// triangles sharing edges exactly) leaks no ray: 1e5 rays from inside, in float and in
// double, through the renderer's own path (render::launch + render::process: global
// primitives, grid DDA, mailbox, watertight triangle kernel, shading and shadow rays).
// A third of the rays aim exactly at mesh vertices, a third at edge midpoints (where
// non-watertight tests slip between triangles), a third are random.  Leak criteria:
//   - every ray hits (stats.eye_hits == stats.eye);
//   - every shadow ray spawned inside towards the outside light is blocked
//     (stats.shadow_blocked == stats.shadow): a shadow ray escaping is a leak too.
// Also at 1e-3 of the size with the eye where it was (4000 radii away, so the rendering-
// space coordinates are ~4 and the mesh is 2^-12 of them: float resolves it coarsely).
#include <cstdio>
#include <random>

#include "numerics_util.h"

using namespace transray;
using namespace transray::tb::numerics;

namespace {

struct Leaks {
  std::uint64_t rays = 0, hits = 0, shadow = 0, shadow_blocked = 0;
  Anomalies anomalies;
};

// Shoots `n` rays from inside the sphere of centre c, radius r (world space), with the
// renderer's kernel over the scene's database (grid included).
template <class R>
Leaks shoot(const scene::Scene& sc, const scene::dvec3& c, double r, int n, std::uint64_t seed) {
  const render::Database<R> db = render::preprocess<R>(sc);
  const auto& res = db.grid.res();
  BOOST_REQUIRE_MESSAGE(res[0] * res[1] * res[2] > 64, "the rays must go through a real grid");
  BOOST_REQUIRE(db.globals.empty());
  std::vector<scene::dvec3> vertices, midpoints;
  for (const scene::Polygon& p : sc.polygons)
    for (std::size_t i = 0; i < p.vertices.size(); ++i) {
      vertices.push_back(p.vertices[i]);
      midpoints.push_back(0.5 * (p.vertices[i] + p.vertices[(i + 1) % p.vertices.size()]));
    }
  // The mesh is inscribed in the sphere: origins must stay inside its inradius (the
  // nearest face plane), not merely inside r.
  double inradius = r;
  for (const scene::Polygon& p : sc.polygons) {
    const scene::dvec3 nrm = glm::normalize(glm::cross(p.vertices[1] - p.vertices[0], p.vertices[2] - p.vertices[0]));
    inradius = std::min(inradius, std::fabs(glm::dot(nrm, p.vertices[0] - c)));
  }
  BOOST_REQUIRE(inradius > 0.9 * r);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto in_ball = [&](double radius) {
    for (;;) {
      const scene::dvec3 v(u(rng), u(rng), u(rng));
      if (glm::dot(v, v) <= 1) return v * radius;
    }
  };
  render::KernelParams params;
  params.max_depth = 1;  // eye rays and their shadow rays only
  accel::Mailbox mb(db.prim_count);
  std::vector<render::RayMessage<R>> stack;
  render::Film film(render::FilmLayout{1, 1, 1, false});
  Leaks out;
  CheckedSink<R> sink{&stack, &film, &out.anomalies};
  render::RayStats st;
  for (int i = 0; i < n; ++i) {
    // Origins: the centre, anywhere inside, and 1e-3 of the inradius below the
    // nearest face planes.
    scene::dvec3 o = c;
    if (i % 5 == 1) o = c + glm::normalize(in_ball(1.0)) * (0.999 * inradius);
    else if (i % 5 != 0) o = c + in_ball(0.999 * inradius);
    scene::dvec3 target;
    switch (i % 3) {
      case 0: target = vertices[rng() % vertices.size()]; break;
      case 1: target = midpoints[rng() % midpoints.size()]; break;
      default: target = o + in_ball(1.0); break;
    }
    scene::dvec3 d = target - o;
    if (!(glm::length(d) > 0)) continue;
    d = glm::normalize(d);
    render::RayMessage<R> m{};
    const scene::dvec3 ors = o - db.world_origin;
    m.origin = rt::Vec3<R>(static_cast<R>(ors.x), static_cast<R>(ors.y), static_cast<R>(ors.z));
    m.direction = rt::Vec3<R>(static_cast<R>(d.x), static_cast<R>(d.y), static_cast<R>(d.z));
    m.weight = rt::Vec3<R>(R(1), R(1), R(1));
    m.t_max = std::numeric_limits<R>::infinity();
    m.slot = 0;
    m.kind = render::RayKind::eye;
    m.depth = 1;
    render::launch<R, AllEffects>(db, params, m, sink, st);
    while (!stack.empty()) {
      render::RayMessage<R> q = stack.back();
      stack.pop_back();
      render::process<R, AllEffects>(db, params, q, mb, sink, st);
    }
  }
  out.rays = st.eye;
  out.hits = st.eye_hits;
  out.shadow = st.shadow;
  out.shadow_blocked = st.shadow_blocked;
  return out;
}

// The unit sphere of the shipped scene, optionally shrunk about its centre with the eye
// and light left where they are.
scene::Scene sphere_scene(double k) {
  scene::Scene s = load_scene("tess-sphere.nff");
  for (auto& p : s.polygons)
    for (auto& v : p.vertices) v *= k;
  return s;
}

template <class R>
void check(double k, const char* what) {
  const scene::Scene s = sphere_scene(k);
  const Leaks l = shoot<R>(s, {0, 0, 0}, k, 100000, 12345);
  std::printf("tess-sphere %-28s %-6s rays %llu, misses %llu, shadow rays %llu, escaped %llu\n", what,
              sizeof(R) == 4 ? "float" : "double", static_cast<unsigned long long>(l.rays),
              static_cast<unsigned long long>(l.rays - l.hits), static_cast<unsigned long long>(l.shadow),
              static_cast<unsigned long long>(l.shadow - l.shadow_blocked));
  BOOST_TEST(l.rays >= 99990u);
  BOOST_TEST(l.hits == l.rays);
  BOOST_TEST(l.shadow > 1000u);
  BOOST_TEST(l.shadow_blocked == l.shadow);
  BOOST_TEST(l.anomalies.total() == 0u);
}

}  // namespace

BOOST_AUTO_TEST_CASE(closed_sphere_leaks_no_ray_float) { check<float>(1.0, "as shipped"); }
BOOST_AUTO_TEST_CASE(closed_sphere_leaks_no_ray_double) { check<double>(1.0, "as shipped"); }
BOOST_AUTO_TEST_CASE(small_far_sphere_leaks_no_ray_float) { check<float>(1e-3, "1e-3 size, eye 4000 radii away"); }
BOOST_AUTO_TEST_CASE(small_far_sphere_leaks_no_ray_double) { check<double>(1e-3, "1e-3 size, eye 4000 radii away"); }

// The leak count can fail: without one triangle the mesh has a hole.
BOOST_AUTO_TEST_CASE(leak_count_detects_a_hole) {
  scene::Scene s = sphere_scene(1.0);
  s.polygons.erase(s.polygons.begin() + 1000);
  const Leaks f = shoot<float>(s, {0, 0, 0}, 1.0, 100000, 7);
  const Leaks d = shoot<double>(s, {0, 0, 0}, 1.0, 100000, 7);
  BOOST_TEST(f.hits < f.rays);
  BOOST_TEST(d.hits < d.rays);
}
