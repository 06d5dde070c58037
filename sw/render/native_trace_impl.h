#pragma once
// Template body of the native renderer (see native_trace.h).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <memory>
#include <thread>
#include <vector>

#include "render/database.h"
#include "render/database_shape.h"
#include "render/eye_rays.h"
#include "render/kernel.h"
#include "render/native_trace.h"

namespace transray::render::detail {

// All sub-regions local: spawned rays go on the thread's work stack, contributions
// straight into the film (a slot is only ever written by the thread owning its tile).
template <class R>
struct NativeSink {
  static constexpr bool all_local = true;
  static constexpr bool immediate = true;  // launch processes new rays at once (kernel.h)
  std::vector<RayMessage<R>>* stack;
  Film* film;
  accel::Mailbox* mailbox;
  ShadowCache* shadow_cache;  // the thread's, or null (--shadow-cache off)
  bool local(std::int32_t) const { return true; }
  void forward(const RayMessage<R>&) {}
  void spawn(const RayMessage<R>& m) { stack->push_back(m); }
  void contribute(std::uint32_t slot, const rt::Vec3<R>& c) {
    film->add(slot, static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z));
  }
};

constexpr std::uint32_t tile_size = 16;

template <class R, class Fx>
void trace_frame(const Database<R>& db, const CameraFrame& cam, const RenderSettings& settings,
                 std::shared_ptr<const EyeCoverage> cover, Film& film, RayStats& total) {
  const FilmLayout& layout = film.layout();
  KernelParams params = kernel_params(settings);
  params.eye_cover = std::move(cover);
  const std::uint32_t sw = layout.slot_width(), sh = layout.slot_height();
  const std::uint32_t tiles_x = (sw + tile_size - 1) / tile_size;
  const std::uint32_t tiles_y = (sh + tile_size - 1) / tile_size;
  const std::uint32_t tiles = tiles_x * tiles_y;
  const std::uint32_t samples = layout.corners ? 1u : static_cast<std::uint32_t>(layout.spp);
  std::atomic<std::uint32_t> next_tile{0};
  const int nthreads = std::max(1, std::min<int>(settings.threads, static_cast<int>(tiles)));
  std::vector<RayStats> per_thread(static_cast<std::size_t>(nthreads));
  // Without jitter every slot has one eye ray, from the per-row/column table (the same
  // messages as eye_ray, eye_rays.h).
  const bool table = EyeRayTable::applies(layout);
  const EyeRayTable eyes = table ? EyeRayTable(cam, layout) : EyeRayTable(cam, FilmLayout{});

  auto worker = [&](int ti) {
    RayStats st;
    accel::Mailbox mb(db.prim_count);
    ShadowCache cache(db.lights.size());
    std::vector<RayMessage<R>> stack;
    stack.reserve(256);
    NativeSink<R> sink{&stack, &film, &mb, params.shadow_cache != ShadowCacheUse::off ? &cache : nullptr};
    for (;;) {
      const std::uint32_t tile = next_tile.fetch_add(1, std::memory_order_relaxed);
      if (tile >= tiles) break;
      const std::uint32_t x0 = (tile % tiles_x) * tile_size, y0 = (tile / tiles_x) * tile_size;
      const std::uint32_t x1 = std::min(sw, x0 + tile_size), y1 = std::min(sh, y0 + tile_size);
      for (std::uint32_t y = y0; y < y1; ++y)
        for (std::uint32_t x = x0; x < x1; ++x) {
          const std::uint32_t slot = y * sw + x;
          for (std::uint32_t s = 0; s < samples; ++s) {
            RayMessage<R> eye = table ? eyes.ray<R>(x, y) : eye_ray<R>(cam, layout, slot, s, settings.seed);
            launch<R, Fx>(db, params, eye, sink, st);
            while (!stack.empty()) {
              RayMessage<R> m = stack.back();
              stack.pop_back();
              process<R, Fx>(db, params, m, mb, sink, st);
            }
          }
        }
    }
    per_thread[static_cast<std::size_t>(ti)] = st;
  };
  if (nthreads == 1) {
    worker(0);
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < nthreads; ++i) pool.emplace_back(worker, i);
    for (auto& t : pool) t.join();
  }
  for (const RayStats& s : per_thread) total += s;
}

template <class R, bool S, bool H, bool Rf, bool Rr>
void trace_with(const Database<R>& db, const CameraFrame& cam, const RenderSettings& s,
                std::shared_ptr<const EyeCoverage> cover, Film& f, RayStats& st) {
  trace_frame<R, Effects<S, H, Rf, Rr>>(db, cam, s, std::move(cover), f, st);
}

// One instantiation per effect combination; chosen once per frame.
template <class R>
void trace_dispatch(const Database<R>& db, const CameraFrame& cam, const RenderSettings& s,
                    std::shared_ptr<const EyeCoverage> cover, const scene::Effects& e, Film& f,
                    RayStats& st) {
  const bool sh = e.shadows && !db.lights.empty();
  const bool hl = sh && e.highlights;
  const int key = (sh ? 8 : 0) | (hl ? 4 : 0) | (e.reflection ? 2 : 0) | (e.refraction ? 1 : 0);
  switch (key) {
#define TRANSRAY_CASE(k)                                                             \
  case k:                                                                            \
    trace_with<R, ((k) & 8) != 0, ((k) & 4) != 0, ((k) & 2) != 0, ((k) & 1) != 0>( \
        db, cam, s, std::move(cover), f, st);                                        \
    break;
    TRANSRAY_CASE(0) TRANSRAY_CASE(1) TRANSRAY_CASE(2) TRANSRAY_CASE(3)
    TRANSRAY_CASE(8) TRANSRAY_CASE(9) TRANSRAY_CASE(10) TRANSRAY_CASE(11)
    TRANSRAY_CASE(12) TRANSRAY_CASE(13) TRANSRAY_CASE(14) TRANSRAY_CASE(15)
#undef TRANSRAY_CASE
    default: break;  // highlights without shadows cannot occur (hl implies sh)
  }
}

template <class R>
void render_native_typed(const scene::Scene& scene, const RenderSettings& settings, Film& film,
                         RenderReport& report) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Database<R> db = preprocess<R>(scene, preprocess_options(settings));
  const auto t1 = clock::now();
  timespec c1{}, c2{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const CameraFrame cam = CameraFrame::from_scene(scene.camera, film.layout().width, film.layout().height);
  // The eye coverage depends on the camera and the image: built per frame, in the trace.
  std::shared_ptr<const EyeCoverage> cover;
  if (settings.eye_coverage)
    cover = std::make_shared<const EyeCoverage>(EyeCoverage::build(db.grid, cam, film.layout()));
  report.eye_coverage_seconds = std::chrono::duration<double>(clock::now() - t1).count();
  trace_dispatch<R>(db, cam, settings, std::move(cover), report.effects, film, report.stats);
  const auto t2 = clock::now();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c2);
  report.trace_cpu_seconds = static_cast<double>(c2.tv_sec - c1.tv_sec) + 1e-9 * static_cast<double>(c2.tv_nsec - c1.tv_nsec);
  report.preprocess_seconds = std::chrono::duration<double>(t1 - t0).count();
  report.trace_seconds = std::chrono::duration<double>(t2 - t1).count();
  report.database = database_shape(db);
}

}  // namespace transray::render::detail
