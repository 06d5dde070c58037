#pragma once
// The master's side of the load-balancing unit (docs/machine.md "Dynamic load
// balancing").  Every poll period the master has read each worker's LOAD (control.h:
// load, LBU transfers finished); lbu_sweep then
//   1. for every connected pair whose two transfers are both finished: commands another
//      transfer if the pair is still unbalanced, else removes the connection (C004
//      disconnect-pair on the crossbar's configuration link); both workers are free again;
//   2. pairs free workers, most loaded with least loaded, second with second, ..., while
//      the most loaded one's load exceeds lbu_min_load and lbu_disparity times the least
//      loaded one's (at least 1): C004 link-pair of their LBU ports, then "give up to k
//      rays" to the overloaded one and "take from g" to the other over the control bus,
//      k = min(lbu_max_transfer_rays, half the difference).  With LbuPairing::nearest
//      (lbu_pairing.h) the overloaded one, in the same order, takes instead the free
//      worker fewest grid hops away that it is unbalanced against (ties: the less
//      loaded); that search is charged to the master (cost::lbu_candidate), as are the
//      scan of the workers and the sort by load (cost::lbu_scan, cost::lbu_compare).
// A give that moved nothing (its taker had no room for the database, or the work had
// gone) ends the pairing at once, and that giver rests for a few sweeps.
// A worker is in at most one pair, so the pairs are disjoint, and a pair's link is never
// switched while a transfer may be on it (both transfers finished means both ends have
// done every input and output of the exchange).
#include <cstdint>
#include <vector>

#include "firmware/programs.h"

namespace transray::fw {

struct LbuMasterState {
  std::vector<int> partner;             // -1 free
  std::vector<std::uint32_t> rest;      // sweeps a worker is not paired as giver (its give was futile)
  std::vector<char> giver;              // in a pair: the overloaded side
  std::vector<std::uint32_t> commanded; // transfers commanded (compared mod 8 with LOAD)
  explicit LbuMasterState(int workers = 0)
      : partner(static_cast<std::size_t>(workers), -1), rest(static_cast<std::size_t>(workers), 0), giver(static_cast<std::size_t>(workers), 0),
        commanded(static_cast<std::size_t>(workers), 0) {}
};

// Whether o is overloaded against u by the spec's thresholds.
bool lbu_unbalanced(const MasterSpec& spec, std::uint32_t load_o, std::uint32_t load_u);

// A C004 command on the crossbar's configuration link, [op, port of a, port of b] (1 link
// pair, 6 disconnect pair), counted in stats; the LBU's and the switched network's
// (ray_switch.h) master both program the crossbar this way.
void crossbar_command(runtime::Context& ctx, const MasterSpec& spec, std::uint8_t op, int a, int b, MasterStats* stats);

// Whether a worker has finished every transfer the master commanded it: LOAD's counter of
// finished transfers (mod 8) has caught up with the commands.
inline bool transfers_done(std::uint32_t load_word, std::uint32_t commanded) {
  return load::lbu_done(load_word) == (commanded & 7u);
}

void lbu_sweep(runtime::Context& ctx, const MasterSpec& spec, const std::vector<std::uint32_t>& loads,
               LbuMasterState& state, MasterStats* stats);

}  // namespace transray::fw
