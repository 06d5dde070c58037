#define BOOST_TEST_MODULE render_shading
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <vector>

#include "render/camera.h"
#include "render/database.h"
#include "render/eye_rays.h"
#include "render/kernel.h"
#include "render_test_util.h"

using namespace transray;
using render::Precision;

namespace {
// Eye at the origin looking down -z, a unit sphere at (0, 0, -5); the light at the eye.
std::string sphere_scene(const std::string& material, const std::string& background = "0 0 0",
                         const std::string& lights = "l 0 0 0\n") {
  return "b " + background + "\nv\nfrom 0 0 0\nat 0 0 -1\nup 0 1 0\nangle 30\nhither 0.01\nresolution 33 33\n" +
         lights + "f " + material + "\ns 0 0 -5 1\n";
}

struct Analytic {
  bool hit;
  rt::dvec3 p, n, d;
};
Analytic sphere_hit(const render::CameraFrame& f, int x, int y) {
  const rt::dvec3 d = f.direction(x, y), c(0, 0, -5);
  const double b = glm::dot(d, c), disc = b * b - (glm::dot(c, c) - 1);
  if (disc < 0) return {false, {}, {}, d};
  const double t = b - std::sqrt(disc);
  const rt::dvec3 p = t * d;
  return {true, p, p - c, d};
}

const double I1 = 0.5;  // sqrt(L)/(2L) for one light

void check_each_precision(const std::string& nff, double tol,
                          const std::function<rt::dvec3(const Analytic&)>& expect) {
  for (Precision prec : {Precision::single_, Precision::double_}) {
    auto r = tb::render_text(nff, tb::small_settings(33, 33, prec));
    const render::CameraFrame f = render::CameraFrame::from_scene(scene::read_nff_string(nff, "t").camera, 33, 33);
    int hits = 0;
    for (int y = 0; y < 33; y += 2)
      for (int x = 0; x < 33; x += 2) {
        const Analytic a = sphere_hit(f, x, y);
        // Skip silhouette pixels where float and double may disagree on hit or miss.
        if (a.hit && std::fabs(glm::dot(glm::normalize(a.n), a.d)) < 0.05) continue;
        const rt::dvec3 e = expect(a);
        hits += a.hit;
        for (int c = 0; c < 3; ++c) BOOST_TEST(tb::pixel(r, x, y, c) == e[c], boost::test_tools::tolerance(tol));
      }
    BOOST_TEST(hits > 20);
  }
}
}  // namespace

BOOST_AUTO_TEST_CASE(diffuse_matches_lambert) {
  // colour (1, 0.5, 0.25), Kd 0.8: Kd * colour * N.L * I.
  check_each_precision(sphere_scene("1 0.5 0.25 0.8 0 0 0 1"), 2e-5, [](const Analytic& a) {
    if (!a.hit) return rt::dvec3(0);
    const rt::dvec3 n = glm::normalize(a.n), l = glm::normalize(-a.p);
    return rt::dvec3(1, 0.5, 0.25) * (0.8 * std::max(0.0, glm::dot(n, l)) * I1);
  });
}

BOOST_AUTO_TEST_CASE(phong_highlight_uses_the_mirror_direction) {
  // Kd 0.5, Ks 0.4, Shine 20: diffuse + Ks (R.L)^Shine I, R the mirrored view direction.
  // The mirror ray itself sees the black background.
  check_each_precision(sphere_scene("1 1 1 0.5 0.4 20 0 1"), 5e-5, [](const Analytic& a) {
    if (!a.hit) return rt::dvec3(0);
    const rt::dvec3 n = glm::normalize(a.n), l = glm::normalize(-a.p);
    const rt::dvec3 r = a.d - 2 * glm::dot(a.d, n) * n;
    const double v = (0.5 * std::max(0.0, glm::dot(n, l)) + 0.4 * std::pow(std::max(0.0, glm::dot(r, l)), 20)) * I1;
    return rt::dvec3(v);
  });
}

