#define BOOST_TEST_MODULE numerics_handover
#include <boost/test/unit_test.hpp>

// Issue 5 item 5 (d) and (e): a ray on a region face is handed over exactly once.  The
// renderer's kernel runs with a sink that is NOT all-local: every sub-region of the grid
// is its own "processor", and a ray whose next cell lies in another sub-region is
// forwarded (render::process returns, the message carries its DDA state) and resumed
// there, as on the distributed machine.  Against the single-region run of the same rays
// (one processor holding everything, counting the sub-region changes it walks through):
//   - every ray is forwarded exactly as many times as the single run changes
//     sub-region, and never enters the same sub-region twice (a straight ray crosses a
//     box once: a second entry would be a hand-over ping-pong on a face);
//   - the image (fixed-point film) and every ray counter are identical, except
//     `processed` / `prepared`, which grow by exactly the number of forwards;
//   - no NaN or Inf in any ray or contribution.
// Rays: whole images (boundary.nff: faces, spheres and a cylinder on cell planes;
// flake3.nff), and rays lying exactly on sub-region faces (one coordinate equal to a
// face plane, that direction component 0), along sub-region edges (two coordinates on
// planes) and through sub-region corners, from both sides.
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "numerics_util.h"

using namespace transray;
using namespace transray::tb::numerics;
using render::Precision;

namespace {

template <class R>
constexpr Precision precision_of_type() {
  return sizeof(R) == sizeof(float) ? Precision::single_ : Precision::double_;
}

// One processor per sub-region.
template <class R>
struct Machine {
  const render::Database<R>& db;
  render::KernelParams params;
  std::vector<accel::Mailbox> mailboxes;
  std::deque<render::RayMessage<R>> queue;
  render::Film film;
  render::RayStats stats;
  Anomalies anomalies;
  std::uint64_t forwards = 0;
  std::uint64_t reentries = 0;  // a ray forwarded into a sub-region it had already left
  bool sloppy = false;          // test of the test: a processor also takes the next sub-region
  // Per ray tree (slot) and ray identity: sub-regions entered.  A ray is identified by
  // its slot, kind, depth and origin bits (unique enough for the rays of these tests).
  std::map<std::tuple<std::uint32_t, int, int, R, R, R, R, R, R>, std::set<std::int32_t>> visited;

  struct Sink {
    static constexpr bool all_local = false;
    Machine* m;
    std::int32_t here;
    bool local(std::int32_t s) const { return s == here || (m->sloppy && s == here + 1); }
    void forward(const render::RayMessage<R>& msg) {
      ++m->forwards;
      check_ray(msg, m->anomalies);
      m->queue.push_back(msg);
    }
    void spawn(const render::RayMessage<R>& msg) {
      check_ray(msg, m->anomalies);
      m->queue.push_back(msg);
    }
    void contribute(std::uint32_t slot, const rt::Vec3<R>& c) {
      check_contribution(c, m->anomalies);
      m->film.add(slot, static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z));
    }
  };

  Machine(const render::Database<R>& d, const render::FilmLayout& layout, int depth)
      : db(d), mailboxes(static_cast<std::size_t>(d.grid.cells.subregion_count()), accel::Mailbox(d.prim_count)),
        film(layout) {
    params.max_depth = depth;
  }

  void run(render::RayMessage<R> m) {
    Sink master{this, -1};
    render::launch<R, AllEffects>(db, params, m, master, stats);
    while (!queue.empty()) {
      render::RayMessage<R> q = queue.front();
      queue.pop_front();
      const std::int32_t s = db.grid.cells.subregion_of(q.dda.cell);
      auto key = std::make_tuple(q.slot, static_cast<int>(q.kind), static_cast<int>(q.depth), q.origin.x,
                                 q.origin.y, q.origin.z, q.direction.x, q.direction.y, q.direction.z);
      if (!visited[key].insert(s).second) ++reentries;
      Sink sink{this, s};
      render::process<R, AllEffects>(db, params, q, mailboxes[static_cast<std::size_t>(s)], sink, stats);
    }
  }
};

// One processor holding every sub-region; counts the sub-region changes it walks.
template <class R>
struct Single {
  const render::Database<R>& db;
  render::KernelParams params;
  accel::Mailbox mailbox;
  std::vector<render::RayMessage<R>> stack;
  render::Film film;
  render::RayStats stats;
  std::uint64_t changes = 0;

