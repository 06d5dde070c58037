#pragma once
// The processor-farm worker program (the database duplicated on every worker, pixel
// work handed out by the master on demand); template bodies for programs.cpp.
#include <algorithm>
#include <memory>
#include <vector>

#include "firmware/costs.h"
#include "firmware/programs.h"
#include "firmware/worker_display.h"
#include "firmware/workspaces.h"
#include "render/eye_rays.h"

namespace transray::fw::detail {

template <class R>
struct FarmSink {
  static constexpr bool all_local = true;
  std::vector<render::RayMessage<R>>* stack;
  render::FixedRgb* acc;
  render::ShadowCache* shadow_cache;  // the worker's, or null (--shadow-cache off)
  bool local(std::int32_t) const { return true; }
  void forward(const render::RayMessage<R>&) {}
  void spawn(const render::RayMessage<R>& m) { stack->push_back(m); }
  void contribute(std::uint32_t, const rt::Vec3<R>& c) {
    *acc += render::to_fixed_rgb(static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z));
  }
};

template <class R>
struct FarmState {
  WorkerSpec spec;
  const SceneSetup<R>* setup;
  WorkerStats* stats;
  DisplayQueue for_display;
  // With a display: the farm process hands each finished slot over this channel to a
  // high-priority collector, which queues it for the display process.  The handover is a
  // rendezvous at the farm process's own time, so the display never hands out a slot
  // before its time (written straight into the queue, a slot was visible to a display
  // request taken in the farm process's run-ahead, up to a quantum early).
  runtime::Channel* finished = nullptr;
};

template <class R, class Fx>
void farm_process(runtime::Context& ctx, FarmState<R>& s) {
  ctx.set_precision(runtime::precision_of<R>());
  const SceneSetup<R>& set = *s.setup;
  const render::Database<R>& db = *set.full;
  if (s.stats->db_bytes) ctx.allocate(static_cast<std::size_t>(s.stats->db_bytes), runtime::Memory::external);
  accel::Mailbox mb(db.prim_count);
  render::ShadowCache cache(db.lights.size());  // kept across chunks, as a worker would
  std::vector<render::RayMessage<R>> stack;
  const runtime::Ticks period = runtime::ticks_of(s.spec.poll_seconds, ctx.priority());
  const std::uint32_t slots = set.layout.slot_count();
  const std::uint32_t chunk_slots = std::max<std::uint32_t>(1, s.spec.chunk_slots);
  std::uint32_t completed = 0;
  // The CPU time spent on the control registers since `cpu`, kept apart from the ray
  // work (WorkerStats::control_cpu_ps).
  auto control_since = [&](std::uint64_t cpu) { s.stats->control_cpu_ps += ctx.cpu_time_ps() - cpu; };
  std::uint64_t cpu = ctx.cpu_time_ps();
  s.spec.control->publish_load(ctx, 0);
  control_since(cpu);
  for (;;) {
    std::uint32_t word;
    cpu = ctx.cpu_time_ps();
    const bool commanded = s.spec.control->take_command(ctx, word);
    if (!commanded) ctx.wait_until(ctx.timer() + period);
    control_since(cpu);
    if (!commanded) continue;
    if (cmd::is_end(word)) {
      s.stats->ended = true;
      return;
    }
    if (cmd::op(word) != cmd::receive_work) continue;
    const std::uint32_t c = cmd::chunk_of(word);
    const std::uint32_t first = c * chunk_slots, last = std::min(slots, first + chunk_slots);
    for (std::uint32_t slot = first; slot < last; ++slot) {
      SlotValue v{slot, 0, {}};
      FarmSink<R> sink{&stack, &v.rgb, set.kernel.shadow_cache != render::ShadowCacheUse::off ? &cache : nullptr};
      for (std::uint32_t smp = 0; smp < set.samples; ++smp) {
        const render::RayStats before = s.stats->rays;
        s.stats->step_begins(ctx);
        render::RayMessage<R> eye = render::eye_ray<R>(set.camera, set.layout, slot, smp, set.seed);
        render::launch<R, Fx>(db, set.kernel, eye, sink, s.stats->rays);
        std::uint64_t steps = 0;
        while (!stack.empty()) {
          render::RayMessage<R> m = stack.back();
          stack.pop_back();
          render::process<R, Fx>(db, set.kernel, m, mb, sink, s.stats->rays);
          ++steps;
        }
        const std::uint64_t launched = s.stats->rays.total_rays() - before.total_rays();
        s.stats->spawned += launched;
        s.stats->terminated += launched;  // every ray of the tree ended on this worker
        s.stats->rays_processed += steps + 1;
        ++s.stats->eye_launched;
        ctx.charge(step_ops(s.stats->rays - before, 1));
        s.stats->step_ended(ctx);
      }
      if (s.finished) ctx.out(*s.finished, v);
      s.stats->finished.push_back(v);
      s.stats->last_slot_ps = ctx.now_ps();
      s.stats->finished_ps.push_back(s.stats->last_slot_ps);
      ++s.stats->finished_slots;
    }
    ++completed;
    ++s.stats->chunks;
    cpu = ctx.cpu_time_ps();
    s.spec.control->publish_load(ctx, completed & 0xFFFFu);
    control_since(cpu);
  }
}

template <class R, class Fx>
void start_farm(runtime::Processor& proc, const WorkerSpec& spec, const SceneSetup<R>& setup, WorkerStats* stats) {
  auto s = std::make_shared<FarmState<R>>();
  s->spec = spec;
  s->setup = &setup;
  s->stats = stats;
  s->for_display.configure(spec.display_reply, setup.layout);
  stats->db_bytes = setup.db_bytes[static_cast<std::size_t>(spec.id)];
  if (spec.display_in && spec.display_out) {
    s->finished = &proc.make_channel(spec.name + ".finished");
    proc.spawn(runtime::Priority::high, spec.name + ".collect", [s](runtime::Context& ctx) {
      for (;;) {
        SlotValue v;
        ctx.in(*s->finished, v);
        s->for_display.push(ctx, v);
      }
    }, workspace::small_server);
  }
  proc.spawn(runtime::Priority::low, spec.name + ".farm",
             [s](runtime::Context& ctx) { farm_process<R, Fx>(ctx, *s); },
             workspace::compute_with<R>(setup.kernel.shadow_cache, setup.full->lights.size()));
  spawn_display(proc, s);
}

}  // namespace transray::fw::detail
