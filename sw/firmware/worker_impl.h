#pragma once
// Worker programs (distributed and farm); template bodies for programs.cpp.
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
//            taker it installs the borrowed sub-regions and hands the work to the mux;
//   display  (high) answers the display transputer's requests for finished slots.
#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <unordered_map>

#include "firmware/costs.h"
#include "firmware/credit.h"
#include "firmware/display_queue.h"
#include "firmware/frame_pool.h"
#include "firmware/lbu.h"
#include "firmware/programs.h"
#include "firmware/workspaces.h"
#include "render/eye_rays.h"

namespace transray::fw::detail {

template <class R>
struct Work {
  std::uint8_t kind = 0;  // 0 ray, 1 eye (slot, sample), 2 stop
  std::uint8_t taken = 0; // came over the LBU link
  std::uint16_t owner = 0;  // eye: the slot's owner (where its reports go)
  std::int32_t bsub = -1;   // ray in a borrowed sub-region (lbu.h): that sub-region
  std::uint32_t slot = 0, sample = 0;
  RayBody<R> ray;
};

// The lbu process's requests to the mux (which owns the work queue).
template <class R>
struct LbuRequest {
  // give_frames / taken_frames: network = switched (ray_switch.h).
  enum Op : std::uint8_t { give, taken, returned, give_frames, taken_frames } op = give;
  std::uint32_t amount = 0;        // give: at most this many items; give_frames: the destination
  std::vector<Work<R>> items;      // give: filled by the mux; taken / returned: to queue
  std::vector<Frame> frames;       // give_frames: filled by the mux; taken_frames: arrived
};

template <class R>
struct Results {
  std::vector<Work<R>> local;
  std::vector<Frame> remote;
  std::vector<ReportBody> reports;  // for slots this worker owns
  void clear() {
    local.clear();
    remote.clear();
    reports.clear();
  }
};

// Sink of one kernel step on a worker: records what the step produced.
template <class R>
struct StepSink {
  static constexpr bool all_local = false;
  const accel::RegionMap* map = nullptr;
  int self = 0;
  const std::vector<char>* borrowed = nullptr;  // sub-regions held on loan (LBU)
  bool forwarded = false;
  render::RayMessage<R> fwd;
  std::vector<render::RayMessage<R>> children;
  render::FixedRgb rgb;
  bool any_rgb = false;
  bool local(std::int32_t s) const { return map->owns(self, s) || (borrowed && (*borrowed)[static_cast<std::size_t>(s)]); }
  void forward(const render::RayMessage<R>& m) {
    forwarded = true;
    fwd = m;
  }
  void spawn(const render::RayMessage<R>& m) { children.push_back(m); }
  void contribute(std::uint32_t, const rt::Vec3<R>& c) {
    rgb += render::to_fixed_rgb(static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z));
    any_rgb = true;
  }
  void reset() {
    forwarded = false;
    children.clear();
    rgb = {};
    any_rgb = false;
  }
};

template <class R>
struct WorkerState {
  WorkerSpec spec;
  const SceneSetup<R>* setup;
  WorkerStats* stats;
  const render::Database<R>* db;
  // mux state
  std::deque<Work<R>> work;
  FramePool pool{"worker", 0, true};  // frames in and out (frame_pool.h); outq holds numbers
  std::vector<std::deque<FramePool::Slot>> outq;
  std::vector<int> credit;           // class-0 credits of the router's input from us
  std::vector<int> owed[2];          // credits to return per port and class
  std::unordered_map<std::uint32_t, std::uint32_t> slot_index;
  std::vector<render::FixedRgb> film;
  std::vector<CreditSum> got;
  CreditSum target = 0;
  std::uint64_t unfinished = 0;
  std::size_t eye_next = 0;          // next (launched slot x sample) to launch
  std::size_t eye_total = 0;
  std::vector<char> eye_gone;        // given away over the LBU before it was launched
  std::uint64_t eye_left = 0;        // not launched and not given
  DisplayQueue for_display;
  // LBU: borrowed sub-regions (lbu.h), queued work in each, transfers finished
  std::unique_ptr<lbu::BorrowCache<R>> cache;
  std::vector<char> borrowed;
  std::vector<int> refs;
  std::uint32_t lbu_done = 0;
  bool lbu_empty_give = false;       // the last give moved nothing
  std::uint64_t lbu_clock = 0;       // LRU clock of the cache (kernel steps)
  // network = switched (ray_switch.h): frames waiting per destination worker, the
  // destinations with frames waiting in the order their queues filled (the first is what
  // this worker asks the master for), and since when each has waited (ps).
  std::vector<std::deque<FramePool::Slot>> to_worker;
  std::deque<int> asking;
  std::vector<std::uint64_t> waiting_since;
  // channels
  std::vector<runtime::Channel*> from_in, out_req, out_give;
  runtime::Channel *work_req = nullptr, *work_give = nullptr, *results = nullptr, *stop = nullptr;
  runtime::Channel *lbu_cmd = nullptr, *lbu_req = nullptr, *lbu_ack = nullptr;
  bool stopping = false;