BOOST_AUTO_TEST_CASE(mirror_reflects_the_background) {
  // Kd 0, Ks 0.8, no highlight: the sphere shows 0.8 * background; the rest background.
  check_each_precision(sphere_scene("1 1 1 0 0.8 0 0 1", "0.2 0.4 0.6"), 1e-6, [](const Analytic& a) {
    return a.hit ? rt::dvec3(0.16, 0.32, 0.48) : rt::dvec3(0.2, 0.4, 0.6);
  });
}

BOOST_AUTO_TEST_CASE(mirror_sees_a_lit_object) {
  // Eye looks at a mirror square at z = -5 tilted 45 degrees about y, which shows a
  // diffuse sphere on the +x side.  Without the mirror that sphere is off-screen.
  const std::string nff =
      "b 0 0 0\nv\nfrom 0 0 0\nat 0 0 -1\nup 0 1 0\nangle 20\nhither 0.01\nresolution 17 17\n"
      "l 3 0 -2\n"
      "f 1 1 1 0 1 0 0 1\np 4\n-2 -2 -3\n2 -2 -7\n2 2 -7\n-2 2 -3\n"
      "f 1 1 1 1 0 0 0 1\ns 6 0 -5 1\n";
  auto r = tb::render_text(nff, tb::small_settings(17, 17));
  // The centre ray hits the mirror at (0,0,-5) and reflects to +x, onto the sphere's lit
  // side (the light is between mirror and sphere): bright, through the mirror only.
  // Lambert at (5, 0, -5), N = -x, light (3, 0, -2): N.L = 2 / sqrt(13), mirror Ks = 1.
  // (1e-3: the mirror ray starts a fixed offset off the mirror, near the origin.)
  BOOST_TEST(tb::pixel(r, 8, 8, 0) == 0.5 * 2 / std::sqrt(13.0), boost::test_tools::tolerance(1e-3));
  BOOST_TEST(r.report.stats.reflected > 0u);
  BOOST_TEST(r.report.stats.reflected_hits > 0u);
}

BOOST_AUTO_TEST_CASE(glass_slab_transmits_with_t_squared_and_respects_depth) {
  // Two parallel faces (a slab) T 0.9 in front of a grey background; no lights.
  const std::string nff =
      "b 0.5 0.5 0.5\nv\nfrom 0 0 0\nat 0 0 -1\nup 0 1 0\nangle 20\nhither 0.01\nresolution 9 9\n"
      "f 1 1 1 0 0 0 0.9 1.5\np 4\n-9 -9 -3\n9 -9 -3\n9 9 -3\n-9 9 -3\np 4\n-9 -9 -4\n-9 9 -4\n9 9 -4\n9 -9 -4\n";
  for (Precision prec : {Precision::single_, Precision::double_}) {
    auto s = tb::small_settings(9, 9, prec);
    auto r = tb::render_text(nff, s);
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 9; ++x) BOOST_TEST(tb::pixel(r, x, y, 1) == 0.405, boost::test_tools::tolerance(1e-6));
    BOOST_TEST(r.report.stats.refracted == 2u * 81u);
    BOOST_TEST(r.report.stats.refracted_hits == 81u);
    BOOST_TEST(r.report.stats.shadow == 0u);
    BOOST_TEST(r.report.stats.reflected == 0u);
    // Depth 2: the eye ray (depth 1) refracts once; the back face is at the limit.
    s.depth = 2;
    s.depth_given = true;
    auto r2 = tb::render_text(nff, s);
    BOOST_TEST(tb::pixel(r2, 4, 4, 1) == 0.0);
    BOOST_TEST(r2.report.stats.refracted == 81u);
  }
}