  struct Sink {
    static constexpr bool all_local = false;
    Single* m;
    bool local(std::int32_t) const {
      ++m->changes;
      return true;
    }
    void forward(const render::RayMessage<R>&) { BOOST_FAIL("single region forwarded a ray"); }
    void spawn(const render::RayMessage<R>& msg) { m->stack.push_back(msg); }
    void contribute(std::uint32_t slot, const rt::Vec3<R>& c) {
      m->film.add(slot, static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z));
    }
  };

  Single(const render::Database<R>& d, const render::FilmLayout& layout, int depth)
      : db(d), mailbox(d.prim_count), film(layout) {
    params.max_depth = depth;
  }
  void run(render::RayMessage<R> m) {
    Sink sink{this};
    render::launch<R, AllEffects>(db, params, m, sink, stats);
    while (!stack.empty()) {
      render::RayMessage<R> q = stack.back();
      stack.pop_back();
      render::process<R, AllEffects>(db, params, q, mailbox, sink, stats);
    }
  }
};

template <class R>
void expect_same_except_forwarding(const Single<R>& a, const Machine<R>& b, const std::string& what) {
  BOOST_TEST_INFO(what);
  render::RayStats x = a.stats, y = b.stats;
  render::finalise(x);
  render::finalise(y);
  BOOST_TEST(y.processed == x.processed + b.forwards);
  BOOST_TEST(y.prepared == x.prepared + b.forwards);
  BOOST_TEST(b.forwards == a.changes);
  BOOST_TEST(b.reentries == 0u);
  BOOST_TEST(same_film(a.film, b.film));
  BOOST_TEST(b.anomalies.total() == 0u);
  // Everything else equal: clear the two expected differences and compare all counters
  // (ops follow processed/prepared, so they are recomputed from the cleared counters).
  y.processed = x.processed;
  y.prepared = x.prepared;
  render::finalise(x);
  render::finalise(y);
  BOOST_TEST((x == y));
}

template <class R>
void check_image(const std::string& file, int w, int h) {
  const scene::Scene sc = load_scene(file);
  render::RenderSettings st = small_settings(w, h, precision_of_type<R>());
  render::resolve(st, sc);
  const render::Database<R> db = render::preprocess<R>(sc);
  BOOST_REQUIRE(db.grid.cells.subregion_count() > 8);
  const render::CameraFrame cam = render::CameraFrame::from_scene(sc.camera, w, h);
  const render::FilmLayout layout = render::film_layout(st);
  Single<R> one(db, layout, st.depth);
  Machine<R> many(db, layout, st.depth);
  for (std::uint32_t slot = 0; slot < layout.slot_count(); ++slot) {
    one.run(render::eye_ray<R>(cam, layout, slot, 0, 0));
    many.run(render::eye_ray<R>(cam, layout, slot, 0, 0));
  }
  std::printf("%-14s %-6s %d sub-regions: %llu rays, %llu hand-overs, %llu re-entries\n", file.c_str(),
              sizeof(R) == 4 ? "float" : "double", db.grid.cells.subregion_count(),
              static_cast<unsigned long long>(many.stats.total_rays()),
              static_cast<unsigned long long>(many.forwards), static_cast<unsigned long long>(many.reentries));
  BOOST_TEST(many.forwards > 1000u);
  expect_same_except_forwarding(one, many, file);
  // And the native renderer's own image.
  BOOST_TEST(same_film(many.film, render_library(sc, st).film));
}

template <class R>
render::RayMessage<R> ray_message(const rt::Vec3<R>& o, const rt::Vec3<R>& d, std::uint32_t slot) {
  render::RayMessage<R> m{};
  m.origin = o;
  m.direction = d;
  m.weight = rt::Vec3<R>(R(1), R(1), R(1));
  m.t_max = std::numeric_limits<R>::infinity();
  m.slot = slot;
  m.kind = render::RayKind::eye;
  m.depth = 1;
  return m;
}