  bool complete() const { return unfinished == 0; }
  std::uint64_t load() const { return work.size() + eye_left; }
  // The sub-region an item needs the database of, on this worker: a ray's current one,
  // an eye ray's entry sub-region when this worker owns it; -1 when none.
  std::int32_t item_sub(const Work<R>& w) const {
    const accel::CellTable& ct = setup->full->grid.cells;
    if (w.kind == 0) return ct.subregion_of(w.ray.msg.dda.cell);
    const std::int32_t e = setup->slot_entry_sub[w.slot];
    return e >= 0 && setup->regions->owns(spec.id, e) ? e : -1;
  }
  int port_index(Port p) const {
    for (std::size_t i = 0; i < spec.net.size(); ++i)
      if (spec.net[i].kind == p) return static_cast<int>(i);
    return -1;
  }
};

template <class R>
void apply_report(runtime::Context& ctx, WorkerState<R>& s, const ReportBody& r) {
  const std::uint64_t now_ps = ctx.now_ps();
  auto it = s.slot_index.find(r.slot);
  if (it == s.slot_index.end()) throw runtime::RuntimeError(s.spec.name + ": report for a slot it does not own");
  const std::uint32_t i = it->second;
  s.film[i] += r.rgb;
  s.got[i] += credit_units(r.credit_m, r.credit_exp);
  ++s.stats->reports_applied;
  if (r.credit_m == 0) throw runtime::RuntimeError(s.spec.name + ": a report without credit");
  if (s.got[i] == s.target) {
    --s.unfinished;
    SlotValue v{r.slot, 0, s.film[i]};
    if (s.spec.display_out) s.for_display.push(ctx, v);
    s.stats->finished.push_back(v);
    s.stats->finished_ps.push_back(now_ps);
    ++s.stats->finished_slots;
    s.stats->last_slot_ps = now_ps;
  } else if (s.got[i] > s.target) {
    throw runtime::RuntimeError(s.spec.name + ": slot " + std::to_string(r.slot) + " got more credit than it gave");
  }
}

template <class R>
void enqueue_frame(WorkerState<R>& s, const Frame& f, std::uint64_t now_ps) {
  if (s.spec.switched) {
    if (f.h.dest >= s.to_worker.size() || static_cast<int>(f.h.dest) == s.spec.id)
      throw runtime::RuntimeError(s.spec.name + ": a frame for worker " + std::to_string(f.h.dest) +
                                  " cannot go over the crossbar");
    auto& q = s.to_worker[f.h.dest];
    if (q.empty()) {
      s.asking.push_back(f.h.dest);
      s.waiting_since[f.h.dest] = now_ps;
    }
    const FramePool::Slot slot = s.pool.take();
    s.pool[slot] = f;
    q.push_back(slot);
    ++s.stats->frames_sent;
    return;
  }
  const Port p = injection_port(s.spec.routers, s.spec.at, f.h.dest);
  const int i = s.port_index(s.spec.routers == 0 ? Port::router_x : p);
  if (i < 0) throw runtime::RuntimeError(s.spec.name + ": no network port " + port_name(p));
  const FramePool::Slot slot = s.pool.take();
  s.pool[slot] = f;
  s.outq[static_cast<std::size_t>(i)].push_back(slot);
  ++s.stats->frames_sent;
}

