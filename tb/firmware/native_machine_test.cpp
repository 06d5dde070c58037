#define BOOST_TEST_MODULE firmware_native
#include <functional>

#include <boost/test/unit_test.hpp>

#include "common/source_dir.h"
#include "firmware/deploy.h"
#include "render/native_renderer.h"
#include "scene/nff_reader.h"

using namespace transray;

namespace {

struct Reference {
  scene::Scene scene;
  render::RenderSettings settings;
  render::RenderResult native{render::Film(render::FilmLayout{}), {}};
};

Reference reference(const std::string& path, int res, render::Precision prec = render::Precision::single_,
                    int spp = 1) {
  Reference r;
  r.scene = scene::read_nff_file(path);
  r.settings.scene_path = path;
  r.settings.width = r.settings.height = res;
  r.settings.resolution_given = true;
  r.settings.precision = prec;
  r.settings.spp = spp;
  r.settings.spp_given = spp != 1;
  render::resolve(r.settings, r.scene);
  r.native = render::render_native(r.scene, r.settings);
  return r;
}

struct LbuSeen {
  std::uint64_t pairings = 0, transfers = 0, taken = 0, given = 0;
};

template <class R>
LbuSeen check_machine(const Reference& ref, fw::Strategy strategy, int rows, int cols, int routers,
                      accel::RegionMode mode = accel::RegionMode::uniform, bool lbu = false,
                      int buffers_per_class = 4, bool switched = false,
                      const std::function<void(fw::MachineParams&)>& adjust = {}) {
  fw::SetupOptions so;
  so.regions.mode = mode;
  const fw::SceneSetup<R> setup = fw::make_setup<R>(ref.scene, ref.settings, strategy, rows, cols, so);
  fw::MachineParams p;
  p.rows = rows;
  p.cols = cols;
  p.routers = routers;
  p.chunk_slots = 7;  // odd, so chunks straddle rows
  p.native_lbu = lbu;
  p.buffers_per_class = buffers_per_class;
  p.attach.rays_by_switch = switched;  // network = switched: no ray network (ray_switch.h)
  if (adjust) adjust(p);
  const fw::NativeRunOutput out = fw::run_native(setup, p);
  BOOST_TEST_MESSAGE("logical frame " << out.result.high_ticks << " us");
  BOOST_TEST(!out.result.timed_out);
  BOOST_TEST(out.run.master.finished);
  // Exactness: every slot's fixed-point sum, hence every pixel, equals the native one.
  const auto& a = out.film.slots();
  const auto& b = ref.native.film.slots();
  BOOST_REQUIRE_EQUAL(a.size(), b.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < a.size(); ++i) wrong += !(a[i] == b[i]);
  BOOST_TEST(wrong == 0u);
  BOOST_TEST((out.film.resolve_rgb8() == ref.native.film.resolve_rgb8()));
  render::RayStats t = fw::total_rays(out.run);
  t.intersection_tests = t.sphere_tests + t.triangle_tests + t.cone_tests;
  const render::RayStats& n = ref.native.report.stats;
  BOOST_TEST(t.eye == n.eye);
  BOOST_TEST(t.eye_hits == n.eye_hits);
  BOOST_TEST(t.shadow == n.shadow);
  BOOST_TEST(t.shadow_blocked == n.shadow_blocked);
  BOOST_TEST(t.reflected == n.reflected);
  BOOST_TEST(t.reflected_hits == n.reflected_hits);
  BOOST_TEST(t.refracted == n.refracted);
  BOOST_TEST(t.refracted_hits == n.refracted_hits);
  BOOST_TEST(t.intersection_tests == n.intersection_tests);
  BOOST_TEST(t.cells_visited == n.cells_visited);
  BOOST_TEST(t.contributions == n.contributions);
  std::uint64_t spawned = 0, terminated = 0, finished = 0, forwarded = 0, frames = 0;
  for (const auto& w : out.run.workers) {
    spawned += w.spawned;
    terminated += w.terminated;
    finished += w.finished_slots;
    forwarded += w.forwarded;
    frames += w.frames_received;
  }
  // The distributed runs really distribute: rays cross between workers.
  if (strategy == fw::Strategy::distributed && rows * cols > 1) {
    BOOST_TEST(forwarded > 0u);
    BOOST_TEST(frames > 0u);
  }
  BOOST_TEST(spawned == n.total_rays());
  BOOST_TEST(spawned == terminated);
  BOOST_TEST(finished == setup.layout.slot_count());
  LbuSeen l{out.run.master.lbu_pairings, out.run.master.lbu_transfers, 0, 0};
  for (const auto& w : out.run.workers) {
    l.taken += w.lbu.rays_taken + w.lbu.eyes_taken;
    l.given += w.lbu.rays_given + w.lbu.eyes_given;
  }
  BOOST_TEST(l.given == l.taken);
  if (!lbu) BOOST_TEST(l.pairings == 0u);
  return l;
}

std::string shipped(const char* name) { return tb::scenes_dir() + "/" + name; }
std::string spd(const char* name) { return tb::spd_dir() + "/" + name; }

}  // namespace

BOOST_AUTO_TEST_CASE(distributed_1x1_2x2_4x4_match_native) {
  const Reference ref = reference(shipped("flake1.nff"), 24);
  check_machine<float>(ref, fw::Strategy::distributed, 1, 1, 2);
  check_machine<float>(ref, fw::Strategy::distributed, 2, 2, 2);
  check_machine<float>(ref, fw::Strategy::distributed, 4, 4, 2);
}

