#pragma once
// A distributed worker's side of the load-balancing unit (lbu.h, lbu_master.h): the
// mux's choice of the work to give and its answers to the lbu process's requests (the
// switched network's frames too: the mux owns every queue), and the lbu process's give
// and take over the LBU link.
#include <algorithm>
#include <map>
#include <vector>

#include "firmware/lbu.h"
#include "firmware/worker_state.h"

namespace transray::fw::detail {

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
      s.shadow_cache.clear();  // it may name a primitive of the evicted sub-region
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

}  // namespace transray::fw::detail
