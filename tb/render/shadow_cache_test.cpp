#define BOOST_TEST_MODULE render_shadow_cache
// The shadow cache (render/shadow_cache.h): a shadow ray's answer never depends on what
// the cache holds, only the work does.  Checked ray by ray with caches primed at random
// (blocking, missing, global and empty entries), and on whole renders: the same image
// and ray counts with it on and off, for 1 and 2 threads, in float and double.
#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <random>
#include <vector>

#include "render/database.h"
#include "render/kernel.h"
#include "render/kernel_ops.h"
#include "render/shadow_cache.h"
#include "render_test_util.h"
#include "scene/random_scene.h"

using namespace transray;

BOOST_AUTO_TEST_CASE(a_cache_remembers_one_blocker_per_light) {
  render::ShadowCache c(3);
  for (std::uint16_t l = 0; l < 3; ++l) BOOST_TEST(c.blocker(l) == render::ShadowCache::empty);
  c.remember(1, 42);
  c.remember(2, 7);
  c.remember(2, 9);  // the last one wins
  BOOST_TEST(c.blocker(0) == render::ShadowCache::empty);
  BOOST_TEST(c.blocker(1) == 42u);
  BOOST_TEST(c.blocker(2) == 9u);
  c.remember(3, 5);  // no such light: nothing kept
  BOOST_TEST(c.blocker(3) == render::ShadowCache::empty);
  c.clear();
  BOOST_TEST(c.blocker(1) == render::ShadowCache::empty);
  BOOST_TEST(c.blocker(2) == render::ShadowCache::empty);
}

