// The LBU's dynamic load balancing on the whole machine (docs/machine.md "Dynamic load
// balancing"): a scene whose work is concentrated in one sub-region (a dense cluster of
// reflective spheres in one corner of a large box), so one worker is overloaded.  With
// the LBU on the master pairs workers through the crossbar and rays really move (with
// their sub-region's database); the image and the ray statistics stay the native ones to
// the last bit and every ray is accounted for.  With the LBU off, or with a threshold
// that never triggers, nothing moves and the image is the same.  One machine per case.
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <string>

#include "common/source_dir.h"
#include "machine_vs_native.h"
#include "platform/config.h"
#include "platform/machine.h"
#include "render/native_renderer.h"
#include "scene/nff_reader.h"

using namespace transray;
using namespace transray::hw::platform;

namespace {

// 150 reflective spheres inside [0.1, 0.9]^3 and two tiny ones at (+-3.9)^3: the grid box
// is [-4, 4]^3, so the cluster lies in very few sub-regions; the eye looks at it.
std::string cluster_nff() {
  std::string s =
      "v\nfrom 0.5 0.5 3\nat 0.5 0.5 0.5\nup 0 1 0\nangle 20\nhither 0.01\nresolution 32 32\n"
      "b 0.1 0.1 0.2\nl 3 4 5\nl -3 2 4\nf 0.9 0.6 0.3 0.6 0.4 20 0 1\n";
  std::uint32_t x = 12345;
  auto rnd = [&] {
    x = x * 1664525u + 1013904223u;
    return static_cast<double>(x >> 8) / 16777216.0;
  };
  char line[128];
  for (int i = 0; i < 150; ++i) {
    const double a = 0.1 + 0.8 * rnd(), b = 0.1 + 0.8 * rnd(), c = 0.1 + 0.8 * rnd(), r = 0.03 + 0.05 * rnd();
    std::snprintf(line, sizeof line, "s %.4f %.4f %.4f %.4f\n", a, b, c, r);
    s += line;
  }
  s += "f 0.3 0.8 0.4 0.8 0.2 10 0 1\ns -3.9 -3.9 -3.9 0.1\ns 3.9 3.9 3.9 0.1\n";
  return s;
}

struct Outcome {
  MachineReport rep;
  std::uint64_t given = 0, taken = 0, blocks = 0, db_sent = 0, db_received = 0, evicted = 0, refused = 0;
  std::uint64_t peak = 0;
  std::uint64_t borrowed_steps = 0;
};

Outcome run_case(int res, std::vector<Override> overrides, render::Precision prec = render::Precision::single_,
                 render::ShadowCacheUse shadow_cache = render::ShadowCacheUse::off) {
  scene::Scene sc = scene::read_nff_string(cluster_nff(), "cluster.nff");
  render::RenderSettings s;
  s.scene_path = "cluster.nff";
  s.width = s.height = res;
  s.resolution_given = true;
  s.precision = prec;
  s.shadow_cache = shadow_cache;
  render::resolve(s, sc);
  const render::RenderResult native = render::render_native(sc, s);
  const Config config = load_machine(tb::source_dir() + "/hw/configs/grid2x2.json", overrides);
  Outcome o{run_machine(config, sc, s, RunOptions{})};
  const MachineReport& rep = o.rep;
  // Exactness: image, frame buffer, statistics and conservation as natively.
  tb::check_machine_equals_native(rep, native);
  for (const auto& w : rep.run.workers) {
    o.given += w.lbu.rays_given + w.lbu.eyes_given;
    o.taken += w.lbu.rays_taken + w.lbu.eyes_taken;
    o.blocks += w.lbu.blocks_received;
    o.db_sent += w.lbu.db_bytes_sent;
    o.db_received += w.lbu.db_bytes_received;
    o.evicted += w.lbu.evictions;
    o.refused += w.lbu.blocks_refused;
    o.peak = std::max(o.peak, w.lbu.cache_bytes_peak);
    o.borrowed_steps += w.lbu.borrowed_steps;
  }
  // Every ray given arrived, every block sent was received.
  BOOST_TEST(o.given == o.taken);
  std::uint64_t each = 0;
  for (auto k : rep.run.master.lbu_pairings_of) each += k;
  BOOST_TEST(each == 2 * rep.run.master.lbu_pairings);  // every pairing has two workers
  BOOST_TEST(o.db_sent == o.db_received);
  BOOST_TEST_MESSAGE("simulated " << rep.simulated_ps * 1e-12 << " s, moved " << o.taken << " rays, "
                                  << o.blocks << " blocks (" << o.db_received << " bytes), pairings "
                                  << rep.run.master.lbu_pairings << ", transfers " << rep.run.master.lbu_transfers << ", evicted " << o.evicted
                                  << ", refused " << o.refused << ", cache peak " << o.peak);
  return o;
}

void expect_balanced(const Outcome& o) {
  BOOST_TEST(o.rep.run.master.lbu_pairings > 0u);
  BOOST_TEST(o.rep.run.master.lbu_transfers > 0u);
  BOOST_TEST(o.taken > 0u);             // rays really moved
  BOOST_TEST(o.blocks > 0u);            // with a copy of their database
  BOOST_TEST(o.db_received > 0u);
  BOOST_TEST(o.borrowed_steps > 0u);    // and were traced on the borrowed sub-regions
  // Connect + disconnect per pairing (a pair still connected at the end has no disconnect).
  BOOST_TEST(o.rep.lbu_switch_commands >= o.rep.run.master.lbu_pairings);
  BOOST_TEST(o.rep.lbu_switch_refused == 0u);
  // The pairing log (the --timeline SVG's marks): one entry a pairing, in time order,
  // each a giver and another worker, within the frame.
  const auto& log = o.rep.run.master.lbu_log;
  BOOST_TEST(log.size() == o.rep.run.master.lbu_pairings);
  const int n = static_cast<int>(o.rep.run.workers.size());
  for (std::size_t i = 0; i < log.size(); ++i) {
    BOOST_TEST((log[i].giver >= 0 && log[i].giver < n && log[i].taker >= 0 && log[i].taker < n));
    BOOST_TEST(log[i].giver != log[i].taker);
    BOOST_TEST(log[i].at_ps <= o.rep.simulated_ps);
    if (i) BOOST_TEST(log[i].at_ps >= log[i - 1].at_ps);
  }
}

void expect_idle(const Outcome& o) {
  BOOST_TEST(o.rep.run.master.lbu_pairings == 0u);
  BOOST_TEST(o.rep.run.master.lbu_transfers == 0u);
  BOOST_TEST(o.taken == 0u);
  BOOST_TEST(o.blocks == 0u);
  BOOST_TEST(o.rep.lbu_switch_commands == 0u);
  BOOST_TEST(o.rep.run.master.lbu_log.empty());
}

}  // namespace

