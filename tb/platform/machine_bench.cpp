// The simulated machine against the native renderer: image to the last bit, ray
// statistics equal, conservation exact, for grid sizes, both strategies, the three link
// fidelities, both link protocols, routers per node, boundary, eye-inside and random scenes.
// One machine per case (SystemC elaborates once per process).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstdint>
#include <string>
#include <utility>

#include "common/source_dir.h"
#include "machine_vs_native.h"
#include "platform/config.h"
#include "platform/machine.h"
#include "render/native_renderer.h"
#include "scene/nff_reader.h"
#include "scene/nff_writer.h"
#include "scene/random_scene.h"

using namespace transray;
using namespace transray::hw::platform;

namespace {

const char* eye_inside_nff = R"(v
from 0 0 0
at 0 0 -1
up 0 1 0
angle 70
hither 0.01
resolution 16 16
b 0.1 0.2 0.3
l 0.3 0.8 0.2
f 1 0.5 0.2 0.7 0.3 12 0 1
s 0 0 -2 0.6
s 0 0 2 0.6
s 2 0.3 0 0.5
s -2 -0.4 0.2 0.5
s 0.5 1.5 -1 0.4
)";

// Render settings beside the resolution and precision.
struct Sampling {
  bool spd = false;  // SPD corner slots (a pixel is four shared slots)
  int spp = 1;
  int subregions = 0;  // --subregions N (0: the grid's default)
  render::ShadowCacheUse shadow_cache = render::ShadowCacheUse::off;  // --shadow-cache
};

MachineReport run_scene(const scene::Scene& sc, const std::string& name, int res,
                        const std::vector<Override>& overrides, render::Precision prec = render::Precision::single_,
                        Sampling sampling = {}, const RunOptions& options = {}) {
  render::RenderSettings s;
  s.scene_path = name;
  s.width = s.height = res;
  s.resolution_given = true;
  s.precision = prec;
  s.spd = sampling.spd;
  for (int& n : s.grid_subregions) n = sampling.subregions;
  s.shadow_cache = sampling.shadow_cache;
  if (sampling.spp != 1) {
    s.spp = sampling.spp;
    s.spp_given = true;
  }
  render::resolve(s, sc);
  const render::RenderResult native = render::render_native(sc, s);
  const Config config = load_machine(tb::source_dir() + "/hw/configs/grid2x2.json", overrides);
  const MachineReport rep = run_machine(config, sc, s, options);
  tb::check_machine_equals_native(rep, native);
  BOOST_TEST_MESSAGE("simulated " << rep.simulated_ps * 1e-12 << " s, host " << rep.host_seconds << " s");
  return rep;
}

MachineReport run_case(const std::string& scene_path, int res, const std::vector<Override>& overrides,
                       render::Precision prec = render::Precision::single_, bool inline_scene = false,
                       Sampling sampling = {}) {
  if (inline_scene)
    return run_scene(scene::read_nff_string(eye_inside_nff, "eye_inside.nff"), "eye_inside.nff", res, overrides, prec,
                     sampling);
  return run_scene(scene::read_nff_file(scene_path), scene_path, res, overrides, prec, sampling);
}

// A scene of scene/random_scene.h, as `transray gen-scene random --seed SEED --primitives
// 40 --scale SCALE` writes it (read back from its text, as a user's run would).
MachineReport run_random(std::uint64_t seed, double scale, const std::vector<Override>& overrides,
                         render::Precision prec = render::Precision::single_) {
  scene::RandomSceneOptions o;
  o.seed = seed;
  o.primitives = 40;
  o.scale = scale;
  const std::string name = "random-" + std::to_string(seed) + ".nff";
  return run_scene(scene::read_nff_string(scene::nff_string(scene::random_scene(o)), name), name, 16, overrides,
                   prec);
}

// Slots collected per worker: the largest and the smallest share.
std::pair<std::uint64_t, std::uint64_t> collected_range(const MachineReport& rep) {
  std::uint64_t lo = ~std::uint64_t{0}, hi = 0;
  for (const auto& w : rep.run.workers) {
    lo = std::min<std::uint64_t>(lo, w.owned_slots);
    hi = std::max<std::uint64_t>(hi, w.owned_slots);
  }
  return {lo, hi};
}

std::string shipped(const char* n) { return tb::scenes_dir() + "/" + n; }
std::string spd(const char* n) { return tb::spd_dir() + "/" + n; }

}  // namespace