template <class R>
void check_face_rays(const std::string& file) {
  const scene::Scene sc = load_scene(file);
  const render::Database<R> db = render::preprocess<R>(sc);
  const accel::Grid<R>& g = db.grid;
  const auto& cells = g.cells;
  BOOST_REQUIRE(cells.subregion_count() > 8);
  // Interior sub-region face planes per axis.
  std::array<std::vector<R>, 3> faces;
  for (int a = 0; a < 3; ++a)
    for (int k = 1; k < cells.sub[a]; ++k) faces[a].push_back(g.planes[a][k * cells.block[a]]);
  std::mt19937_64 rng(99);
  auto uni = [&](R lo, R hi) { return lo + (hi - lo) * static_cast<R>(std::uniform_real_distribution<double>(0, 1)(rng)); };
  auto pick = [&](const std::vector<R>& v) { return v[rng() % v.size()]; };
  const int n_slots = 3000;
  render::FilmLayout layout{n_slots, 1, 1, false};
  Single<R> one(db, layout, 3);
  Machine<R> many(db, layout, 3);
  std::uint32_t slot = 0;
  std::uint64_t on_face = 0, on_edge = 0, corner = 0;
  for (int i = 0; i < n_slots; ++i, ++slot) {
    rt::Vec3<R> o, d;
    for (int a = 0; a < 3; ++a) o[a] = uni(g.box.lo[a], g.box.hi[a]);
    const int kind = i % 3;
    const int a = static_cast<int>(rng() % 3), b = (a + 1 + static_cast<int>(rng() % 2)) % 3;
    for (int c = 0; c < 3; ++c) d[c] = uni(R(-1), R(1));
    if (kind == 0 && !faces[a].empty()) {  // in a face plane: x_a on the plane, d_a = 0
      o[a] = pick(faces[a]);
      d[a] = R(0);
      ++on_face;
    } else if (kind == 1 && !faces[a].empty() && !faces[b].empty()) {  // along an edge
      o[a] = pick(faces[a]);
      o[b] = pick(faces[b]);
      d[a] = d[b] = R(0);
      ++on_edge;
    } else {  // through a corner where three (or fewer) sub-region faces meet
      rt::Vec3<R> p;
      for (int c = 0; c < 3; ++c) p[c] = faces[c].empty() ? uni(g.box.lo[c], g.box.hi[c]) : pick(faces[c]);
      const R t = uni(R(0.5), R(2));
      o = p - t * d;
      ++corner;
    }
    if (!(rt::dot3(d, d) > R(0))) continue;
    d = d * (R(1) / std::sqrt(rt::dot3(d, d)));
    // Both ways along the same line: the other side of every face it touches.
    one.run(ray_message(o, d, slot));
    many.run(ray_message(o, d, slot));
    one.run(ray_message(o, -d, slot));
    many.run(ray_message(o, -d, slot));
  }
  std::printf("%-14s %-6s face rays: %llu in a face, %llu along an edge, %llu through a corner (x2 directions): "
              "%llu hand-overs, %llu re-entries, %llu hits\n",
              file.c_str(), sizeof(R) == 4 ? "float" : "double", static_cast<unsigned long long>(on_face),
              static_cast<unsigned long long>(on_edge), static_cast<unsigned long long>(corner),
              static_cast<unsigned long long>(many.forwards), static_cast<unsigned long long>(many.reentries),
              static_cast<unsigned long long>(many.stats.eye_hits));
  BOOST_TEST(on_face > 500u);
  BOOST_TEST(on_edge > 500u);
  BOOST_TEST(many.stats.eye_hits > 100u);
  expect_same_except_forwarding(one, many, file + " face rays");
}

}  // namespace

BOOST_AUTO_TEST_CASE(images_are_identical_with_one_processor_per_subregion_float) {
  check_image<float>("boundary.nff", 48, 48);
  check_image<float>("flake3.nff", 32, 32);
}
BOOST_AUTO_TEST_CASE(images_are_identical_with_one_processor_per_subregion_double) {
  check_image<double>("boundary.nff", 48, 48);
  check_image<double>("flake3.nff", 32, 32);
}
BOOST_AUTO_TEST_CASE(rays_on_subregion_faces_are_handed_over_once_float) { check_face_rays<float>("boundary.nff"); }
BOOST_AUTO_TEST_CASE(rays_on_subregion_faces_are_handed_over_once_double) { check_face_rays<double>("boundary.nff"); }

// The hand-over check can fail: a machine that misses a hand-over (a processor that
// walks on into the next sub-region as if it held it) is caught by the counts.
BOOST_AUTO_TEST_CASE(handover_count_detects_a_missed_handover) {
  const scene::Scene sc = load_scene("boundary.nff");
  const render::Database<double> db = render::preprocess<double>(sc);
  const render::CameraFrame cam = render::CameraFrame::from_scene(sc.camera, 16, 16);
  render::FilmLayout layout{16, 16, 1, false};
  Single<double> one(db, layout, 3);
  Machine<double> many(db, layout, 3);
  many.sloppy = true;
  for (std::uint32_t slot = 0; slot < layout.slot_count(); ++slot) {
    one.run(render::eye_ray<double>(cam, layout, slot, 0, 0));
    many.run(render::eye_ray<double>(cam, layout, slot, 0, 0));
  }
  BOOST_TEST(many.forwards < one.changes);
}
