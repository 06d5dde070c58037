#pragma once
// network = switched: rays by reconfiguration, the scheme the seed considered first and
// rejected ("partially reconfigure the network of transputers for each communication.
// A direct connection is temporarily established between the source and destination
// processors and as soon as the ray is transmitted the connection may be removed ...
// this method leads to a bottleneck in the command of the switch", docs/machine.md
// "Rays by reconfiguration").  There is no router network: every worker's one crossbar
// link is its only way to the others.
//
// A worker queues each frame (ray or report) by its destination worker and asks, in its
// LOAD register's load field, for the destination whose frames have waited longest
// (destination + 1; 0: nothing waits; worker_switched.h switched_request).  Every sweep the
// master, after reading every LOAD:
//   1. removes each connection whose two transfers are both finished (C004
//      disconnect-pair): sender and destination are free again;
//   2. takes the requests in turn, from a first requester that moves on by one each
//      sweep, and joins each requester whose destination is free and not already
//      joined (C004 link-pair of their crossbar ports; a request that finds either end
//      in a connection waits for a later sweep, counted as busy);
//   3. after the new paths settle, tells each destination "take from s" and each
//      requester "give to d" over the control bus; the requester then sends everything
//      queued for d (header, then the frames as on a network link).  With both_ways
//      (switched.both_ways) the destination is also told "then give to s" and the
//      requester "then take from d": the path is a link pair, so what d holds for s goes
//      back over it, possibly nothing (a header with a count of 0).
// A worker is in at most one connection, so connections are disjoint and each is used
// once, one way or one way and back; the frame's end is the LBU's: every LOAD complete.
#include <cstdint>
#include <vector>

#include "firmware/programs.h"

namespace transray::fw {

struct SwitchedMasterState {
  std::vector<int> partner;              // -1 free
  std::vector<char> sender;              // in a connection: the requesting side
  std::vector<std::uint32_t> commanded;  // transfers commanded (compared mod 8 with LOAD)
  std::vector<std::uint64_t> joined_ps;  // a requester's connection: when it was commanded
  int first = 0;                         // the requester looked at first next sweep
  explicit SwitchedMasterState(int workers = 0)
      : partner(static_cast<std::size_t>(workers), -1), sender(static_cast<std::size_t>(workers), 0),
        commanded(static_cast<std::size_t>(workers), 0), joined_ps(static_cast<std::size_t>(workers), 0) {}
};

void switched_sweep(runtime::Context& ctx, const MasterSpec& spec, const std::vector<std::uint32_t>& loads,
                    SwitchedMasterState& state, MasterStats* stats);

// At the frame's end: the connections still made are logged as held until `end_ps`.
void switched_close(const SwitchedMasterState& state, std::uint64_t end_ps, MasterStats* stats);

}  // namespace transray::fw