template <class R>
void top_up_eyes(WorkerState<R>& s) {
  while (s.work.size() < static_cast<std::size_t>(s.spec.eye_threshold) && s.eye_next < s.eye_total) {
    if (s.eye_gone[s.eye_next]) {
      ++s.eye_next;
      continue;
    }
    Work<R> w;
    w.kind = 1;
    const std::size_t i = s.eye_next / s.setup->samples;
    w.slot = s.setup->launch_slots[static_cast<std::size_t>(s.spec.id)][i];
    w.owner = s.setup->slot_owner[w.slot];
    w.sample = static_cast<std::uint32_t>(s.eye_next % s.setup->samples);
    ++s.eye_next;
    --s.eye_left;
    s.work.push_back(w);
  }
}

// Giver: picks up to min(amount, load / 2) items to give, grouped by the sub-region whose
// database they need (items needing none first, then the largest groups), so few blocks
// carry many rays.  Rays come from the back of the queue, eye rays from the end of the
// not-yet-launched list.
template <class R>
void lbu_select(WorkerState<R>& s, std::uint32_t amount, std::vector<Work<R>>& out) {
  const std::uint64_t cap = std::min<std::uint64_t>(amount, s.load() / 2);
  if (cap == 0) return;
  struct Group {
    std::vector<std::size_t> queued, pending;  // work-queue positions, eye indices
  };
  std::map<std::int32_t, Group> groups;
  for (std::size_t i = s.work.size(); i-- > 0;) {
    const Work<R>& w = s.work[i];
    if (w.kind == 2 || w.bsub >= 0) continue;
    groups[s.item_sub(w)].queued.push_back(i);
  }
  const auto& launched = s.setup->launch_slots[static_cast<std::size_t>(s.spec.id)];
  Work<R> e;
  e.kind = 1;
  for (std::size_t i = s.eye_total; i-- > s.eye_next;) {
    if (s.eye_gone[i]) continue;
    e.slot = launched[i / s.setup->samples];
    groups[s.item_sub(e)].pending.push_back(i);
  }
  std::vector<std::pair<std::size_t, std::int32_t>> order;  // (-size, sub), sub -1 first
  for (const auto& g : groups)
    order.push_back({g.first < 0 ? 0 : ~(g.second.queued.size() + g.second.pending.size()), g.first});
  std::sort(order.begin(), order.end());
  std::vector<char> take(s.work.size(), 0);
  for (const auto& o : order) {
    const Group& g = groups[o.second];
    for (std::size_t i : g.queued) {
      if (out.size() >= cap) break;
      take[i] = 1;
      out.push_back(s.work[i]);
    }
    for (std::size_t i : g.pending) {
      if (out.size() >= cap) break;
      s.eye_gone[i] = 1;
      --s.eye_left;
      e.slot = launched[i / s.setup->samples];
      e.owner = s.setup->slot_owner[e.slot];
      e.sample = static_cast<std::uint32_t>(i % s.setup->samples);
      out.push_back(e);
    }
    if (out.size() >= cap) break;
  }
  std::deque<Work<R>> kept;
  for (std::size_t i = 0; i < s.work.size(); ++i)
    if (!take[i]) kept.push_back(s.work[i]);
  s.work.swap(kept);
}

// A frame from another worker (over the network or the crossbar): a ray to queue or a
// report to apply.
template <class R>
void take_frame(runtime::Context& ctx, WorkerState<R>& s, const Frame& f) {
  ++s.stats->frames_received;
  if (f.h.type == FrameType::ray) {
    Work<R> w;
    w.kind = 0;
    w.ray = f.get<RayBody<R>>();
    s.work.push_back(w);
  } else {
    apply_report(ctx, s, f.get<ReportBody>());
  }
}