namespace {
template <class R>
struct RecordingSink {
  static constexpr bool all_local = true;
  std::vector<render::RayMessage<R>> spawned;
  std::vector<std::pair<std::uint32_t, rt::Vec3<R>>> contributions;
  bool local(std::int32_t) { return true; }
  void forward(const render::RayMessage<R>&) {}
  void spawn(const render::RayMessage<R>& m) { spawned.push_back(m); }
  void contribute(std::uint32_t slot, const rt::Vec3<R>& c) { contributions.push_back({slot, c}); }
};
using AllFx = render::Effects<true, true, true, true>;

template <class R>
render::RayMessage<R> message(rt::dvec3 o, rt::dvec3 d, render::RayKind kind, int depth) {
  render::RayMessage<R> m{};
  m.origin = rt::Vec3<R>(o);
  m.direction = rt::Vec3<R>(glm::normalize(d));
  m.weight = rt::Vec3<R>(1);
  m.t_max = std::numeric_limits<R>::infinity();
  m.slot = 0;
  m.kind = kind;
  m.depth = static_cast<std::uint8_t>(depth);
  return m;
}

// Launches m, processes it, returns what it spawned (children of the hit).
template <class R>
RecordingSink<R> run_one(const render::Database<R>& db, render::RayMessage<R> m, render::RayStats& st) {
  RecordingSink<R> sink;
  accel::Mailbox mb(db.prim_count);
  render::KernelParams kp;
  render::launch<R, AllFx>(db, kp, m, sink, st);
  BOOST_REQUIRE(sink.spawned.size() == 1u);
  auto first = sink.spawned[0];
  sink.spawned.clear();
  render::process<R, AllFx>(db, kp, first, mb, sink, st);
  return sink;
}

// Glass sphere (ior 1.5, radius 1) at the world origin, eye at z = 10: rendering space is
// world - (0, 0, 10).
const char* glass_sphere =
    "b 0 0 0\nv\nfrom 0 0 10\nat 0 0 0\nup 0 1 0\nangle 30\nhither 0.01\nresolution 8 8\n"
    "f 1 1 1 0 0 0 0.9 1.5\ns 0 0 0 1\n";

template <class R>
void snell_case() {
  const auto db = render::preprocess<R>(scene::read_nff_string(glass_sphere, "glass"));
  const rt::dvec3 eye(0, 0, 10);
  // Enter at 30 degrees incidence: from outside, aim at the surface point n = (sin, 0, cos).
  const double th = M_PI / 6;
  const rt::dvec3 n(std::sin(th), 0, std::cos(th));
  const rt::dvec3 d(0, 0, -1);
  const rt::dvec3 o = n - 3.0 * d - eye;  // 3 units before the hit point, rendering space
  render::RayStats st;
  auto sink = run_one<R>(db, message<R>(o, d, render::RayKind::eye, 1), st);
  BOOST_REQUIRE(sink.spawned.size() == 1u);
  const auto& c = sink.spawned[0];
  BOOST_TEST((c.kind == render::RayKind::refracted));
  BOOST_TEST(c.depth == 2);
  BOOST_TEST(c.weight.x == R(0.9));
  const rt::dvec3 t = glm::normalize(rt::dvec3(c.direction));
  const double sin_t = glm::length(glm::cross(t, n));
  BOOST_TEST(sin_t * 1.5 == std::sin(th), boost::test_tools::tolerance(1e-5));
  BOOST_TEST(glm::dot(t, n) < 0);  // into the sphere
  BOOST_TEST(st.total_internal_reflections == 0u);
}

template <class R>
void tir_case() {
  const auto db = render::preprocess<R>(scene::read_nff_string(glass_sphere, "glass"));
  const rt::dvec3 eye(0, 0, 10);
  // Inside the sphere at (0.9, 0, 0) going +y: hits at (0.9, 0.436, 0) with incidence
  // acos(0.436) = 64 degrees > the critical 41.8 degrees.
  render::RayStats st;
  auto sink = run_one<R>(db, message<R>(rt::dvec3(0.9, 0, 0) - eye, {0, 1, 0}, render::RayKind::refracted, 2), st);
  BOOST_TEST(st.total_internal_reflections == 1u);
  BOOST_TEST(st.refracted_hits == 1u);
  BOOST_REQUIRE(sink.spawned.size() == 1u);
  const auto& c = sink.spawned[0];
  BOOST_TEST((c.kind == render::RayKind::refracted));  // SPD: TIR still spawns a ray
  const rt::dvec3 n = glm::normalize(rt::dvec3(0.9, std::sqrt(1 - 0.81), 0));
  const rt::dvec3 d(0, 1, 0);
  const rt::dvec3 mirror = d - 2 * glm::dot(d, n) * n;
  const rt::dvec3 got = rt::dvec3(c.direction);
  for (int i = 0; i < 3; ++i) BOOST_TEST(got[i] == mirror[i], boost::test_tools::tolerance(1e-5));
  // And it starts inside the sphere.
  BOOST_TEST(glm::length(rt::dvec3(c.origin) + eye) < 1.0);
}
}  // namespace