BOOST_AUTO_TEST_CASE(lbu_cluster_2x2) { expect_balanced(run_case(24, {})); }
BOOST_AUTO_TEST_CASE(lbu_cluster_4x4) { expect_balanced(run_case(24, {{"--grid", "4x4"}})); }
// Partners chosen by distance (lbu.pairing=nearest), on a mesh: the same exactness.
BOOST_AUTO_TEST_CASE(lbu_cluster_nearest_mesh_4x4) {
  expect_balanced(run_case(24, {{"--grid", "4x4"}, {"--set", "lbu.pairing=nearest"}, {"--set", "topology=mesh"}}));
}
BOOST_AUTO_TEST_CASE(lbu_cluster_adaptive_double_4x4) {
  expect_balanced(run_case(20, {{"--grid", "4x4"}, {"--set", "subdivision=adaptive"}}, render::Precision::double_));
}
// The LBU's links through the crossbar at character and bit level, and DS-links.
BOOST_AUTO_TEST_CASE(lbu_cluster_character_2x2) { expect_balanced(run_case(12, {{"--fidelity", "character"}})); }
BOOST_AUTO_TEST_CASE(lbu_cluster_bit_2x2) { expect_balanced(run_case(10, {{"--fidelity", "bit"}})); }
BOOST_AUTO_TEST_CASE(lbu_cluster_ds_2x2) {
  expect_balanced(run_case(12, {{"--link", "ds"}, {"--link-rate", "100e6"}}));
}
// The same scene without the LBU: same image (both equal the native one), nothing moves.
BOOST_AUTO_TEST_CASE(lbu_off_2x2) { expect_idle(run_case(24, {{"--set", "lbu.enabled=false"}})); }
// LBU on, but no load ever exceeds min_load: the crossbar is never programmed.
BOOST_AUTO_TEST_CASE(lbu_never_triggers_2x2) { expect_idle(run_case(24, {{"--set", "lbu.min_load=100000000"}})); }
// A disparity no load ratio reaches.
BOOST_AUTO_TEST_CASE(lbu_disparity_unreachable_2x2) { expect_idle(run_case(24, {{"--set", "lbu.disparity=1e9"}})); }
// Takers that may keep few borrowed bytes: blocks are evicted or refused, work stays exact.
BOOST_AUTO_TEST_CASE(lbu_small_cache_2x2) {
  const Outcome o = run_case(24, {{"--set", "lbu.cache_bytes=3000"}});
  expect_balanced(o);
  BOOST_TEST(o.evicted > 0u);
  BOOST_TEST(o.refused > 0u);
  BOOST_TEST(o.peak <= 3000u);
}
// The same with a shadow cache on every worker: an eviction empties it (it may name a
// primitive of the evicted sub-region), and the work stays exact.
BOOST_AUTO_TEST_CASE(lbu_small_cache_shadow_cache_2x2) {
  const Outcome o = run_case(24, {{"--set", "lbu.cache_bytes=3000"}}, render::Precision::single_, render::ShadowCacheUse::on);
  expect_balanced(o);
  BOOST_TEST(o.evicted > 0u);
  BOOST_TEST(o.rep.rays.shadow_cache_hits > 0u);
}