// The mux's side of an LBU request (it owns the queue).
template <class R>
void lbu_serve(runtime::Context& ctx, WorkerState<R>& s, LbuRequest<R>& rq) {
  if (rq.op == LbuRequest<R>::give_frames) {  // switched: everything queued for one worker
    const std::size_t d = rq.amount;
    if (d >= s.to_worker.size())
      throw runtime::RuntimeError(s.spec.name + ": switched: told to give to worker " + std::to_string(d));
    // The master joins us to a worker we asked for, so its queue is not empty; the
    // return give of a connection both ways may find nothing (it then sends a count of 0).
    if (s.to_worker[d].empty()) return;
    for (FramePool::Slot slot : s.to_worker[d]) {
      rq.frames.push_back(s.pool[slot]);
      s.pool.give_back(slot);
    }
    s.to_worker[d].clear();
    s.asking.erase(std::find(s.asking.begin(), s.asking.end(), static_cast<int>(d)));  // there: the queue was not empty
    const std::uint64_t waited = ctx.now_ps() - s.waiting_since[d];
    ++s.stats->switched.waits;
    s.stats->switched.wait_ps_total += waited;
    s.stats->switched.wait_ps_max = std::max(s.stats->switched.wait_ps_max, waited);
    return;
  }
  if (rq.op == LbuRequest<R>::taken_frames) {
    for (const Frame& f : rq.frames) take_frame(ctx, s, f);
    return;
  }
  if (rq.op == LbuRequest<R>::give) {
    lbu_select(s, rq.amount, rq.items);
    return;
  }
  for (Work<R>& w : rq.items) {
    w.bsub = -1;
    if (w.kind == 0) {
      const std::int32_t sub = s.item_sub(w);
      if (!s.setup->regions->owns(s.spec.id, sub)) {
        if (s.borrowed.empty() || !s.borrowed[static_cast<std::size_t>(sub)])
          throw runtime::RuntimeError(s.spec.name + ": LBU ray for sub-region " + std::to_string(sub) +
                                      " it neither owns nor borrowed");
        w.bsub = sub;
        ++s.refs[static_cast<std::size_t>(sub)];
      }
    }
    s.work.push_back(w);
  }
}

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
  Results<R> res;
  const std::uint8_t want = 1;
  const int self = s.spec.id;
  for (;;) {
    ctx.out(*s.work_req, want);
    Work<R> w;
    ctx.in(*s.work_give, w);
    if (w.kind == 2) break;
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
    Results<R>* rp = &res;
    ctx.out(*s.results, rp);
  }
}

