#pragma once
// The one exactness check every whole-machine testbench makes: the machine's image and
// ray statistics are the native renderer's, the display's frame buffer holds the native
// image, and credit conservation closed the frame with no ray lost or counted twice.
// With a shadow cache (--shadow-cache on) the tests and the walk depend on the order each
// cache saw its rays in (render/shadow_cache.h): then the image and the ray counts must be
// the native ones, and the caches must have been used on both sides.
#include <boost/test/unit_test.hpp>

#include <algorithm>

#include "platform/machine.h"
#include "render/native_renderer.h"

namespace transray::tb {

inline void check_machine_equals_native(const hw::platform::MachineReport& rep,
                                        const render::RenderResult& native) {
  BOOST_REQUIRE(rep.finished);
  // The frame's time is the firmware's own end (the master's, or the display's if later),
  // not the monitor's tick that stopped the run after it.
  BOOST_TEST(rep.simulated_ps > 0u);
  BOOST_TEST(rep.simulated_ps == std::max(rep.run.master.end_ps, rep.run.display.end_ps));
  BOOST_TEST(rep.stopped_ps > rep.simulated_ps);
  // A worker's ray work all happened before the frame ended (its last results reached the
  // master or display after it): a model whose CPUs ran ahead unboundedly broke this.
  for (std::size_t w = 0; w < rep.worker_trace_ps.size(); ++w) BOOST_TEST(rep.worker_trace_ps[w] <= rep.simulated_ps);
  // Every slot was complete at its owner before the frame was seen to end
  // (last_pixel_seconds <= simulated_seconds), and after its owner had started.
  for (const auto& ws : rep.run.workers) {
    if (ws.finished_slots == 0) continue;
    BOOST_TEST(ws.last_slot_ps > 0u);
    BOOST_TEST(ws.last_slot_ps <= rep.simulated_ps);
  }
  const auto& a = rep.film.slots();
  const auto& b = native.film.slots();
  BOOST_REQUIRE_EQUAL(a.size(), b.size());
  std::size_t wrong = 0, differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    wrong += !(a[i] == b[i]);
    differ += !(a[i] == rep.worker_film.slots()[i]);
  }
  BOOST_TEST(wrong == 0u);
  // The display's slots and the workers' own copies agree.  (With pixel replies the
  // display keeps no sums and rep.film is the workers' own: the frame buffer check below
  // is then the display's.)
  BOOST_TEST(differ == 0u);
  const std::vector<std::uint8_t> image = native.film.resolve_rgb8();
  BOOST_TEST((rep.film.resolve_rgb8() == image));
  // With a display, it wrote every pixel into hw/display's frame buffer: the native image.
  if (!rep.frame_rgb.empty()) {
    BOOST_TEST(rep.frame_unwritten == 0u);
    BOOST_TEST((rep.frame_rgb == image));
  }
  const render::RayStats& n = native.report.stats;
  BOOST_TEST(rep.rays.eye == n.eye);
  BOOST_TEST(rep.rays.eye_hits == n.eye_hits);
  BOOST_TEST(rep.rays.shadow == n.shadow);
  BOOST_TEST(rep.rays.shadow_blocked == n.shadow_blocked);
  BOOST_TEST(rep.rays.reflected == n.reflected);
  BOOST_TEST(rep.rays.reflected_hits == n.reflected_hits);
  BOOST_TEST(rep.rays.refracted == n.refracted);
  BOOST_TEST(rep.rays.refracted_hits == n.refracted_hits);
  if (n.shadow_cache_lookups == 0) {
    BOOST_TEST(rep.rays.shadow_cache_lookups == 0u);
    BOOST_TEST(rep.rays.intersection_tests == n.intersection_tests);
    BOOST_TEST(rep.rays.cells_visited == n.cells_visited);
  } else {
    BOOST_TEST(rep.rays.shadow_cache_lookups > 0u);
    BOOST_TEST(rep.rays.shadow_cache_hits <= rep.rays.shadow_cache_tests);
    BOOST_TEST(rep.rays.shadow_cache_tests <= rep.rays.shadow_cache_lookups);
    BOOST_TEST(rep.rays.shadow_cache_hits + rep.rays.shadow_cache_stores <= rep.rays.shadow_blocked);
  }
  BOOST_TEST(rep.rays.contributions == n.contributions);
  std::uint64_t spawned = 0, terminated = 0;
  for (const auto& w : rep.run.workers) {
    spawned += w.spawned;
    terminated += w.terminated;
  }
  BOOST_TEST(spawned == n.total_rays());
  BOOST_TEST(spawned == terminated);
  BOOST_TEST(rep.simulated_ps > 0u);
}

}  // namespace transray::tb
