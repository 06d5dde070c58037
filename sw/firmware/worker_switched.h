#pragma once
// A distributed worker on the switched network (ray_switch.h): the destination it asks
// the master for, and the frames it sends and takes over a crossbar connection.
#include <string>

#include "firmware/worker_lbu.h"
#include "firmware/worker_state.h"

namespace transray::fw::detail {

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

}  // namespace transray::fw::detail