// network = switched: the destination this worker asks to be connected to, + 1 (0: no
// frame waits): the one whose queue filled first, or (fullest) the one with the most
// frames queued, the first of those in `asking`.  That scan is charged: about 12 cycles
// an entry (load it, index its queue's count, compare, jump; an estimate, like the
// firmware's other bookkeeping charges).
template <class R>
std::uint32_t switched_request(runtime::Context& ctx, const WorkerState<R>& s) {
  if (s.asking.empty()) return 0u;
  int pick = s.asking.front();
  if (s.spec.switched_request == SwitchedRequest::fullest) {
    for (int d : s.asking)
      if (s.to_worker[static_cast<std::size_t>(d)].size() > s.to_worker[static_cast<std::size_t>(pick)].size()) pick = d;
    ctx.charge_cycles(12 * s.asking.size());
  }
  return static_cast<std::uint32_t>(pick) + 1u;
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

// ---- LBU transfers (lbu.h) -------------------------------------------------------------

template <class R>
void lbu_call(runtime::Context& ctx, WorkerState<R>& s, LbuRequest<R>& rq) {
  LbuRequest<R>* p = &rq;
  ctx.out(*s.lbu_req, p);
  std::uint8_t ack;
  ctx.in(*s.lbu_ack, ack);
}

template <class R>
void lbu_send(runtime::Context& ctx, WorkerState<R>& s, lbu::Msg type, std::size_t count, const void* body,
              std::size_t bytes) {
  const lbu::Header h{type, static_cast<std::uint32_t>(count), static_cast<std::uint32_t>(bytes), 0};
  ctx.out(*s.spec.lbu_out, h);
  if (bytes) ctx.out(*s.spec.lbu_out, body, bytes);
  s.stats->lbu.link_bytes_out += sizeof h + bytes;
}

template <class R>
lbu::Header lbu_receive_header(runtime::Context& ctx, WorkerState<R>& s, lbu::Msg want, std::size_t entry) {
  lbu::Header h;
  ctx.in(*s.spec.lbu_in, h);
  s.stats->lbu.link_bytes_in += sizeof h + h.bytes;
  if (h.type != want || (entry && h.bytes != h.count * entry))
    throw runtime::RuntimeError(s.spec.name + ": LBU protocol: got message " +
                                std::to_string(static_cast<unsigned>(h.type)) + " with " + std::to_string(h.bytes) +
                                " bytes, expected message " + std::to_string(static_cast<unsigned>(want)));
  return h;
}

// Giver: the master has joined our LBU link to an underloaded worker's.
template <class R>
void lbu_give(runtime::Context& ctx, WorkerState<R>& s, std::uint32_t amount) {
  LbuWorkerStats& st = s.stats->lbu;
  ++st.gives;
  LbuRequest<R> rq;
  rq.op = LbuRequest<R>::give;
  rq.amount = amount;
  lbu_call(ctx, s, rq);
  // The offer: the sub-regions the work needs, each block serialised from our own
  // restricted database (which holds those sub-regions exactly as the native grid does).
  const render::Database<R>& own = s.setup->slices[static_cast<std::size_t>(s.spec.id)];
  std::vector<std::int32_t> subs;
  std::vector<std::int32_t> item_sub(rq.items.size());
  for (std::size_t i = 0; i < rq.items.size(); ++i) {
    item_sub[i] = s.item_sub(rq.items[i]);
    if (item_sub[i] >= 0 && std::find(subs.begin(), subs.end(), item_sub[i]) == subs.end()) subs.push_back(item_sub[i]);
  }
  std::vector<std::vector<std::uint8_t>> blocks;
  std::vector<lbu::OfferEntry> offer;
  std::uint64_t packed = 0;
  for (std::int32_t sub : subs) {
    blocks.push_back(lbu::serialise_subregion(own, sub));
    offer.push_back({sub, static_cast<std::uint32_t>(blocks.back().size())});
    packed += blocks.back().size();
  }
  ctx.charge_cycles(packed + 40 * subs.size());  // a block move per byte, plus the cell walk
  lbu_send(ctx, s, lbu::Msg::offer, offer.size(), offer.data(), offer.size() * sizeof(lbu::OfferEntry));
  const lbu::Header nh = lbu_receive_header(ctx, s, lbu::Msg::need, 1);
  if (nh.count != offer.size()) throw runtime::RuntimeError(s.spec.name + ": LBU need does not match the offer");
  std::vector<std::uint8_t> need(nh.count);
  if (nh.bytes) ctx.in(*s.spec.lbu_in, need.data(), nh.bytes);
  // Work whose sub-region the taker refused stays here.
  LbuRequest<R> back;
  back.op = LbuRequest<R>::returned;
  std::vector<RayBody<R>> rays;
  std::vector<lbu::EyeItem> eyes;
  for (std::size_t i = 0; i < rq.items.size(); ++i) {
    const Work<R>& w = rq.items[i];
    if (item_sub[i] >= 0) {
      const std::size_t k = static_cast<std::size_t>(std::find(subs.begin(), subs.end(), item_sub[i]) - subs.begin());
      if (need[k] == lbu::need_refused) {
        back.items.push_back(w);
        continue;
      }
    }
    if (w.kind == 0) rays.push_back(w.ray);
    else eyes.push_back({w.slot, w.sample, w.owner, 0});
  }
  if (!back.items.empty()) {
    st.returned += back.items.size();
    lbu_call(ctx, s, back);
  }
  for (std::size_t k = 0; k < subs.size(); ++k) {
    if (need[k] == lbu::need_refused) ++st.blocks_refused;
    if (need[k] != lbu::need_send) continue;
    lbu_send(ctx, s, lbu::Msg::block, 1, blocks[k].data(), blocks[k].size());
    ++st.blocks_sent;
    st.db_bytes_sent += blocks[k].size();
  }
  lbu_send(ctx, s, lbu::Msg::rays, rays.size(), rays.data(), rays.size() * sizeof(RayBody<R>));
  lbu_send(ctx, s, lbu::Msg::eyes, eyes.size(), eyes.data(), eyes.size() * sizeof(lbu::EyeItem));
  st.rays_given += rays.size();
  st.eyes_given += eyes.size();
  s.lbu_empty_give = rays.empty() && eyes.empty();
}

// Taker: receive the offer, say which blocks we need (evicting borrowed sub-regions no
// queued work uses while memory is short, refusing what still does not fit), install
// them, and queue the work.
template <class R>
void lbu_take(runtime::Context& ctx, WorkerState<R>& s, int giver) {
  (void)giver;
  LbuWorkerStats& st = s.stats->lbu;
  ++st.takes;
  const lbu::Header oh = lbu_receive_header(ctx, s, lbu::Msg::offer, sizeof(lbu::OfferEntry));
  std::vector<lbu::OfferEntry> offer(oh.count);
  if (oh.bytes) ctx.in(*s.spec.lbu_in, offer.data(), oh.bytes);
  const SceneSetup<R>& set = *s.setup;
  const std::int32_t nsub = set.full->grid.cells.subregion_count();
  if (!s.cache) {
    std::vector<char> mine(set.full->prim_count, 0);
    for (std::uint32_t p : held_primitives(*set.full, *set.regions, s.spec.id)) mine[p] = 1;
    s.cache = std::make_unique<lbu::BorrowCache<R>>(
        restrict_database(*set.full, *set.regions, s.spec.id, set.slice_images), std::move(mine), nsub);
    s.db = &s.cache->db;  // the same bytes as the restricted database until something is installed
  }
  lbu::BorrowCache<R>& cache = *s.cache;
  std::vector<std::int32_t> keep;
  for (const auto& e : offer) keep.push_back(e.sub);
  std::vector<std::uint8_t> need(offer.size(), lbu::need_held);
  std::uint64_t reserved = 0;
  for (std::size_t k = 0; k < offer.size(); ++k) {
    const std::int32_t sub = offer[k].sub;
    if (sub < 0 || sub >= nsub) throw runtime::RuntimeError(s.spec.name + ": LBU offer of a bad sub-region");
    if (set.regions->owns(s.spec.id, sub) || cache.held(sub)) {
      cache.touch(sub, ++s.lbu_clock);
      ++st.blocks_held;
      continue;
    }
    auto room = [&] {
      const runtime::MemoryUsage m = ctx.processor().memory(runtime::Memory::external);
      std::uint64_t r = m.capacity - std::min(m.capacity, m.used + reserved);
      if (s.spec.lbu_cache_bytes) {
        const std::uint64_t held = cache.bytes() + reserved;
        r = std::min(r, s.spec.lbu_cache_bytes - std::min(s.spec.lbu_cache_bytes, held));
      }
      return r;
    };
    while (room() < offer[k].bytes) {
      const std::int32_t v = cache.victim(s.refs, keep);
      if (v < 0) break;
      s.borrowed[static_cast<std::size_t>(v)] = 0;  // no ray may enter it from now on
      ctx.deallocate(cache.evict(v));
      ++st.evictions;
    }
    if (room() >= offer[k].bytes) {
      need[k] = lbu::need_send;
      reserved += offer[k].bytes;
    } else {
      need[k] = lbu::need_refused;
    }
  }
  lbu_send(ctx, s, lbu::Msg::need, need.size(), need.data(), need.size());
  std::vector<std::int32_t> installed;
  std::uint64_t got = 0;
  for (std::size_t k = 0; k < offer.size(); ++k) {
    if (need[k] != lbu::need_send) continue;
    const lbu::Header bh = lbu_receive_header(ctx, s, lbu::Msg::block, 0);
    if (bh.bytes != offer[k].bytes) throw runtime::RuntimeError(s.spec.name + ": LBU block size differs from the offer");
    void* mem = ctx.allocate(bh.bytes, runtime::Memory::external);  // the bytes live in our memory
    ctx.in(*s.spec.lbu_in, mem, bh.bytes);
    cache.install(mem, bh.bytes, ++s.lbu_clock, s.spec.name);
    installed.push_back(offer[k].sub);
    got += bh.bytes;
    ++st.blocks_received;
  }
  const std::size_t cells = cache.commit();
  ctx.charge_cycles(got + 8 * cells / std::max<std::size_t>(1, static_cast<std::size_t>(nsub)) * installed.size());
  // Only now (cell index rebuilt) may rays enter the new sub-regions.
  for (std::int32_t sub : installed) s.borrowed[static_cast<std::size_t>(sub)] = 1;
  st.db_bytes_received += got;
  st.cache_bytes_peak = std::max<std::uint64_t>(st.cache_bytes_peak, cache.bytes());
  const lbu::Header rh = lbu_receive_header(ctx, s, lbu::Msg::rays, sizeof(RayBody<R>));
  std::vector<RayBody<R>> rays(rh.count);
  if (rh.bytes) ctx.in(*s.spec.lbu_in, rays.data(), rh.bytes);
  const lbu::Header eh = lbu_receive_header(ctx, s, lbu::Msg::eyes, sizeof(lbu::EyeItem));
  std::vector<lbu::EyeItem> eyes(eh.count);
  if (eh.bytes) ctx.in(*s.spec.lbu_in, eyes.data(), eh.bytes);
  LbuRequest<R> rq;
  rq.op = LbuRequest<R>::taken;
  for (const auto& r : rays) {
    Work<R> w;
    w.kind = 0;
    w.taken = 1;
    w.ray = r;
    rq.items.push_back(w);
  }
  for (const auto& e : eyes) {
    Work<R> w;
    w.kind = 1;
    w.taken = 1;
    w.slot = e.slot;
    w.sample = e.sample;
    w.owner = e.owner;
    rq.items.push_back(w);
  }
  st.rays_taken += rays.size();
  st.eyes_taken += eyes.size();
  if (!rq.items.empty()) lbu_call(ctx, s, rq);
}

// ---- network = switched (ray_switch.h) -----------------------------------------------

// Sender: the master has joined our crossbar link to worker d's.  Everything queued for
// d goes: a header with the count, then each frame as on a network link (header and
// body in one output).  Also the return give of a connection both ways.
template <class R>
void switched_give(runtime::Context& ctx, WorkerState<R>& s, std::uint32_t d) {
  const std::uint64_t start_ps = ctx.now_ps();
  LbuRequest<R> rq;
  rq.op = LbuRequest<R>::give_frames;
  rq.amount = d;
  lbu_call(ctx, s, rq);
  const lbu::Header h{lbu::Msg::frames, static_cast<std::uint32_t>(rq.frames.size()), 0, 0};
  ctx.out(*s.spec.lbu_out, h);
  s.stats->switched.bytes_out += sizeof h;
  for (const Frame& f : rq.frames) {
    ctx.out(*s.spec.lbu_out, &f, f.wire_bytes());
    s.stats->switched.bytes_out += f.wire_bytes();
  }
  ++s.stats->switched.gives;
  s.stats->switched.frames_out += rq.frames.size();
  s.stats->switched.send_ps += ctx.now_ps() - start_ps;
}

// Receiver: frames from worker `from`, handed to the mux as if from the network.
template <class R>
void switched_take(runtime::Context& ctx, WorkerState<R>& s, std::uint32_t from) {
  lbu::Header h;
  ctx.in(*s.spec.lbu_in, h);
  if (h.type != lbu::Msg::frames)
    throw runtime::RuntimeError(s.spec.name + ": switched: expected frames from worker " + std::to_string(from) +
                                ", got message " + std::to_string(static_cast<unsigned>(h.type)));
  LbuRequest<R> rq;
  rq.op = LbuRequest<R>::taken_frames;
  rq.frames.resize(h.count);
  for (Frame& f : rq.frames) {
    ctx.in(*s.spec.lbu_in, f.h);
    if (f.h.bytes > max_body)
      throw runtime::RuntimeError(s.spec.name + ": switched: a frame body of " + std::to_string(f.h.bytes) + " bytes");
    if (f.h.bytes) ctx.in(*s.spec.lbu_in, f.body, f.h.bytes);
  }
  ++s.stats->switched.takes;
  s.stats->switched.frames_in += rq.frames.size();
  if (!rq.frames.empty()) lbu_call(ctx, s, rq);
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

// Answers the display: request = max slots wanted (u32); reply = count (u32) + values
// (display_queue.h: already in the reply's form).
inline void display_server(runtime::Context& ctx, runtime::Channel& in, runtime::Channel& out, DisplayQueue& q) {
  std::vector<std::uint8_t> bytes;
  for (;;) {
    std::uint32_t max;
    ctx.in(in, max);
    const std::uint32_t count = q.take(max, bytes);
    ctx.out(out, count);
    if (count) ctx.out(out, bytes.data(), bytes.size());
  }
}

// The display process of either program: it hands over the worker's finished slots
// (`for_display`, filled by the mux or the farm's collector) in the order they finished.
template <class State>
void spawn_display(runtime::Processor& proc, const std::shared_ptr<State>& s) {
  if (!s->spec.display_in || !s->spec.display_out) return;
  proc.spawn(runtime::Priority::high, s->spec.name + ".display", [s](runtime::Context& ctx) {
    display_server(ctx, *s->spec.display_in, *s->spec.display_out, s->for_display);
  }, workspace::small_server);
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
  for (std::size_t i = 0; i < n; ++i) {
    const SwitchPort p = s->spec.net[i];
    runtime::Channel *from = s->from_in[i], *req = s->out_req[i], *give = s->out_give[i];
    proc.spawn(runtime::Priority::high, spec.name + ".in." + port_name(p.kind),
               [p, from, s](runtime::Context& ctx) { link_input_process(ctx, *p.in, *from, s->pool); },
               workspace::link_port);
    proc.spawn(runtime::Priority::high, spec.name + ".out." + port_name(p.kind),
               [p, req, give, s](runtime::Context& ctx) { link_output_process(ctx, *p.out, *req, *give, s->pool); },
               workspace::link_port);
  }
  proc.spawn(runtime::Priority::high, spec.name + ".mux", [s](runtime::Context& ctx) {
    // The database lives in the worker's external memory.
    if (s->stats->db_bytes) ctx.allocate(static_cast<std::size_t>(s->stats->db_bytes), runtime::Memory::external);
    mux_process(ctx, *s);
  }, workspace::mux);
  proc.spawn(runtime::Priority::low, spec.name + ".compute",
             [s](runtime::Context& ctx) { compute_process<R, Fx>(ctx, *s); }, workspace::compute<R>);
  if (spec.control)
    proc.spawn(runtime::Priority::high, spec.name + ".control",
               [s](runtime::Context& ctx) { control_process(ctx, *s); }, workspace::control);
  if (spec.lbu_in && spec.lbu_out)
    proc.spawn(runtime::Priority::high, spec.name + ".lbu", [s](runtime::Context& ctx) { lbu_process(ctx, *s); },
               workspace::lbu);
  spawn_display(proc, s);
}

// ---- processor farm --------------------------------------------------------------------

template <class R>
struct FarmSink {
  static constexpr bool all_local = true;
  std::vector<render::RayMessage<R>>* stack;
  render::FixedRgb* acc;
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
  std::vector<render::RayMessage<R>> stack;
  const runtime::Ticks period = runtime::ticks_of(s.spec.poll_seconds, ctx.priority());
  const std::uint32_t slots = set.layout.slot_count();
  const std::uint32_t chunk_slots = std::max<std::uint32_t>(1, s.spec.chunk_slots);
  std::uint32_t completed = 0;
  s.spec.control->publish_load(ctx, 0);
  for (;;) {
    std::uint32_t word;
    if (!s.spec.control->take_command(ctx, word)) {
      ctx.wait_until(ctx.timer() + period);
      continue;
    }
    if (cmd::is_end(word)) {
      s.stats->ended = true;
      return;
    }
    if (cmd::op(word) != cmd::receive_work) continue;
    const std::uint32_t c = cmd::chunk_of(word);
    const std::uint32_t first = c * chunk_slots, last = std::min(slots, first + chunk_slots);
    for (std::uint32_t slot = first; slot < last; ++slot) {
      SlotValue v{slot, 0, {}};
      FarmSink<R> sink{&stack, &v.rgb};
      for (std::uint32_t smp = 0; smp < set.samples; ++smp) {
        const render::RayStats before = s.stats->rays;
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
      }
      if (s.finished) ctx.out(*s.finished, v);
      s.stats->finished.push_back(v);
      s.stats->last_slot_ps = ctx.now_ps();
      s.stats->finished_ps.push_back(s.stats->last_slot_ps);
      ++s.stats->finished_slots;
    }
    ++completed;
    ++s.stats->chunks;
    s.spec.control->publish_load(ctx, completed & 0xFFFFu);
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
             [s](runtime::Context& ctx) { farm_process<R, Fx>(ctx, *s); }, workspace::compute<R>);
  spawn_display(proc, s);
}

}  // namespace transray::fw::detail
