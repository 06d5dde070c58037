#include "firmware/programs.h"

#include <algorithm>

#include "firmware/costs.h"
#include "firmware/lbu_master.h"
#include "firmware/ray_switch.h"
#include "firmware/worker_distributed.h"
#include "firmware/worker_farm.h"

namespace transray::fw {

namespace {
template <class R, bool S, bool H, bool Rf, bool Rr>
void start_with(runtime::Processor& proc, const WorkerSpec& spec, const SceneSetup<R>& setup,
                WorkerStats* stats, SwitchStats* sw) {
  using Fx = render::Effects<S, H, Rf, Rr>;
  if (setup.strategy == Strategy::farm)
    detail::start_farm<R, Fx>(proc, spec, setup, stats);
  else
    detail::start_distributed<R, Fx>(proc, spec, setup, stats, sw);
}

}  // namespace

template <class R>
void start_worker(runtime::Processor& proc, const WorkerSpec& spec, const SceneSetup<R>& setup,
                  WorkerStats* stats, SwitchStats* local_switch_stats) {
  switch (setup.fx_key) {
#define TRANSRAY_FW_CASE(k)                                                                        \
  case k:                                                                                          \
    start_with<R, ((k) & 8) != 0, ((k) & 4) != 0, ((k) & 2) != 0, ((k) & 1) != 0>(proc, spec, setup, \
                                                                                  stats,            \
                                                                                  local_switch_stats); \
    break;
    TRANSRAY_FW_CASE(0) TRANSRAY_FW_CASE(1) TRANSRAY_FW_CASE(2) TRANSRAY_FW_CASE(3)
    TRANSRAY_FW_CASE(8) TRANSRAY_FW_CASE(9) TRANSRAY_FW_CASE(10) TRANSRAY_FW_CASE(11)
    TRANSRAY_FW_CASE(12) TRANSRAY_FW_CASE(13) TRANSRAY_FW_CASE(14) TRANSRAY_FW_CASE(15)
#undef TRANSRAY_FW_CASE
    default:
      throw runtime::RuntimeError("start_worker: impossible effects key " + std::to_string(setup.fx_key));
  }
}

template void start_worker(runtime::Processor&, const WorkerSpec&, const SceneSetup<float>&, WorkerStats*,
                           SwitchStats*);
template void start_worker(runtime::Processor&, const WorkerSpec&, const SceneSetup<double>&, WorkerStats*,
                           SwitchStats*);

void start_router(runtime::Processor& proc, const SwitchSpec& spec, SwitchStats* stats) {
  start_switch(proc, spec, stats);
}

// ---- master -----------------------------------------------------------------------------

namespace {

void distributed_master(runtime::Context& ctx, const MasterSpec& spec, MasterStats* st) {
  ControlBus& bus = *spec.bus;
  const runtime::Ticks period = runtime::ticks_of(spec.poll_seconds, ctx.priority());
  const bool balance = spec.lbu_config != nullptr && bus.workers() >= 2;
  const bool switched = balance && spec.switched;  // the crossbar carries rays instead (ray_switch.h)
  LbuMasterState lbu(bus.workers());
  SwitchedMasterState connections(bus.workers());
  std::vector<std::uint32_t> loads(static_cast<std::size_t>(bus.workers()));
  for (;;) {
    bool all = true;
    for (int w = 0; w < bus.workers(); ++w) {
      loads[static_cast<std::size_t>(w)] = bus.read_load(ctx, w);
      if (!load::complete(loads[static_cast<std::size_t>(w)])) all = false;
    }
    ctx.charge(cost::master_poll * static_cast<std::uint64_t>(bus.workers()));
    ++st->sweeps;
    if (all) break;
    if (switched)
      switched_sweep(ctx, spec, loads, connections, st);
    else if (balance)
      lbu_sweep(ctx, spec, loads, lbu, st);
    ctx.wait_until(ctx.timer() + period);
  }
  // Every slot's credit is back: no ray is left anywhere (credit.h).
  st->end_ps = ctx.now_ps();
  if (switched) switched_close(connections, st->end_ps, st);
  for (int w = 0; w < bus.workers(); ++w) bus.write_command(ctx, w, cmd::end());
  st->finished_ps = ctx.now_ps();
  st->finished = true;
}

void farm_master(runtime::Context& ctx, const MasterSpec& spec, MasterStats* st) {
  ControlBus& bus = *spec.bus;
  const int n = bus.workers();
  const std::uint32_t chunk = std::max<std::uint32_t>(1, spec.chunk_slots);
  const std::uint32_t chunks = (spec.slot_count + chunk - 1) / chunk;
  std::uint32_t next = 0;
  std::vector<std::uint64_t> assigned(static_cast<std::size_t>(n), 0), done(static_cast<std::size_t>(n), 0);
  std::vector<std::uint32_t> last(static_cast<std::size_t>(n), 0);
  const runtime::Ticks period = runtime::ticks_of(spec.poll_seconds, ctx.priority());
  for (;;) {
    bool idle = true;
    for (int w = 0; w < n; ++w) {
      const std::size_t i = static_cast<std::size_t>(w);
      const std::uint32_t l = bus.read_load(ctx, w) & 0xFFFFu;
      done[i] += (l - last[i]) & 0xFFFFu;
      last[i] = l;
      while (assigned[i] - done[i] < static_cast<std::uint64_t>(spec.chunks_ahead) && next < chunks) {
        bus.write_command(ctx, w, cmd::chunk(next++));
        ++assigned[i];
        ++st->chunks_assigned;
      }
      if (assigned[i] != done[i]) idle = false;
    }
    ctx.charge(cost::master_poll * static_cast<std::uint64_t>(n));
    ++st->sweeps;
    if (next == chunks && idle) break;
    ctx.wait_until(ctx.timer() + period);
  }
  st->end_ps = ctx.now_ps();
  for (int w = 0; w < n; ++w) bus.write_command(ctx, w, cmd::end());
  st->finished_ps = ctx.now_ps();
  st->finished = true;
}

}  // namespace

void start_master(runtime::Processor& proc, const MasterSpec& spec, MasterStats* stats) {
  proc.spawn(runtime::Priority::high, spec.name + ".lbu", [spec, stats](runtime::Context& ctx) {
    if (spec.strategy == Strategy::farm)
      farm_master(ctx, spec, stats);
    else
      distributed_master(ctx, spec, stats);
  }, workspace::control);
}

}  // namespace transray::fw