namespace {

using Fx = render::Effects<true, true, true, true>;

// A processor as the kernel sees it: it holds every sub-region (only < 0) or just one;
// what it forwards is kept.  With `shadow_cache` set the kernel uses it (kernel.h's sink
// concept).
template <class R>
struct Sink {
  static constexpr bool all_local = false;
  std::int32_t only = -1;
  std::vector<render::RayMessage<R>> spawned, forwarded;
  int contributions = 0;
  bool local(std::int32_t s) { return only < 0 || s == only; }
  void forward(const render::RayMessage<R>& m) { forwarded.push_back(m); }
  void spawn(const render::RayMessage<R>& m) { spawned.push_back(m); }
  void contribute(std::uint32_t, const rt::Vec3<R>&) { ++contributions; }
};
template <class R>
struct CachedSink : Sink<R> {
  render::ShadowCache* shadow_cache = nullptr;
};

// Launches a shadow ray on processor a and walks it: a holds only the sub-region the ray
// starts in, b (if given) every other one, so a ray that leaves a's sub-region goes on
// on b, as between two workers.  Without b, a holds everything.  Returns whether the ray
// reached its light; `walks` counts the process() calls.
template <class R, class S>
bool trace_shadow(const render::Database<R>& db, const render::KernelParams& kp, render::RayMessage<R> m, S& a,
                  S* b, render::RayStats& st, int& walks) {
  accel::Mailbox mb(db.prim_count);
  a.only = -1;
  render::launch<R, Fx>(db, kp, m, a, st);
  for (render::RayMessage<R>& n : a.spawned) {
    if (b) a.only = db.grid.cells.subregion_of(n.dda.cell);
    ++walks;
    render::process<R, Fx>(db, kp, n, mb, a, st);
  }
  a.spawned.clear();
  if (!b) BOOST_TEST(a.forwarded.empty());  // a holds everything: nothing leaves
  int lit = a.contributions;
  if (b) {
    for (render::RayMessage<R>& n : a.forwarded) {
      ++walks;
      render::process<R, Fx>(db, kp, n, mb, *b, st);
    }
    BOOST_TEST(b->forwarded.empty());
    lit += b->contributions;
    b->contributions = 0;
  }
  a.forwarded.clear();
  a.contributions = 0;
  return lit > 0;
}

// Returns false (nothing checked) for a scene without lights.
template <class R>
bool per_ray_case(std::uint64_t seed, double scale) {
  scene::RandomSceneOptions o;
  o.seed = seed;
  o.primitives = 60;
  o.scale = scale;
  const scene::Scene sc = scene::random_scene(o);
  const render::Database<R> db = render::preprocess<R>(sc);
  if (db.lights.empty()) return false;
  std::mt19937_64 rng(seed * 7919);
  std::uniform_real_distribution<double> u(0, 1);
  const auto& box = db.grid.box;
  // Two processors with a cache each, looking as `on` and as `origin` in turn by scene.
  render::ShadowCache cache(db.lights.size()), cache_b(db.lights.size());
  render::KernelParams kp;
  kp.shadow_cache = seed % 2 ? render::ShadowCacheUse::on : render::ShadowCacheUse::origin;
  int lit = 0, blocked = 0, cache_blocked = 0, walks = 0, cached_walks = 0, plain_walks = 0, crossed = 0;
  render::RayStats plain_stats, cached_stats;
  for (int i = 0; i < 4000; ++i) {
    // An origin anywhere in (and a little beyond) the grid box, towards a light.
    rt::Vec3<R> p;
    for (int a = 0; a < 3; ++a) {
      const double lo = static_cast<double>(box.lo[a]), hi = static_cast<double>(box.hi[a]);
      p[a] = static_cast<R>(lo + (hi - lo) * (1.2 * u(rng) - 0.1));
    }
    const std::uint16_t light = static_cast<std::uint16_t>(rng() % db.lights.size());
    render::RayMessage<R> m{};
    m.origin = p;
    m.direction = db.lights[light].position - p;
    m.weight = rt::Vec3<R>(1);
    m.t_max = R(1);
    m.slot = 0;
    m.kind = render::RayKind::shadow;
    m.depth = 1;
    m.light = light;
    // Prime the entry: empty, any primitive (a global, one far away, a blocker), or what
    // the cache learnt from the rays before.
    for (render::ShadowCache* c : {&cache, &cache_b}) {
      const auto pick = rng() % 4;
      if (pick == 0) c->clear();
      else if (pick == 1) c->remember(light, static_cast<std::uint32_t>(rng() % db.prim_count));
    }
    Sink<R> plain;
    CachedSink<R> cached, cached_b;
    cached.shadow_cache = &cache;
    cached_b.shadow_cache = &cache_b;
    const render::RayStats before = cached_stats;
    const bool a = trace_shadow<R, Sink<R>>(db, render::KernelParams{}, m, plain, nullptr, plain_stats, plain_walks);
    const int walks_before = walks;
    const bool b = trace_shadow(db, kp, m, cached, &cached_b, cached_stats, walks);
    BOOST_TEST(a == b, "ray " << i << " (seed " << seed << ")");
    crossed += walks - walks_before > 1;
    cached_walks += walks - walks_before > 0;
    lit += a;
    blocked += !a;
    cache_blocked += cached_stats.shadow_cache_hits - before.shadow_cache_hits;
  }
  BOOST_TEST(plain_stats.shadow_blocked == cached_stats.shadow_blocked);
  BOOST_TEST(plain_stats.shadow_cache_lookups == 0u);
  // `on` looks at every walk (here on both processors), `origin` once a ray.
  BOOST_TEST(crossed > 50);
  if (kp.shadow_cache == render::ShadowCacheUse::on) BOOST_TEST(cached_stats.shadow_cache_lookups == static_cast<std::uint64_t>(walks));
  else BOOST_TEST(cached_stats.shadow_cache_lookups == static_cast<std::uint64_t>(cached_walks));
  // The case is not vacuous: rays were lit and blocked, and the cache blocked some.
  BOOST_TEST(lit > 100);
  BOOST_TEST(blocked > 100);
  BOOST_TEST(cache_blocked > 10);
  BOOST_TEST(cached_stats.shadow_cache_hits <= cached_stats.shadow_cache_tests);
  BOOST_TEST(cached_stats.shadow_cache_tests <= cached_stats.shadow_cache_lookups);
  BOOST_TEST_MESSAGE("seed " << seed << ": lit " << lit << ", blocked " << blocked << ", by the cache "
                             << cache_blocked << "; tests "
                             << plain_stats.sphere_tests + plain_stats.triangle_tests + plain_stats.cone_tests << " -> "
                             << cached_stats.sphere_tests + cached_stats.triangle_tests + cached_stats.cone_tests);
  return true;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_shadow_rays_answer_does_not_depend_on_the_cache) {
  // Scenes with lights, in float and double, also with tiny and huge coordinates.
  struct Case {
    bool dbl;
    double scale;
    int scenes;
  };
  std::uint64_t seed = 0;
  for (const Case& c : {Case{false, 1, 4}, Case{true, 1, 2}, Case{false, 1e-4, 1}, Case{true, 1e4, 1}}) {
    int done = 0;
    while (done < c.scenes && seed < 200) {
      ++seed;
      done += c.dbl ? per_ray_case<double>(seed, c.scale) : per_ray_case<float>(seed, c.scale);
    }
    BOOST_TEST(done == c.scenes);
  }
}

namespace {
// Many spheres above a floor under two lights: plenty of shadowed points.
const char* shadowy =
    "b 0.1 0.1 0.2\nv\nfrom 0 6 8\nat 0 0 0\nup 0 1 0\nangle 40\nhither 0.01\nresolution 32 32\n"
    "l 4 8 3\nl -5 6 2\nf 0.8 0.6 0.4 0.7 0.3 20 0 1\n"
    "s -1.5 0.5 0 0.5\ns 0 0.6 0.5 0.6\ns 1.5 0.4 -0.5 0.4\ns 0.5 1.6 -1 0.3\ns -0.8 0.3 1.6 0.3\n"
    "f 0.5 0.7 0.5 0.8 0 1 0 1\np 4\n-4 0 -4\n-4 0 4\n4 0 4\n4 0 -4\n";
}  // namespace

BOOST_AUTO_TEST_CASE(a_render_is_the_same_with_the_cache) {
  for (render::Precision prec : {render::Precision::single_, render::Precision::double_}) {
    render::RenderSettings off = tb::small_settings(48, 48, prec);
    render::RenderSettings on = off;
    on.shadow_cache = render::ShadowCacheUse::on;
    const render::RenderResult a = tb::render_text(shadowy, off);
    const render::RenderResult b = tb::render_text(shadowy, on);
    render::RenderSettings origin = on;
    origin.shadow_cache = render::ShadowCacheUse::origin;
    const render::RenderResult o = tb::render_text(shadowy, origin);
    on.threads = 2;
    const render::RenderResult c = tb::render_text(shadowy, on);
    // Natively a ray has one walk: `origin` is `on`, to the last counter.
    BOOST_TEST((o.report.stats == b.report.stats));
    BOOST_TEST((a.film.resolve_rgb8() == b.film.resolve_rgb8()));
    BOOST_TEST((a.film.slots() == b.film.slots()));
    BOOST_TEST((a.film.slots() == c.film.slots()));
    const render::RayStats &x = a.report.stats, &y = b.report.stats;
    BOOST_TEST(x.total_rays() == y.total_rays());
    BOOST_TEST(x.shadow == y.shadow);
    BOOST_TEST(x.shadow_blocked == y.shadow_blocked);
    BOOST_TEST(x.contributions == y.contributions);
    BOOST_TEST(x.shadow_cache_lookups == 0u);
    // One look-up per shadow ray that entered the grid; the cache blocked some of them
    // without a walk, so fewer cells were visited.
    BOOST_TEST(y.shadow_cache_lookups > 0u);
    BOOST_TEST(y.shadow_cache_lookups <= y.shadow);
    BOOST_TEST(y.shadow_cache_hits > 0u);
    BOOST_TEST(y.cells_visited < x.cells_visited);
    // The cache's tests are tests: counted and charged.
    BOOST_TEST(y.intersection_tests == y.sphere_tests + y.triangle_tests + y.cone_tests);
    BOOST_TEST((y.ops == render::kernel_ops(y)));
  }
}
