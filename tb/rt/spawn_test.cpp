#define BOOST_TEST_MODULE rt_spawn
#include <boost/test/unit_test.hpp>

#include <array>
#include <cstdio>
#include <vector>

#include "rt/intersect.h"
#include "rt/spawn.h"
#include "test_util.h"

// Self-intersection: rays spawned from hit points (reflected, shadow, transmitted)
// must never hit their own surface at t ~ 0, for scenes at scale 1e-3, 1 and 1e4 and
// for the unit scene moved 1e5 from the origin, in float and double.  Every spawned
// origin is finite and on the side of the surface the ray leaves on.

using namespace transray::rt;
using namespace transray::rt::test;

namespace {

template <class R>
constexpr R inf() { return std::numeric_limits<R>::infinity(); }

// The shapes of one test scene; index = shape kind.
template <class R>
struct Scene {
  Sphere<R> sphere;
  std::vector<Triangle<R>> mesh;  // closed convex octahedron-derived polyhedron
  std::array<Triangle<R>, 2> floor;  // tilted quad
  Cone<R> cone;
};

template <class R>
Scene<R> make_scene(double s, const dvec3& T) {
  Scene<R> sc;
  sc.sphere = {to<R>(T + s * dvec3(0.2, -0.1, 0.3)), R(0.8 * s)};
  // A convex polyhedron: the 8 faces of an octahedron, each split into 4 (shared
  // vertices rounded once).
  const dvec3 mc = T + s * dvec3(-2.1, 0.4, 0.1);
  std::vector<dvec3> v = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  std::vector<Vec3<R>> vr;
  auto vert = [&](const dvec3& p) { return to<R>(mc + 0.9 * s * p); };
  for (const auto& f : faces) {
    const dvec3 a = v[f[0]], b = v[f[1]], c = v[f[2]];
    const dvec3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, ca = (c + a) * 0.5;  // exact in binary
    const Vec3<R> A = vert(a), B = vert(b), C = vert(c), AB = vert(ab), BC = vert(bc), CA = vert(ca);
    sc.mesh.push_back({A, AB, CA});
    sc.mesh.push_back({AB, B, BC});
    sc.mesh.push_back({CA, BC, C});
    sc.mesh.push_back({AB, BC, CA});
  }
  const dvec3 f0 = T + s * dvec3(-4, -1.5, -4), f1 = T + s * dvec3(4, -1.1, -4),
              f2 = T + s * dvec3(4, -1.3, 4), f3 = T + s * dvec3(-4, -1.7, 4);
  sc.floor = {Triangle<R>{to<R>(f0), to<R>(f2), to<R>(f1)}, Triangle<R>{to<R>(f0), to<R>(f3), to<R>(f2)}};
  const dvec3 ax = glm::normalize(dvec3(0.3, 1, -0.2));
  sc.cone = {to<R>(T + s * dvec3(2.0, -0.8, -0.5)), to<R>(ax), R(1.6 * s), R(0.6 * s), R(0.25 * s)};
  return sc;
}

// Nearest hit of a ray on shape `kind` (0 sphere, 1 mesh, 2 floor, 3 cone); t < 0 if none.
template <class R>
R hit_shape(const Scene<R>& sc, int kind, const Ray<R>& ray, R t_max, int* tri_index = nullptr,
            TriangleHit<R>* th = nullptr) {
  R best = -1;
  if (kind == 0) {
    R t;
    if (intersect(sc.sphere, ray, t_max, t)) best = t;
  } else if (kind == 3) {
    R t;
    if (intersect(sc.cone, ray, t_max, t)) best = t;
  } else {
    const PreparedRay<R> pr = prepare_ray(ray);
    const Triangle<R>* tris = kind == 1 ? sc.mesh.data() : sc.floor.data();
    const std::size_t n = kind == 1 ? sc.mesh.size() : sc.floor.size();
    for (std::size_t i = 0; i < n; ++i) {
      TriangleHit<R> h;
      if (intersect(tris[i], pr, best > 0 ? best : t_max, h)) {
        best = h.t;
        if (tri_index) *tri_index = static_cast<int>(i);
        if (th) *th = h;
      }
    }
  }
  return best;
}

template <class R>
Vec3<R> reflect(const Vec3<R>& d, const Vec3<R>& n) {
  return d - (R(2) * dot3(d, n) / dot3(n, n)) * n;
}

struct Tally {
  long primary = 0, spawned = 0, self_hits = 0, overshoot = 0, unoffset_self_hits = 0, bad_side = 0;
  long by_kind[4][3] = {};  // self-hits by shape and ray (reflected, shadow, transmitted)
};

template <class R>
void run_scale(double s, const dvec3& T, Tally& tally) {
  const Scene<R> sc = make_scene<R>(s, T);
  const double extent = glm::length(T) + 10 * s;
  const SpawnScale<R> spawn = spawn_scale_for_extent(R(extent));
  Rng rng(51);
  for (int kind = 0; kind < 4; ++kind) {
    const dvec3 centre = kind == 0 ? dvec3(sc.sphere.centre)
                       : kind == 1 ? T + s * dvec3(-2.1, 0.4, 0.1)
                       : kind == 2 ? T + s * dvec3(0, -1.4, 0)
                                   : T + s * dvec3(2.0, -0.8, -0.5) + 0.8 * s * dvec3(sc.cone.axis);
    for (int i = 0; i < 4000; ++i) {
      // Camera rays from random points around the scene, aimed near the shape.
      const dvec3 cam = T + s * dvec3(0, 3, 9) + 2 * s * rng.unit();
      const dvec3 aim = centre + 0.7 * s * rng.unit();
      const Ray<R> eye{to<R>(cam), to<R>(aim - cam)};
      int ti = -1;
      TriangleHit<R> th{};
      const R t = hit_shape(sc, kind, eye, inf<R>(), &ti, &th);
      if (!(t > 0)) continue;
      ++tally.primary;
      // Hit point and geometric normal the way a renderer computes them.
      Vec3<R> p, n;
      if (kind == 0) {
        p = sphere_hit_point(sc.sphere, eye, t);
        n = sphere_normal(sc.sphere, p);
      } else if (kind == 3) {
        p = eye.origin + t * eye.direction;
        n = cone_normal(sc.cone, p);
      } else {
        const Triangle<R>& tri = kind == 1 ? sc.mesh[ti] : sc.floor[ti];
        p = triangle_hit_point(tri, th);
        n = triangle_normal(tri);
      }
      BOOST_REQUIRE(finite3(p));
      BOOST_REQUIRE(finite3(n));
      const bool front = dot3(n, eye.direction) < R(0);
      if (!front) n = -n;  // facing the incoming ray (the cone may be seen from inside)
      const bool convex_outside = front || kind == 2;
      // Spawned rays: reflected and shadow rays on the incoming side, transmitted
      // rays on the other (closed shapes only: sphere and mesh).
      struct Spawned { Ray<R> ray; R t_max; bool leaves; };
      std::vector<Spawned> rays;
      const Vec3<R> o_out = offset_ray_origin(p, n, spawn);
      const Vec3<R> light = to<R>(dvec3(p) + 10 * s * glm::normalize(dvec3(n) + 0.99 * rng.unit()));
      rays.push_back({Ray<R>{o_out, reflect(eye.direction, n)}, inf<R>(), true});
      if (dot3(light - p, n) > R(0)) rays.push_back({Ray<R>{o_out, light - o_out}, R(1), true});
      if ((kind == 0 || kind == 1) && front) {
        dvec3 w = rng.unit();
        if (glm::dot(w, dvec3(n)) > -0.2 * glm::length(dvec3(n))) w = glm::reflect(w, glm::normalize(dvec3(n)));
        if (glm::dot(w, dvec3(n)) < -0.2 * glm::length(dvec3(n)))
          rays.push_back({Ray<R>{offset_ray_origin(p, -n, spawn), to<R>(w)}, inf<R>(), false});
      }
      for (std::size_t k = 0; k < rays.size(); ++k) {
        const Spawned& sp = rays[k];
        const int what = !sp.leaves ? 2 : sp.t_max == R(1) ? 1 : 0;
        ++tally.spawned;
        BOOST_REQUIRE(finite3(sp.ray.origin));
        // The origin is strictly on the side it leaves on.
        const ld side = dot_ld(to_ld(sp.ray.origin) - to_ld(p), to_ld(n));
        if (sp.leaves ? !(side > 0) : !(side < 0)) ++tally.bad_side;
        int ti2 = -1;
        const R th2 = hit_shape(sc, kind, sp.ray, sp.t_max, &ti2);
        const R dist = th2 * std::sqrt(dot3(sp.ray.direction, sp.ray.direction));
        bool self = false;
        if (sp.leaves && convex_outside) {
          self = th2 > 0;  // leaving a convex shape (or the plane): any hit is a self-hit
        } else if (sp.leaves) {
          self = th2 > 0 && dist < R(1e-3 * s);  // seen from inside the cone: near-zero hits
        } else if (kind == 1) {
          // Entering the closed mesh: the ray must hit another triangle (a plane is never
          // hit twice by a ray leaving it); no hit at all means the origin overshot.
          if (!(th2 > 0)) ++tally.overshoot;
          else self = ti2 == ti;
        } else {
          // Entering the sphere at cos >= 0.2: the far side is >= 0.32 s away.
          if (!(th2 > 0)) ++tally.overshoot;
          else self = dist < R(0.05 * s);
        }
        if (self) {
          ++tally.self_hits;
          ++tally.by_kind[kind][what];
        }
        // The same ray from the unoffset hit point, to show the case is real.
        Ray<R> raw = sp.ray;
        raw.origin = p;
        if (sp.t_max == R(1)) raw.direction = light - p;
        const R tr = hit_shape(sc, kind, raw, sp.t_max);
        if (sp.leaves && convex_outside && tr > 0) ++tally.unoffset_self_hits;
      }
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(no_self_intersection_at_any_scale, R, reals) {
  long unoffset = 0;
  struct Case { double s; dvec3 T; };
  for (const Case& c : {Case{1e-3, dvec3(0)}, Case{1.0, dvec3(0)}, Case{1e4, dvec3(0)},
                        Case{1.0, dvec3(1e5, -1e5, 1e5)}, Case{1e-3, dvec3(1.0, 0.5, -2.0)}}) {
    Tally tally;
    run_scale<R>(c.s, c.T, tally);
    std::printf("%s scale %g at |T| %g: %ld primary hits, %ld spawned rays, %ld self-hits, "
                "%ld overshoots, %ld wrong-side origins (%ld self-hits without the offset)\n",
                real_name<R>(), c.s, glm::length(c.T), tally.primary, tally.spawned,
                tally.self_hits, tally.overshoot, tally.bad_side, tally.unoffset_self_hits);
    for (int k = 0; k < 4; ++k)
      for (int w = 0; w < 3; ++w)
        if (tally.by_kind[k][w]) std::printf("  shape %d ray %d: %ld self-hits\n", k, w, tally.by_kind[k][w]);
    BOOST_TEST(tally.primary > 8000);
    BOOST_TEST(tally.self_hits == 0);
    BOOST_TEST(tally.bad_side == 0);
    // Overshoot (a transmitted ray's origin moved through the far side or, near a
    // mesh edge, out through the neighbouring face) is ruled out only while the offset,
    // at most 256 ULPs of the largest coordinate per axis, is well below the object
    // (here: under 1% of its size).  Float at 1e5 from the origin is beyond that: the
    // renderer keeps coordinates small (camera-relative rendering space).
    const double ulp = std::ldexp(double(std::numeric_limits<R>::epsilon()),
                                  std::ilogb(glm::length(c.T) + 3 * c.s));
    if (256 * ulp * std::sqrt(3.0) < 0.01 * c.s) BOOST_TEST(tally.overshoot == 0);
    unoffset += tally.unoffset_self_hits;
  }
  BOOST_TEST(unoffset > 0);  // without the offset these rays do hit their own surface
}

// The default constants (scene of size ~1) on the unit scene.
BOOST_AUTO_TEST_CASE_TEMPLATE(default_constants_on_the_unit_scene, R, reals) {
  const Sphere<R> s{Vec3<R>(R(0.2), R(-0.1), R(0.3)), R(0.8)};
  Rng rng(52);
  int self = 0, hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const dvec3 cam = dvec3(0, 3, 9) + 2.0 * rng.unit();
    const Ray<R> eye{to<R>(cam), to<R>(dvec3(s.centre) + 0.7 * rng.unit() - cam)};
    R t;
    if (!intersect(s, eye, inf<R>(), t)) continue;
    ++hits;
    const Vec3<R> p = sphere_hit_point(s, eye, t);
    const Vec3<R> n = sphere_normal(s, p);
    R t2;
    self += intersect(s, Ray<R>{offset_ray_origin(p, n), reflect(eye.direction, n)}, inf<R>(), t2);
  }
  BOOST_TEST(hits > 10000);
  BOOST_TEST(self == 0);
}

// Offsets: the integer path moves by int_scale ULPs per unit normal component, the
// fixed path by `fixed`, and SpawnScale for extent 1 is exactly the default.
BOOST_AUTO_TEST_CASE_TEMPLATE(offset_constants, R, reals) {
  const SpawnScale<R> d = default_spawn_scale<R>(), e1 = spawn_scale_for_extent(R(1));
  BOOST_TEST(d.origin == e1.origin);
  BOOST_TEST(d.fixed == e1.fixed);
  BOOST_TEST(d.origin == R(1) / 32);
  BOOST_TEST(d.fixed == (sizeof(R) == 4 ? R(1) / 65536 : std::ldexp(R(1), -45)));
  const SpawnScale<R> e = spawn_scale_for_extent(R(3000));  // rounded up to 4096
  BOOST_TEST(e.fixed == d.fixed * 4096);
  // Along +x at x = 1: exactly 256 ULPs of 1.
  const Vec3<R> p(1, R(0.5), R(-2));
  const Vec3<R> q = offset_ray_origin(p, Vec3<R>(3, 0, 0));
  BOOST_TEST(q.x == R(1) + 256 * std::numeric_limits<R>::epsilon());
  BOOST_TEST(q.y == p.y);
  BOOST_TEST(q.z == p.z);
  // Towards zero along -x for negative coordinates moves away from zero.
  BOOST_TEST(offset_ray_origin(Vec3<R>(-1, 0, 0), Vec3<R>(-1, 0, 0)).x < R(-1));
  BOOST_TEST(offset_ray_origin(Vec3<R>(-1, 0, 0), Vec3<R>(1, 0, 0)).x > R(-1));
  // Near zero: the fixed offset.
  const Vec3<R> z = offset_ray_origin(Vec3<R>(0), Vec3<R>(0, 0, 1));
  BOOST_TEST(z.z == d.fixed);
  BOOST_TEST(finite3(offset_ray_origin(Vec3<R>(R(1e30), 0, R(-1e-30)), Vec3<R>(1, 1, 1))));
  // The unit-normal variant agrees with the normalising one for an exactly unit normal.
  const Vec3<R> u(R(0.6), R(0), R(-0.8));
  const Vec3<R> a = offset_ray_origin(p, u, d), b = offset_ray_origin_unit(p, u, d);
  BOOST_TEST((a.x == b.x && a.y == b.y && a.z == b.z));
}