BOOST_AUTO_TEST_CASE(refraction_obeys_snell_float) { snell_case<float>(); }
BOOST_AUTO_TEST_CASE(refraction_obeys_snell_double) { snell_case<double>(); }
BOOST_AUTO_TEST_CASE(total_internal_reflection_float) { tir_case<float>(); }
BOOST_AUTO_TEST_CASE(total_internal_reflection_double) { tir_case<double>(); }

BOOST_AUTO_TEST_CASE(shadow_ray_blocked_by_an_occluder) {
  // Floor at y = -1 lit from above; a sphere between the light and part of the floor.
  const std::string nff =
      "b 0 0 0\nv\nfrom 0 4 0\nat 0 -1 -6\nup 0 1 0\nangle 40\nhither 0.01\nresolution 32 32\n"
      "l 0 10 -6\n"
      "f 1 1 1 1 0 0 0 1\np 4\n-5 -1 -1\n5 -1 -1\n5 -1 -11\n-5 -1 -11\n"
      "f 1 1 1 1 0 0 0 1\ns 0 1 -6 0.8\n";
  auto r = tb::render_text(nff, tb::small_settings(32, 32));
  BOOST_TEST(r.report.stats.shadow_blocked > 0u);
  BOOST_TEST(r.report.stats.shadow_blocked < r.report.stats.shadow);
  // The floor point straight below the sphere is in shadow; render it through the
  // camera: find the pixel whose ray hits (0, -1, -6) - it is on the optical axis.
  BOOST_TEST(tb::pixel(r, 15, 15, 0) + tb::pixel(r, 16, 16, 0) < 1e-9);
  // A floor point far from the shadow is lit.
  BOOST_TEST(tb::pixel(r, 2, 30, 0) > 0.05);
}

BOOST_AUTO_TEST_CASE(no_shadow_ray_when_the_surface_faces_away_from_the_light) {
  // Light behind the sphere (seen from the eye): front hits face away from it.
  auto r = tb::render_text(sphere_scene("1 1 1 1 0 0 0 1", "0 0 0", "l 0 0 -20\n"), tb::small_settings(33, 33));
  BOOST_TEST(r.report.stats.eye_hits > 0u);
  BOOST_TEST(r.report.stats.shadow == 0u);
}

BOOST_AUTO_TEST_CASE(spd_glass_also_spawns_a_reflection_ray) {
  // The SPD procedure reflects at every T > 0 hit too (the published gears counts need it);
  // with Ks = 0 that ray weighs nothing, so the image is unchanged.
  const std::string nff =
      "b 0.5 0.5 0.5\nv\nfrom 0 0 0\nat 0 0 -1\nup 0 1 0\nangle 20\nhither 0.01\nresolution 9 9\n"
      "f 1 1 1 0 0 0 0.9 1.5\np 4\n-9 -9 -3\n9 -9 -3\n9 9 -3\n-9 9 -3\n";
  auto s = tb::small_settings(8, 8);
  auto plain = tb::render_text(nff, s);
  BOOST_TEST(plain.report.stats.reflected == 0u);
  BOOST_TEST(!plain.report.effects.reflection);
  s.spd = true;
  auto spd = tb::render_text(nff, s);
  BOOST_TEST(spd.report.effects.reflection);
  BOOST_TEST(spd.report.stats.refracted == 81u);  // 9 x 9 corner rays
  BOOST_TEST(spd.report.stats.reflected == 81u);
  BOOST_TEST(tb::pixel(spd, 3, 3, 0) == 0.45, boost::test_tools::tolerance(1e-6));
}
