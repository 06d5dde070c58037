#pragma once
// The distributed worker program; template bodies for programs.cpp.
//
// Distributed worker processes (docs/machine.md "Worker"):
//   mux      (high) owns the work queue, the outgoing network queues and credits, and the
//            owned slots' film and credit; ALTs over network input, compute results,
//            compute's work requests, output requests and the stop signal;
//   compute  (low)  takes one work item (a ray, or "launch the eye ray of slot s"),
//            runs the kernel on the worker's restricted database and hands back what it
//            produced: rays for local sub-regions, frames for other workers, reports;
//   in/out   (high) one pair per network link (switch.h);
//   control  (high) publishes LOAD every poll period and takes COMMANDs (end of frame,
//            LBU give / take, handed to the lbu process);
//   lbu      (high) the LBU transfers on the worker's LBU link (lbu.h): as giver it takes
//            work from the mux and sends it with the database of its sub-regions; as
//            taker it installs the borrowed sub-regions and hands the work to the mux
//            (worker_lbu.h); on the switched network, the frames it sends and takes
//            over crossbar connections (worker_switched.h);
//   display  (high) answers the display transputer's requests for finished slots.
#include <algorithm>
#include <memory>
#include <vector>

#include "firmware/costs.h"
#include "firmware/port_processes.h"
#include "firmware/programs.h"
#include "firmware/worker_display.h"
#include "firmware/worker_lbu.h"
#include "firmware/worker_state.h"
#include "firmware/worker_switched.h"
#include "firmware/workspaces.h"
#include "render/eye_rays.h"

