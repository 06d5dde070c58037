#pragma once
// A distributed worker's state, shared by its processes (worker_distributed.h), and the
// bookkeeping on it that more than one process does: applying a report to an owned
// slot, queueing an arriving frame, topping up the eye rays.
#include <algorithm>
#include <deque>
#include <memory>
#include <unordered_map>
#include <vector>

#include "firmware/credit.h"
#include "firmware/display_queue.h"
#include "firmware/frame_pool.h"
#include "firmware/lbu.h"
#include "firmware/programs.h"
#include "render/shadow_cache.h"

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
  render::ShadowCache* shadow_cache = nullptr;  // the worker's, or null (--shadow-cache off)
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
  // The compute process's shadow cache (--shadow-cache on; render/shadow_cache.h), here
  // so that the LBU's eviction can empty it.
  render::ShadowCache shadow_cache;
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

}  // namespace transray::fw::detail