BOOST_AUTO_TEST_CASE(distributed_8x8_matches_native) {
  const Reference ref = reference(spd("balls-s1.nff"), 16);
  check_machine<float>(ref, fw::Strategy::distributed, 8, 8, 2);
}

// network = switched on the native runtime (logical time): the same firmware, rays
// crossing between workers over the crossbar, the native image and counts, for each
// request policy, one way and both ways.
BOOST_AUTO_TEST_CASE(switched_network_matches_native) {
  const Reference ref = reference(shipped("glass.nff"), 16);
  for (auto request : {fw::SwitchedRequest::oldest, fw::SwitchedRequest::fullest})
    for (bool both_ways : {false, true})
      for (auto [rows, cols] : {std::pair{1, 2}, std::pair{2, 2}, std::pair{3, 3}})
        BOOST_TEST_CONTEXT(fw::to_string(request) << (both_ways ? " both ways " : " one way ") << rows << "x" << cols) {
          check_machine<float>(ref, fw::Strategy::distributed, rows, cols, 0, accel::RegionMode::uniform, false, 4,
                               true, [&](fw::MachineParams& p) {
                                 p.switched_request = request;
                                 p.switched_both_ways = both_ways;
                               });
        }
}

BOOST_AUTO_TEST_CASE(routers_one_and_none_on_small_tori) {
  const Reference ref = reference(shipped("flake1.nff"), 16);
  check_machine<float>(ref, fw::Strategy::distributed, 2, 2, 1);
  check_machine<float>(ref, fw::Strategy::distributed, 2, 2, 0);
  check_machine<float>(ref, fw::Strategy::distributed, 1, 4, 0);
  check_machine<float>(ref, fw::Strategy::distributed, 3, 1, 1);
}

// Credits ride in frame headers and a credit frame waits for half a class's buffers
// (protocol.h): with one, two and three buffers per class the torus still drains.
BOOST_AUTO_TEST_CASE(few_buffers_per_class_still_finish) {
  const Reference ref = reference(spd("balls-s1.nff"), 20);
  for (int b : {1, 2, 3})
    BOOST_TEST_CONTEXT("buffers_per_class " << b) {
      check_machine<float>(ref, fw::Strategy::distributed, 4, 4, 2, accel::RegionMode::uniform, false, b);
      check_machine<float>(ref, fw::Strategy::distributed, 3, 3, 2, accel::RegionMode::uniform, false, b);
      check_machine<float>(ref, fw::Strategy::distributed, 2, 2, 1, accel::RegionMode::uniform, false, b);
    }
}

BOOST_AUTO_TEST_CASE(region_boundaries_faces_edges_corners) {
  const Reference ref = reference(shipped("boundary.nff"), 24);
  check_machine<float>(ref, fw::Strategy::distributed, 2, 2, 2);
  check_machine<float>(ref, fw::Strategy::distributed, 3, 3, 2);
  const Reference refd = reference(shipped("boundary.nff"), 24, render::Precision::double_);
  check_machine<double>(refd, fw::Strategy::distributed, 4, 4, 2);
}

BOOST_AUTO_TEST_CASE(adaptive_regions_replicated) {
  const Reference ref = reference(spd("balls-s2.nff"), 20);
  check_machine<float>(ref, fw::Strategy::distributed, 4, 4, 2, accel::RegionMode::adaptive);
}

BOOST_AUTO_TEST_CASE(glass_reflection_refraction_supersampled) {
  const Reference ref = reference(shipped("glass.nff"), 16, render::Precision::single_, 3);
  check_machine<float>(ref, fw::Strategy::distributed, 2, 3, 2);
  check_machine<float>(ref, fw::Strategy::farm, 2, 3, 2);
}

BOOST_AUTO_TEST_CASE(farm_matches_native) {
  const Reference ref = reference(shipped("flake1.nff"), 24);
  check_machine<float>(ref, fw::Strategy::farm, 1, 1, 2);
  check_machine<float>(ref, fw::Strategy::farm, 2, 2, 2);
  check_machine<float>(ref, fw::Strategy::farm, 4, 4, 2);
}

// The LBU on the native runtime (runtime-level crossbar, deploy.h): native time is logical
// (computation takes none), so the whole frame is done at time 0, before any worker sees
// its command: the master pairs on the first loads, the crossbar connects and
// disconnects, the transfers run and find nothing left to move; the image stays exact.
BOOST_AUTO_TEST_CASE(lbu_on_native_runtime) {
  const Reference ref = reference(spd("balls-s1.nff"), 16);
  const LbuSeen a = check_machine<float>(ref, fw::Strategy::distributed, 2, 2, 2, accel::RegionMode::uniform, true);
  const LbuSeen b = check_machine<float>(ref, fw::Strategy::distributed, 4, 4, 2, accel::RegionMode::uniform, true);
  const LbuSeen c = check_machine<float>(ref, fw::Strategy::distributed, 8, 8, 2, accel::RegionMode::uniform, true);
  BOOST_TEST_MESSAGE("native LBU: pairings " << a.pairings << "/" << b.pairings << "/" << c.pairings << ", items moved "
                                             << a.taken << "/" << b.taken << "/" << c.taken);
  BOOST_TEST(a.pairings + b.pairings + c.pairings > 0u);
  BOOST_TEST(a.transfers + b.transfers + c.transfers > 0u);
}