namespace transray::fw::detail {

template <class R>
void mux_process(runtime::Context& ctx, WorkerState<R>& s) {
  const std::size_t n = s.spec.net.size();
  std::vector<runtime::Guard> g;
  for (;;) {
    top_up_eyes(s);
    s.stats->max_queue = std::max<std::uint64_t>(s.stats->max_queue, s.work.size());
    g.clear();
    for (std::size_t i = 0; i < n; ++i) g.push_back(runtime::Guard::input(*s.from_in[i]));
    g.push_back(runtime::Guard::input(*s.results));
    g.push_back(runtime::Guard::input(*s.stop));
    g.push_back(runtime::Guard::input(*s.lbu_req));
    g.push_back(runtime::Guard::input(*s.work_req, !s.work.empty() || s.stopping));
    for (std::size_t i = 0; i < n; ++i) {
      const bool ready = credit_frame_due(s.owed[0][i], s.owed[1][i], credit_batch(s.spec.buffers_per_class)) ||
                         (!s.outq[i].empty() && s.credit[i] > 0);
      g.push_back(runtime::Guard::input(*s.out_req[i], ready));
    }
    const std::size_t k = ctx.alt(g.data(), g.size());
    if (k < n) {  // a frame from the network
      FramePool::Slot slot;
      ctx.in(*s.from_in[k], slot);
      const Frame& f = s.pool[slot];
      // The router's input from us has class-0 buffers only (injection is class 0).
      s.credit[k] += credit_count(f.h, 0);
      if (f.h.type == FrameType::credit) {
        s.pool.give_back(slot);
        continue;
      }
      ++s.owed[f.h.cls & 1][k];  // we always consume: the buffer is free at once
      take_frame(ctx, s, f);
      s.pool.give_back(slot);
    } else if (k == n) {  // results of a kernel step
      Results<R>* r;
      ctx.in(*s.results, r);
      for (auto& w : r->local) s.work.push_back(w);
      const std::uint64_t now = ctx.now_ps();
      for (auto& f : r->remote) enqueue_frame(s, f, now);
      for (auto& rep : r->reports) apply_report(ctx, s, rep);
    } else if (k == n + 1) {  // end of frame
      std::uint8_t b;
      ctx.in(*s.stop, b);
      s.stopping = true;
    } else if (k == n + 2) {  // the lbu process: give, or queue taken / returned work
      LbuRequest<R>* rq;
      ctx.in(*s.lbu_req, rq);
      lbu_serve(ctx, s, *rq);
      const std::uint8_t ack = 1;
      ctx.out(*s.lbu_ack, ack);
    } else if (k == n + 3) {  // compute wants work
      std::uint8_t b;
      ctx.in(*s.work_req, b);
      if (s.stopping && s.work.empty()) {
        Work<R> w;
        w.kind = 2;
        ctx.out(*s.work_give, w);
        return;
      }
      Work<R> w = s.work.front();
      s.work.pop_front();
      ctx.out(*s.work_give, w);
    } else {  // an output process wants a frame
      const std::size_t j = k - n - 4;
      std::uint8_t b;
      ctx.in(*s.out_req[j], b);
      FramePool::Slot slot;
      if (!s.outq[j].empty() && s.credit[j] > 0) {
        slot = s.outq[j].front();
        s.outq[j].pop_front();
        --s.credit[j];
        attach_credits(s.owed[0][j], s.owed[1][j], s.pool[slot].h);  // the credit rides along
      } else {
        slot = s.pool.take();
        take_credit_frame(s.owed[0][j], s.owed[1][j], s.pool[slot]);  // `ready`: a credit frame is due
      }
      ctx.out(*s.out_give[j], slot);
    }
  }
}

template <class R, class Fx>
void compute_process(runtime::Context& ctx, WorkerState<R>& s) {
  ctx.set_precision(runtime::precision_of<R>());
  const SceneSetup<R>& set = *s.setup;
  accel::Mailbox mb(s.db->prim_count);
  StepSink<R> sink;
  sink.map = set.regions.get();
  sink.self = s.spec.id;
  sink.borrowed = &s.borrowed;
  if (set.kernel.shadow_cache != render::ShadowCacheUse::off) {
    s.shadow_cache = render::ShadowCache(s.db->lights.size());
    sink.shadow_cache = &s.shadow_cache;
  }
  Results<R> res;
  const std::uint8_t want = 1;
  const int self = s.spec.id;
  for (;;) {
    ctx.out(*s.work_req, want);
    Work<R> w;
    ctx.in(*s.work_give, w);
    if (w.kind == 2) break;
    s.stats->step_begins(ctx);
    // Re-read every step: the lbu process may have switched to the borrowing copy.
    const render::Database<R>& db = *s.db;
    sink.reset();
    res.clear();
    const render::RayStats before = s.stats->rays;
    RayBody<R> parent;
    bool processed = false;
    if (w.kind == 1) {
      parent.msg = render::eye_ray<R>(set.camera, set.layout, w.slot, w.sample, set.seed);
      parent.owner = w.owner;  // this worker, or the giver of an LBU eye ray
      parent.credit_exp = 0;
      render::launch<R, Fx>(db, set.kernel, parent.msg, sink, s.stats->rays);
      ++s.stats->eye_launched;
    } else {
      parent = w.ray;
      render::process<R, Fx>(db, set.kernel, parent.msg, mb, sink, s.stats->rays);
      processed = true;
    }
    ++s.stats->rays_processed;
    const render::RayStats& after = s.stats->rays;
    const std::uint64_t launched = after.total_rays() - before.total_rays();
    s.stats->spawned += launched;
    s.stats->terminated += launched - sink.children.size();
    auto send_ray = [&](const RayBody<R>& b) {
      const std::int32_t sub = db.grid.cells.subregion_of(b.msg.dda.cell);
      if (set.regions->owns(self, sub)) {
        Work<R> lw;
        lw.kind = 0;
        lw.ray = b;
        res.local.push_back(lw);
      } else if (s.borrowed[static_cast<std::size_t>(sub)]) {
        // Stays in a sub-region borrowed over the LBU: traced here too.
        Work<R> lw;
        lw.kind = 0;
        lw.bsub = sub;
        lw.ray = b;
        ++s.refs[static_cast<std::size_t>(sub)];
        res.local.push_back(lw);
      } else {
        Frame f;
        f.h = FrameHeader{};
        f.h.type = FrameType::ray;
        f.h.dest = static_cast<std::uint16_t>(set.regions->nearest_owner(sub, self));
        f.put(b);
        res.remote.push_back(f);
      }
    };
    if (sink.forwarded) {
      // Still travelling: same credit, next sub-region elsewhere.
      RayBody<R> b = parent;
      b.msg = sink.fwd;
      ++s.stats->forwarded;
      send_ray(b);
    } else {
      // An eye ray that entered the grid is its own only "child": it travels on.
      const bool eye_in_grid =
          w.kind == 1 && sink.children.size() == 1 && sink.children[0].kind == render::RayKind::eye;
      if (eye_in_grid) {
        RayBody<R> b = parent;
        b.msg = sink.children[0];
        send_ray(b);
        if (sink.any_rgb) throw runtime::RuntimeError("eye launch contributed and entered the grid");
      } else {
        if (processed) ++s.stats->terminated;
        const CreditSplit cs = split_credit(parent.credit_exp, static_cast<std::uint32_t>(sink.children.size()), sink.any_rgb);
        for (const auto& c : sink.children) {
          RayBody<R> b;
          b.msg = c;
          b.owner = parent.owner;
          b.credit_exp = static_cast<std::uint8_t>(cs.child_exp);
          send_ray(b);
        }
        if (cs.m_back > 0 || sink.any_rgb) {
          ReportBody r;
          r.rgb = sink.rgb;
          r.slot = parent.msg.slot;
          r.credit_m = static_cast<std::uint16_t>(cs.m_back);
          r.credit_exp = static_cast<std::uint8_t>(cs.back_exp);
          if (parent.owner == self) {
            res.reports.push_back(r);
          } else {
            Frame f;
            f.h = FrameHeader{};
            f.h.type = FrameType::report;
            f.h.dest = parent.owner;
            f.put(r);
            res.remote.push_back(f);
            ++s.stats->reports_sent;
          }
        }
      }
    }
    if (w.bsub >= 0) {
      --s.refs[static_cast<std::size_t>(w.bsub)];
      ++s.stats->lbu.borrowed_steps;
      s.cache->touch(w.bsub, ++s.lbu_clock);
    }
    // Price the step: the kernel's work plus packing what it produced.
    ctx.charge(step_ops(after - before, w.kind == 1 ? 1 : 0));
    s.stats->step_ended(ctx);
    Results<R>* rp = &res;
    ctx.out(*s.results, rp);
  }
}

template <class R>
void control_process(runtime::Context& ctx, WorkerState<R>& s) {
  const runtime::Ticks period = runtime::ticks_of(s.spec.poll_seconds, ctx.priority());
  for (;;) {
    // Switched, the load field is the request instead: the destination + 1 (0: none)
    // whose frames have waited longest (ray_switch.h); the LBU is off then.
    const std::uint64_t field = s.spec.switched ? switched_request(ctx, s) : s.load();
    s.spec.control->publish_load(ctx, load::distributed(s.complete(), field, s.lbu_done, s.lbu_empty_give));
    std::uint32_t word;
    while (s.spec.control->take_command(ctx, word)) {
      if (cmd::is_end(word)) {
        const std::uint8_t b = 1;
        ctx.out(*s.stop, b);
        s.stats->ended = true;
        return;
      }
      const std::uint8_t op = cmd::op(word);
      if ((op == cmd::send_work || op == cmd::receive_work) && s.spec.lbu_in) {
        // The master commands one transfer at a time and waits for lbu_done: the lbu
        // process is idle and takes this at once.
        ctx.out(*s.lbu_cmd, word);
      }
    }
    ctx.wait_until(ctx.timer() + period);
  }
}

template <class R>
void lbu_process(runtime::Context& ctx, WorkerState<R>& s) {
  for (;;) {
    std::uint32_t word;
    ctx.in(*s.lbu_cmd, word);
    if (s.spec.switched) {
      if (cmd::op(word) == cmd::send_work) switched_give(ctx, s, cmd::arg(word));
      else switched_take(ctx, s, cmd::arg(word));
    } else if (cmd::op(word) == cmd::send_work) {
      lbu_give(ctx, s, cmd::arg(word));
    } else {
      lbu_take(ctx, s, cmd::arg(word));
    }
    ++s.lbu_done;  // published with the next LOAD: the master sees this transfer over
  }
}

template <class R, class Fx>
void start_distributed(runtime::Processor& proc, const WorkerSpec& spec, const SceneSetup<R>& setup,
                       WorkerStats* stats, SwitchStats* local_switch_stats) {
  auto s = std::make_shared<WorkerState<R>>();
  s->spec = spec;
  s->setup = &setup;
  s->stats = stats;
  s->for_display.configure(spec.display_reply, setup.layout);
  s->db = &setup.slices[static_cast<std::size_t>(spec.id)];
  stats->db_bytes = setup.db_bytes[static_cast<std::size_t>(spec.id)];
  const auto& owned = setup.owned_slots[static_cast<std::size_t>(spec.id)];
  for (std::uint32_t i = 0; i < owned.size(); ++i) s->slot_index[owned[i]] = i;
  s->film.assign(owned.size(), {});
  s->got.assign(owned.size(), 0);
  s->target = slot_credit(setup.samples);
  s->unfinished = owned.size();
  s->eye_total = setup.launch_slots[static_cast<std::size_t>(spec.id)].size() * setup.samples;
  s->eye_gone.assign(s->eye_total, 0);
  s->eye_left = s->eye_total;
  const std::int32_t nsub = setup.full->grid.cells.subregion_count();
  s->borrowed.assign(static_cast<std::size_t>(nsub), 0);
  s->refs.assign(static_cast<std::size_t>(nsub), 0);
  stats->owned_slots = owned.size();
  if (spec.switched) {
    s->to_worker.resize(static_cast<std::size_t>(spec.workers));
    s->waiting_since.assign(static_cast<std::size_t>(spec.workers), 0);
  }
  // routers == 0: run a switch on this worker; the mux talks to it over soft channels
  // (not with network = switched: there is no ray network at all).
  if (spec.routers == 0 && !spec.switched) {
    SwitchSpec sw;
    sw.name = spec.name + ".sw";
    sw.role = Role::router;
    sw.at = spec.at;
    sw.buffers_per_class = spec.buffers_per_class;
    runtime::Channel& to_sw = proc.make_channel(spec.name + ".to_sw");
    runtime::Channel& from_sw = proc.make_channel(spec.name + ".from_sw");
    sw.ports.push_back({Port::worker, &from_sw, &to_sw});
    for (const auto& p : spec.net) sw.ports.push_back(p);
    start_switch(proc, sw, local_switch_stats);
    s->spec.net = {{Port::router_x, &to_sw, &from_sw}};
  }
  const std::size_t n = s->spec.net.size();
  s->outq.resize(n);
  s->credit.assign(n, spec.buffers_per_class);
  s->owed[0].assign(n, 0);
  s->owed[1].assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string pn = port_name(s->spec.net[i].kind);
    s->from_in.push_back(&proc.make_channel(spec.name + ".from." + pn));
    s->out_req.push_back(&proc.make_channel(spec.name + ".req." + pn));
    s->out_give.push_back(&proc.make_channel(spec.name + ".give." + pn));
  }
  s->work_req = &proc.make_channel(spec.name + ".work_req");
  s->work_give = &proc.make_channel(spec.name + ".work_give");
  s->results = &proc.make_channel(spec.name + ".results");
  s->stop = &proc.make_channel(spec.name + ".stop");
  s->lbu_cmd = &proc.make_channel(spec.name + ".lbu_cmd");
  s->lbu_req = &proc.make_channel(spec.name + ".lbu_req");
  s->lbu_ack = &proc.make_channel(spec.name + ".lbu_ack");
  for (std::size_t i = 0; i < n; ++i)
    spawn_port_processes(proc, spec.name, s->spec.net[i], s->from_in[i], s->out_req[i], s->out_give[i], s);
  proc.spawn(runtime::Priority::high, spec.name + ".mux", [s](runtime::Context& ctx) {
    // The database lives in the worker's external memory.
    if (s->stats->db_bytes) ctx.allocate(static_cast<std::size_t>(s->stats->db_bytes), runtime::Memory::external);
    mux_process(ctx, *s);
  }, workspace::mux);
  proc.spawn(runtime::Priority::low, spec.name + ".compute",
             [s](runtime::Context& ctx) { compute_process<R, Fx>(ctx, *s); },
             workspace::compute_with<R>(setup.kernel.shadow_cache, setup.full->lights.size()));
  if (spec.control)
    proc.spawn(runtime::Priority::high, spec.name + ".control",
               [s](runtime::Context& ctx) { control_process(ctx, *s); }, workspace::control);
  if (spec.lbu_in && spec.lbu_out)
    proc.spawn(runtime::Priority::high, spec.name + ".lbu", [s](runtime::Context& ctx) { lbu_process(ctx, *s); },
               workspace::lbu);
  spawn_display(proc, s);
}

}  // namespace transray::fw::detail