BOOST_AUTO_TEST_CASE(distributed_1x1) { run_case(shipped("flake1.nff"), 16, {{"--grid", "1x1"}}); }
// Every worker's workspaces fit in its 4 KB, so its locals are priced on-chip (1 cycle a word).
BOOST_AUTO_TEST_CASE(distributed_2x2) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 16, {});
  const std::size_t load = static_cast<std::size_t>(rt::Op::local_load);
  for (std::size_t w = 0; w < rep.worker_cpu.size(); ++w) {
    BOOST_TEST(rep.worker_cpu[w].external_workspaces == 0u);
    BOOST_TEST(rep.worker_on_chip[w].peak > runtime::default_reserved_on_chip_bytes);
    BOOST_TEST(rep.worker_cpu[w].ops.n[load] > 0u);
    BOOST_TEST(rep.worker_cpu[w].op_cycles[load] == rep.worker_cpu[w].ops.n[load]);
  }
}
// No on-chip RAM (t800.onchip_bytes=0, the DisableIntRAM pin): every workspace is in
// external memory, each local costs 3 cycles + 1 wait state, and the image is the same.
BOOST_AUTO_TEST_CASE(no_on_chip_ram_2x2) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 16, {{"--set", "t800.onchip_bytes=0"}});
  const std::size_t load = static_cast<std::size_t>(rt::Op::local_load);
  for (std::size_t w = 0; w < rep.worker_cpu.size(); ++w) {
    BOOST_TEST(rep.worker_cpu[w].external_workspaces == rep.worker_cpu[w].processes_spawned);
    BOOST_TEST(rep.worker_on_chip[w].peak == 0u);
    BOOST_TEST(rep.worker_cpu[w].op_cycles[load] == 4 * rep.worker_cpu[w].ops.n[load]);
  }
}
BOOST_AUTO_TEST_CASE(distributed_4x4) { run_case(shipped("flake1.nff"), 16, {{"--grid", "4x4"}}); }
BOOST_AUTO_TEST_CASE(distributed_8x8) { run_case(spd("balls-s1.nff"), 12, {{"--grid", "8x8"}}); }
// The farm's results cross only the display links (the stats' links.display): both carry them.
BOOST_AUTO_TEST_CASE(farm_2x2) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 16, {{"--strategy", "farm"}});
  BOOST_TEST(rep.display_data_links == 2);
  BOOST_TEST((rep.run.display.reply == fw::DisplayReply::pixels));
  const std::uint64_t pixel_bytes = 16u * 16u * sizeof(fw::PixelValue);
  BOOST_TEST(rep.display_cpu.link_bytes_in[0] + rep.display_cpu.link_bytes_in[1] >= pixel_bytes);
  BOOST_TEST(rep.display_cpu.link_bytes_in[0] > 0u);
  BOOST_TEST(rep.display_cpu.link_bytes_in[1] > 0u);
}
// One chunk is the whole frame: one worker computes it while the display polls the others
// every few microseconds.  Its pixels used to reach the display long before it computed
// them (the frame "ended" at 12.0 ms; that worker charged 77.6 ms): docs/t800.md 5.
BOOST_AUTO_TEST_CASE(farm_one_chunk_2x2) {
  const MachineReport rep = run_case(shipped("glass.nff"), 12, {{"--strategy", "farm"}, {"--set", "farm.chunk_pixels=144"}});
  std::uint64_t chunks = 0, busy = 0;
  for (std::size_t w = 0; w < rep.run.workers.size(); ++w) {
    chunks += rep.run.workers[w].chunks;
    busy = std::max(busy, rep.worker_trace_ps[w]);
  }
  BOOST_TEST(chunks == 1u);
  BOOST_TEST(busy <= rep.simulated_ps);  // also in check_machine_equals_native, for every worker
  BOOST_TEST(busy > rep.simulated_ps / 2);  // the one worker did nearly all the frame
}
BOOST_AUTO_TEST_CASE(farm_4x4) { run_case(shipped("glass.nff"), 16, {{"--strategy", "farm"}, {"--grid", "4x4"}}); }
// A shadow cache on every worker (--shadow-cache on, render/shadow_cache.h): the native
// image and ray counts whatever each worker's cache saw, on both strategies; the caches
// really blocked rays.
BOOST_AUTO_TEST_CASE(shadow_cache_distributed_double_4x4) {
  Sampling c;
  c.shadow_cache = render::ShadowCacheUse::on;
  const MachineReport rep = run_case(spd("balls-s1.nff"), 16, {{"--grid", "4x4"}}, render::Precision::double_, false, c);
  BOOST_TEST(rep.rays.shadow_cache_hits > 0u);
}
BOOST_AUTO_TEST_CASE(shadow_cache_farm_2x2) {
  Sampling c;
  c.shadow_cache = render::ShadowCacheUse::on;
  const MachineReport rep = run_case(spd("balls-s1.nff"), 16, {{"--strategy", "farm"}}, render::Precision::single_, false, c);
  BOOST_TEST(rep.rays.shadow_cache_hits > 0u);
}
// Only the first worker to walk a shadow ray looks: at most one look-up a shadow ray,
// where `on` looks on every worker it crosses.
BOOST_AUTO_TEST_CASE(shadow_cache_origin_3x3) {
  Sampling c;
  c.shadow_cache = render::ShadowCacheUse::origin;
  const MachineReport rep = run_case(spd("balls-s1.nff"), 16, {{"--grid", "3x3"}}, render::Precision::single_, false, c);
  BOOST_TEST(rep.rays.shadow_cache_hits > 0u);
  BOOST_TEST(rep.rays.shadow_cache_lookups <= rep.rays.shadow);
}
BOOST_AUTO_TEST_CASE(boundary_3x3) { run_case(shipped("boundary.nff"), 16, {{"--grid", "3x3"}}); }
BOOST_AUTO_TEST_CASE(boundary_double_4x4) {
  run_case(shipped("boundary.nff"), 12, {{"--grid", "4x4"}}, render::Precision::double_);
}
BOOST_AUTO_TEST_CASE(eye_inside_scene_box) { run_case("", 16, {{"--grid", "2x3"}}, render::Precision::single_, true); }
// Random scenes (faces on boundary planes, spheres tangent to them, cylinder axes on cell
// edges, concave and zero-area polygons, patches; seeds chosen for what else they hold):
// scripts/soak runs many more.
// Seed 1: glass and two lights.
BOOST_AUTO_TEST_CASE(random_scene_refraction_3x3) { run_random(1, 1, {{"--grid", "3x3"}}); }
// Seed 15: the eye inside the scene, glass.
BOOST_AUTO_TEST_CASE(random_scene_eye_inside_double_2x2) {
  run_random(15, 1, {{"--grid", "2x2"}}, render::Precision::double_);
}
// Seed 12: looking down an axis (eye rays parallel to region faces), glass.
BOOST_AUTO_TEST_CASE(random_scene_axis_view_adaptive_4x4) {
  run_random(12, 1, {{"--grid", "4x4"}, {"--set", "subdivision=adaptive"}});
}
// Seed 19: glass over a floor far larger than the scene, on the farm.
BOOST_AUTO_TEST_CASE(random_scene_farm_2x3) { run_random(19, 1, {{"--grid", "2x3"}, {"--strategy", "farm"}}); }
// Seed 18 at 1e-4: tiny coordinates, the eye inside, an axis view.
BOOST_AUTO_TEST_CASE(random_scene_tiny_2x2) { run_random(18, 1e-4, {{"--grid", "2x2"}}); }
// Seed 5 at 1e4: huge coordinates, glass, three lights, in double.
BOOST_AUTO_TEST_CASE(random_scene_huge_double_4x4) {
  run_random(5, 1e4, {{"--grid", "4x4"}}, render::Precision::double_);
}
// The utilisation timeline (--timeline) on a 2x2 machine at a 1 ms quantum, where low
// processes are often wound back: every CPU's bins add up to its busy times exactly, no
// bin holds more than its width, and the frame is still the native one.
BOOST_AUTO_TEST_CASE(utilisation_timeline_2x2) {
  RunOptions o;
  o.utilisation_bin_ps = 200'000'000;  // 200 us
  const MachineReport rep =
      run_scene(scene::read_nff_file(shipped("flake1.nff")), shipped("flake1.nff"), 16, {{"--set", "quantum=1ms"}},
                render::Precision::single_, {}, o);
  BOOST_REQUIRE_EQUAL(rep.utilisation.size(), 4u);
  BOOST_TEST(rep.utilisation_bin_ps == o.utilisation_bin_ps);
  std::size_t over = 0;
  auto no_bin_over = [&](const hw::t800::UtilisationTimeline& u) {
    for (std::size_t b = 0; b < u.bins(); ++b)
      over += u.busy_ps(b, runtime::Priority::high) + u.busy_ps(b, runtime::Priority::low) > u.bin_ps();
  };
  std::size_t r = 0;
  for (std::size_t n = 0; n < rep.utilisation.size(); ++n) {
    const NodeUtilisation& u = rep.utilisation[n];
    BOOST_TEST(u.worker.total_ps(runtime::Priority::low) == rep.worker_trace_ps[n]);  // busy_seconds
    BOOST_TEST(u.worker.total_ps(runtime::Priority::high) == rep.worker_cpu[n].high_ps);
    BOOST_TEST(u.worker.bins() * u.worker.bin_ps() >= rep.worker_trace_ps[n]);
    no_bin_over(u.worker);
    BOOST_REQUIRE_EQUAL(u.routers.size(), 2u);
    for (const auto& t : u.routers) {
      BOOST_TEST(t.total_ps(runtime::Priority::high) + t.total_ps(runtime::Priority::low) == rep.router_cpu[r++].busy_ps);
      no_bin_over(t);
    }
  }
  BOOST_TEST(over == 0u);
  // The network links' sending ends: each transfer's engaged time binned at the same
  // width, no bin over its width, and the routers' ends (all their links are network
  // links) adding up to the routers' own link_busy_out_ps.
  std::uint64_t router_sending = 0, router_busy_out = 0, link_over = 0;
  BOOST_REQUIRE(!rep.links.empty());
  for (const LinkReport& l : rep.links) {
    BOOST_REQUIRE_EQUAL(l.sending.size(), 2u);
    for (int d = 0; d < 2; ++d) {
      BOOST_TEST(l.sending[d].bin_ps() == rep.utilisation_bin_ps);
      for (std::size_t b = 0; b < l.sending[d].bins(); ++b) link_over += l.sending[d].busy_ps(b) > l.sending[d].bin_ps();
      const std::string& end = l.end_names[d];
      if (end.size() > 2 && end.compare(end.size() - 2, 2, "_w") != 0) router_sending += l.sending[d].total_ps();
    }
  }
  for (const auto& c : rep.router_cpu)
    for (int k = 0; k < runtime::link_count; ++k) router_busy_out += c.link_busy_out_ps[k];
  BOOST_TEST(link_over == 0u);
  BOOST_TEST(router_sending > 0u);
  BOOST_TEST(router_sending == router_busy_out);
  // The wires (platform/wire_sampler.h): binned at the same width, no bin over it, and
  // adding up to each wire's busy_ps but for the part of a packet still on it when the
  // run stopped (busy_ps counts a packet whole from its start): at most one 11-bit OS
  // data packet.
  std::uint64_t wire_over = 0, wire_total = 0, wire_short_max = 0;
  const std::uint64_t packet_ps = 11 * 50'000;  // 20 Mbit/s
  for (const LinkReport& l : rep.links) {
    BOOST_REQUIRE_EQUAL(l.wire.size(), 2u);
    for (int d = 0; d < 2; ++d) {
      BOOST_TEST(l.wire[d].bin_ps() == rep.utilisation_bin_ps);
      for (std::size_t b = 0; b < l.wire[d].bins(); ++b) wire_over += l.wire[d].busy_ps(b) > l.wire[d].bin_ps();
      BOOST_TEST(l.wire[d].total_ps() <= l.busy_ps[d]);
      wire_short_max = std::max(wire_short_max, l.busy_ps[d] - std::min(l.busy_ps[d], l.wire[d].total_ps()));
      wire_total += l.wire[d].total_ps();
    }
  }
  BOOST_TEST(wire_over == 0u);
  BOOST_TEST(wire_total > 0u);
  BOOST_TEST(wire_short_max <= packet_ps);
  // Every routed frame's queue wait counted once in the histogram, the longest in the
  // last bucket that has any (stats' messages.router_queue_wait_histogram).
  BOOST_TEST(fw::queue_wait_bucket(999'999) == 0u);     // under 1 us
  BOOST_TEST(fw::queue_wait_bucket(1'000'000) == 1u);   // 1 us
  BOOST_TEST(fw::queue_wait_bucket(3'999'999) == 2u);   // 2 to 4 us
  BOOST_TEST(fw::queue_wait_bucket(~0ull) == fw::SwitchStats::wait_buckets - 1);
  std::uint64_t routed = 0, counted = 0;
  for (const auto& node : rep.run.switches)
    for (const fw::SwitchStats& sw : node) {
      std::uint64_t n = 0;
      std::size_t last = 0;
      for (std::size_t k = 0; k < sw.queue_wait_hist.size(); ++k)
        if (sw.queue_wait_hist[k]) n += sw.queue_wait_hist[k], last = k;
      BOOST_TEST(n == sw.frames_routed);
      if (n) BOOST_TEST(last == fw::queue_wait_bucket(sw.queue_wait_max_ps));
      routed += sw.frames_routed, counted += n;
    }
  BOOST_TEST(routed > 0u);
  BOOST_TEST(counted == routed);
  // Each worker's LBU link output: binned at the same width, adding up to the link
  // engine's own busy time on that link (link 2 on this grid, wiring.h).
  for (std::size_t n = 0; n < rep.utilisation.size(); ++n) {
    BOOST_REQUIRE_EQUAL(rep.utilisation[n].lbu_sending.size(), 1u);
    BOOST_TEST(rep.utilisation[n].lbu_sending[0].bin_ps() == rep.utilisation_bin_ps);
    BOOST_TEST(rep.utilisation[n].lbu_sending[0].total_ps() == rep.worker_cpu[n].link_busy_out_ps[2]);
    // and its display link output (link 3): its answers to the display's polls, so not empty
    BOOST_REQUIRE_EQUAL(rep.utilisation[n].display_sending.size(), 1u);
    BOOST_TEST(rep.utilisation[n].display_sending[0].total_ps() == rep.worker_cpu[n].link_busy_out_ps[3]);
    BOOST_TEST(rep.utilisation[n].display_sending[0].total_ps() > 0u);
  }
  // The master's and the display transputer's bins add up to their busy times.
  BOOST_REQUIRE_EQUAL(rep.master_utilisation.size(), 1u);
  BOOST_REQUIRE_EQUAL(rep.display_utilisation.size(), 1u);
  const auto both = [](const hw::t800::UtilisationTimeline& u) {
    return u.total_ps(runtime::Priority::high) + u.total_ps(runtime::Priority::low);
  };
  BOOST_TEST(both(rep.master_utilisation[0]) == rep.master_cpu.busy_ps);
  BOOST_TEST(both(rep.display_utilisation[0]) == rep.display_cpu.busy_ps);
  BOOST_TEST(rep.display_cpu.busy_ps > 0u);
  no_bin_over(rep.master_utilisation[0]);
  no_bin_over(rep.display_utilisation[0]);
  BOOST_TEST(over == 0u);
  std::uint64_t preemptions = 0;
  for (const auto& c : rep.worker_cpu) preemptions += c.preemptions;
  BOOST_TEST(preemptions > 0u);
}
BOOST_AUTO_TEST_CASE(adaptive_regions) { run_case(spd("balls-s2.nff"), 12, {{"--grid", "4x4"}, {"--set", "subdivision=adaptive"}}); }
BOOST_AUTO_TEST_CASE(one_router_per_node) { run_case(shipped("flake1.nff"), 12, {{"--routers", "1"}}); }
BOOST_AUTO_TEST_CASE(no_router_worker_routes) { run_case(shipped("flake1.nff"), 12, {{"--routers", "0"}}); }
// Workers that route themselves on a 4x4 torus: all four links are ring links, which fits
// only because a machine without the LBU and the display keeps no link for them.
BOOST_AUTO_TEST_CASE(no_router_4x4_without_switches) {
  run_case(shipped("flake1.nff"), 12,
           {{"--routers", "0"}, {"--grid", "4x4"}, {"--set", "lbu.enabled=false"}, {"--set", "display.enabled=false"}});
}
// The farm has no LBU crossbar: its workers' fourth link goes to the display switch.
BOOST_AUTO_TEST_CASE(farm_no_router_2x3_display) {
  run_case(shipped("glass.nff"), 12, {{"--routers", "0"}, {"--grid", "2x3"}, {"--strategy", "farm"}});
}
// One ray buffer per class: every credit must come back, by header or by credit frame
// (sw/firmware/protocol.h), or the ring deadlocks (a run that never sends a credit frame
// does, on this ring).
BOOST_AUTO_TEST_CASE(one_buffer_per_class_1x4) {
  run_case(spd("balls-s1.nff"), 16, {{"--grid", "1x4"}, {"--set", "router.buffers_per_class=1"}});
}
// The plain quantum (t800.rewind_preemption=false): pre-emptions by link events are late
// by up to a quantum, and the image is still the native one.
BOOST_AUTO_TEST_CASE(plain_quantum_no_rewind) {
  run_case(shipped("flake1.nff"), 12, {{"--set", "t800.rewind_preemption=false"}, {"--set", "quantum=1ms"}});
}
// Synchronise on communication at a 1 ms quantum (docs/t800.md 5): every CPU catches up
// with SystemC before each channel operation; the image is the native one.
BOOST_AUTO_TEST_CASE(sync_on_communication) {
  run_case(shipped("flake1.nff"), 12, {{"--set", "t800.sync_on_communication=true"}, {"--set", "quantum=1ms"}});
}
BOOST_AUTO_TEST_CASE(character_fidelity) { run_case(shipped("flake1.nff"), 12, {{"--fidelity", "character"}}); }
BOOST_AUTO_TEST_CASE(bit_fidelity) { run_case(shipped("flake1.nff"), 8, {{"--fidelity", "bit"}, {"--grid", "1x2"}}); }
BOOST_AUTO_TEST_CASE(ds_links) { run_case(shipped("flake1.nff"), 12, {{"--link", "ds"}, {"--link-rate", "100e6"}}); }
// A mesh (no wrap-around links) with figure 3's wrapped allocation: neighbouring regions
// at opposite edges are a row or column apart, and the frames cross the whole mesh.  The
// machine has the torus's links less the 4 + 4 that wrap (80 - 8), each joining nodes at
// most one hop apart.
BOOST_AUTO_TEST_CASE(mesh_4x4) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 16, {{"--grid", "4x4"}, {"--set", "topology=mesh"}});
  BOOST_TEST(rep.links.size() == 72u);
  for (const LinkReport& l : rep.links)
    BOOST_TEST(std::abs(l.node[0] / 4 - l.node[1] / 4) + std::abs(l.node[0] % 4 - l.node[1] % 4) <= 1);
}
BOOST_AUTO_TEST_CASE(mesh_folded_boundary_3x5) {
  run_case(shipped("boundary.nff"), 16, {{"--grid", "3x5"}, {"--set", "topology=mesh"}, {"--set", "regions.allocation=folded"}});
}
// A finer sub-region division than the default, on a grid that is not a power of two:
// 15 sub-regions an axis on 3x5, one unit per sub-region (the native run takes the same).
BOOST_AUTO_TEST_CASE(fifteen_subregions_3x5) {
  const MachineReport rep = run_case(shipped("flake3.nff"), 12, {{"--grid", "3x5"}}, render::Precision::single_, false,
                                     Sampling{false, 1, 15});
  BOOST_TEST((rep.database.grid_subregions == std::array<std::int32_t, 3>{15, 15, 15}));
}
BOOST_AUTO_TEST_CASE(blocked_4x4) {
  run_case(shipped("glass.nff"), 16, {{"--grid", "4x4"}, {"--set", "regions.allocation=blocked"}});
}
// Workers that route themselves on a mesh: their edge links are not cabled.
BOOST_AUTO_TEST_CASE(mesh_blocked_no_router_3x3) {
  run_random(23, 1, {{"--grid", "3x3"}, {"--routers", "0"}, {"--set", "lbu.enabled=false"},
                     {"--set", "display.enabled=false"}, {"--set", "topology=mesh"},
                     {"--set", "regions.allocation=blocked"}});
}
BOOST_AUTO_TEST_CASE(mesh_one_router_adaptive_double_2x3) {
  run_case(spd("balls-s1.nff"), 12, {{"--grid", "2x3"}, {"--routers", "1"}, {"--set", "topology=mesh"},
                                     {"--set", "subdivision=adaptive"}, {"--set", "regions.allocation=folded"}},
           render::Precision::double_);
}
// Who launches a slot's eye rays and who collects it (docs/machine.md "slot ownership"):
// every combination gives the native image and statistics.  Collected by slot number,
// 16 x 16 slots on 16 workers are 16 each; collected by their launchers (the homes of the
// entry sub-regions), some workers collect none.
BOOST_AUTO_TEST_CASE(collect_by_slot_4x4) {
  const MachineReport rep =
      run_case(shipped("flake1.nff"), 16, {{"--grid", "4x4"}, {"--set", "worker.collect_by_slot=true"}});
  const auto r = collected_range(rep);
  BOOST_TEST(r.first == 16u);
  BOOST_TEST(r.second == 16u);
}
BOOST_AUTO_TEST_CASE(launcher_collects_4x4) {
  const MachineReport rep =
      run_case(shipped("flake1.nff"), 16, {{"--grid", "4x4"}, {"--set", "worker.collect_by_slot=false"}});
  const auto r = collected_range(rep);
  BOOST_TEST(r.first < r.second);
}
// Collectors in a 2x2 window around each launcher (worker.collect_window): reports stay
// near, and the image and statistics are still the native ones.
BOOST_AUTO_TEST_CASE(collect_window_4x4) {
  const MachineReport rep =
      run_case(shipped("flake1.nff"), 16, {{"--grid", "4x4"}, {"--set", "worker.collect_window=2"}});
  const auto r = collected_range(rep);
  BOOST_TEST(r.first < r.second);  // not the even spread of slot % workers
}
BOOST_AUTO_TEST_CASE(interleaved_launch_4x4) {
  run_case(shipped("flake1.nff"), 16, {{"--grid", "4x4"}, {"--set", "worker.owner_by_entry=false"}});
}
// 72 workers and two display links need 74 ports: display.switch_ports sizes the display
// switch (it was left at the crossbar's 72 and refused at elaboration).
BOOST_AUTO_TEST_CASE(display_switch_beyond_72_ports) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 10,
                                     {{"--grid", "9x8"}, {"--set", "display.switch_ports=74"},
                                      {"--set", "crossbar.ports=73"}});
  BOOST_TEST(rep.display_switch_commands > 0u);
}
// The display polls over both of its switch links (grid2x2 ships display.links = 2), each
// link its share of the workers; with one link, that one does all.
BOOST_AUTO_TEST_CASE(display_polls_over_both_links) {
  const MachineReport rep = run_case(shipped("glass.nff"), 12, {});
  BOOST_REQUIRE_EQUAL(rep.run.display.polls_by_link.size(), 2u);
  BOOST_TEST(rep.run.display.polls_by_link[0] > 0u);
  BOOST_TEST(rep.run.display.polls_by_link[1] > 0u);
  BOOST_TEST(rep.run.display.polls_by_link[0] + rep.run.display.polls_by_link[1] == rep.run.display.polls);
}
BOOST_AUTO_TEST_CASE(display_polls_over_one_link) {
  const MachineReport rep = run_case(shipped("glass.nff"), 12, {{"--set", "display.links=1"}});
  BOOST_REQUIRE_EQUAL(rep.run.display.polls_by_link.size(), 1u);
  BOOST_TEST(rep.run.display.polls_by_link[0] == rep.run.display.polls);
}
// What crossed the display links: a count per poll and `value` bytes per slot.
void check_display_bytes(const MachineReport& rep, std::size_t value) {
  const auto& d = rep.run.display;
  BOOST_TEST(d.slots_received == rep.film.layout().slot_count());
  BOOST_TEST(d.bytes == 8 * d.polls + value * d.slots_received);
  BOOST_TEST(d.pixels_written == static_cast<std::uint64_t>(rep.film.layout().width) * rep.film.layout().height);
}
// The owners resolve their pixels and send three colour bytes and a 3-byte number each
// (display.reply = pixels, shipped); with sums the display resolves them from 32-byte slot
// sums, which check_machine_equals_native compares with the workers' and the native film.
// Either way the frame buffer holds the native image.
BOOST_AUTO_TEST_CASE(display_pixel_replies) {
  const MachineReport rep = run_case(shipped("glass.nff"), 12, {});
  BOOST_TEST((rep.run.display.reply == fw::DisplayReply::pixels));
  BOOST_TEST(rep.run.display.frame.empty());
  check_display_bytes(rep, 6);
}
// One slot a request: a poll that brings a pixel is followed by another, until a reply
// is short (empty), so there are more polls than pixels.
BOOST_AUTO_TEST_CASE(display_one_slot_a_poll) {
  const MachineReport rep = run_case(shipped("glass.nff"), 12, {{"--set", "display.max_per_poll=1"}});
  BOOST_TEST(rep.run.display.polls > rep.run.display.slots_received);
  check_display_bytes(rep, 6);
}
BOOST_AUTO_TEST_CASE(display_sum_replies) {
  const MachineReport rep = run_case(shipped("glass.nff"), 12, {{"--set", "display.reply=sums"}});
  BOOST_TEST((rep.run.display.reply == fw::DisplayReply::sums));
  BOOST_TEST(rep.run.display.frame.size() == rep.film.layout().slot_count());
  check_display_bytes(rep, 32);
}
// The display resolves a pixel from four shared corner slots (SPD): those go as sums
// whatever display.reply says; spp samples summed in one slot are resolved by the owner.
BOOST_AUTO_TEST_CASE(display_spd_corners) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 12, {}, render::Precision::single_, false, Sampling{true, 1});
  BOOST_TEST((rep.run.display.reply == fw::DisplayReply::sums));
  check_display_bytes(rep, 32);
}
BOOST_AUTO_TEST_CASE(display_three_samples) {
  const MachineReport rep = run_case(shipped("glass.nff"), 10, {}, render::Precision::single_, false, Sampling{false, 3});
  BOOST_TEST((rep.run.display.reply == fw::DisplayReply::pixels));
  check_display_bytes(rep, 6);
}
BOOST_AUTO_TEST_CASE(display_three_samples_as_sums) {
  run_case(shipped("glass.nff"), 10, {{"--set", "display.reply=sums"}}, render::Precision::single_, false,
           Sampling{false, 3});
}

// ---- network = switched (sw/firmware/ray_switch.h) -------------------------------------

namespace {
const std::vector<Override> switched = {{"--set", "network=switched"}, {"--routers", "0"}, {"--set", "lbu.enabled=false"}};
std::vector<Override> with(std::vector<Override> a, const std::vector<Override>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
// Every frame sent went over exactly one crossbar connection and arrived once; every
// connection was commanded and used once (both ways: once each way).
void check_switched(const MachineReport& rep, bool both_ways = false) {
  std::uint64_t sent = 0, received = 0, out = 0, in = 0, gives = 0, takes = 0, bytes = 0;
  for (const auto& w : rep.run.workers) {
    bytes += w.switched.bytes_out;
    sent += w.frames_sent;
    received += w.frames_received;
    out += w.switched.frames_out;
    in += w.switched.frames_in;
    gives += w.switched.gives;
    takes += w.switched.takes;
  }
  BOOST_TEST(sent > 0u);
  BOOST_TEST(sent == received);
  BOOST_TEST(out == sent);
  BOOST_TEST(in == sent);
  const std::uint64_t connections = rep.run.master.switched_connections;
  BOOST_TEST(gives == (both_ways ? 2 : 1) * connections);
  BOOST_TEST(takes == gives);
  // Held connections: never more at once than the most the master made in one sweep.
  const auto& m = rep.run.master;
  BOOST_TEST(m.switched_log.size() == connections);
  BOOST_TEST(m.switched_held_ps() > 0u);
  BOOST_TEST(m.switched_held_ps() <= m.switched_max_connections * m.end_ps);
  // A transfer is a 16-byte header, then each frame's 8-byte header and its body.
  BOOST_TEST(bytes >= 16 * gives + 8 * out);
  BOOST_TEST(bytes <= 16 * gives + (8 + fw::max_body) * out);
  // removed once both transfers are seen finished; the frame may end before the last are
  BOOST_TEST(rep.run.master.lbu_disconnects <= connections);
  BOOST_TEST(connections - rep.run.master.lbu_disconnects <= rep.run.workers.size() / 2);
  BOOST_TEST(rep.run.master.lbu_pairings == 0u);  // no load balancing
  BOOST_TEST(rep.run.master.switched_max_connections <= rep.run.workers.size() / 2);
  for (const auto& s : rep.run.switches)
    for (const auto& r : s) BOOST_TEST(r.frames_routed == 0u);  // no router network
}
}  // namespace

BOOST_AUTO_TEST_CASE(switched_1x2) { check_switched(run_case(shipped("flake1.nff"), 12, with(switched, {{"--grid", "1x2"}}))); }
BOOST_AUTO_TEST_CASE(switched_2x2) { check_switched(run_case(shipped("glass.nff"), 12, switched)); }
BOOST_AUTO_TEST_CASE(switched_boundary_3x3) {
  check_switched(run_case(shipped("boundary.nff"), 12, with(switched, {{"--grid", "3x3"}})));
}
BOOST_AUTO_TEST_CASE(switched_random_double_4x4_fast_master) {
  // A master sweeping every 20 us: its sweep (16 LOAD reads) is longer than that.
  check_switched(run_random(5, 1, with(switched, {{"--grid", "4x4"}, {"--set", "lbu.poll_seconds=20us"}}),
                            render::Precision::double_));
}
// The other policies (switched.request, switched.both_ways): the same image and counts,
// and every frame over one connection; both ways, every connection carries two
// transfers (the return one possibly empty).
BOOST_AUTO_TEST_CASE(switched_fullest_3x3) {
  check_switched(run_case(shipped("boundary.nff"), 12,
                          with(switched, {{"--grid", "3x3"}, {"--set", "switched.request=fullest"}})));
}
BOOST_AUTO_TEST_CASE(switched_both_ways_2x3) {
  check_switched(run_case(shipped("glass.nff"), 12,
                          with(switched, {{"--grid", "2x3"}, {"--set", "switched.both_ways=true"}})),
                 true);
}

// One worker: nothing to pass, so no crossbar is built and nothing is connected.
BOOST_AUTO_TEST_CASE(switched_1x1) {
  const MachineReport rep = run_case(shipped("flake1.nff"), 8, with(switched, {{"--grid", "1x1"}}));
  BOOST_TEST(rep.run.master.switched_connections == 0u);
  BOOST_TEST(rep.run.workers[0].frames_sent == 0u);
}

// More display links than workers: the link with no worker gets no poller.  One would
// only pause and look again, and with a pause shorter than its own loop (1 us) it never
// blocked, so the other high-priority poller never ran and the frame never ended.
BOOST_AUTO_TEST_CASE(display_more_links_than_workers_1x1) {
  const MachineReport rep =
      run_case(shipped("flake1.nff"), 8, {{"--grid", "1x1"}, {"--set", "display.poll_seconds=1us"}});
  BOOST_TEST(rep.run.display.polls_by_link.size() == 2u);
  BOOST_TEST(rep.run.display.polls_by_link[0] > 0u);
  BOOST_TEST(rep.run.display.polls_by_link[1] == 0u);
}
