#include "firmware/lbu_master.h"

#include <algorithm>

#include "firmware/costs.h"

namespace transray::fw {

bool lbu_unbalanced(const MasterSpec& spec, std::uint32_t load_o, std::uint32_t load_u) {
  return load_o > spec.lbu_min_load &&
         static_cast<double>(load_o) >= spec.lbu_disparity * static_cast<double>(std::max<std::uint32_t>(1, load_u));
}

void crossbar_command(runtime::Context& ctx, const MasterSpec& spec, std::uint8_t op, int a, int b, MasterStats* stats) {
  const std::uint8_t bytes[3] = {op, static_cast<std::uint8_t>(spec.lbu_port[static_cast<std::size_t>(a)]),
                                 static_cast<std::uint8_t>(spec.lbu_port[static_cast<std::size_t>(b)])};
  ctx.out(*spec.lbu_config, bytes, 3);
  ++stats->lbu_switch_commands;
  stats->lbu_switch_bytes += 3;
}

void lbu_sweep(runtime::Context& ctx, const MasterSpec& spec, const std::vector<std::uint32_t>& loads,
               LbuMasterState& st, MasterStats* stats) {
  ControlBus& bus = *spec.bus;
  const int n = static_cast<int>(loads.size());
  auto L = [&](int w) { return load::queued(loads[static_cast<std::size_t>(w)]); };
  auto idle = [&](int w) {
    return transfers_done(loads[static_cast<std::size_t>(w)], st.commanded[static_cast<std::size_t>(w)]);
  };
  auto program = [&](std::uint8_t op, int a, int b) { crossbar_command(ctx, spec, op, a, b, stats); };
  auto command = [&](int o, int u) {
    const std::uint32_t diff = L(o) > L(u) ? L(o) - L(u) : 0;
    const std::uint32_t k = std::max<std::uint32_t>(1, std::min(spec.lbu_max_transfer_rays, diff / 2));
    const std::uint8_t link = static_cast<std::uint8_t>(spec.lbu_link);
    bus.write_command(ctx, u, cmd::take(link, o));
    bus.write_command(ctx, o, cmd::give(link, k));
    ++st.commanded[static_cast<std::size_t>(o)];
    ++st.commanded[static_cast<std::size_t>(u)];
    ++stats->lbu_transfers;
  };
  for (auto& r : st.rest)
    if (r > 0) --r;
  // 1. pairs whose transfers are over: again, or apart
  for (int o = 0; o < n; ++o) {
    const int u = st.partner[static_cast<std::size_t>(o)];
    if (u < 0 || !st.giver[static_cast<std::size_t>(o)] || !idle(o) || !idle(u)) continue;
    const bool futile = load::empty_give(loads[static_cast<std::size_t>(o)]);
    if (futile) st.rest[static_cast<std::size_t>(o)] = 4;
    if (!futile && lbu_unbalanced(spec, L(o), L(u))) {
      command(o, u);
    } else {
      program(6, o, u);  // C004 disconnect pair: the connection is removed
      st.partner[static_cast<std::size_t>(o)] = st.partner[static_cast<std::size_t>(u)] = -1;
      st.giver[static_cast<std::size_t>(o)] = 0;
      ++stats->lbu_disconnects;
    }
  }
  // 2. new pairs among the free workers
  bool settle = false;
  std::vector<std::pair<int, int>> pending;
  std::vector<int> free;
  for (int w = 0; w < n; ++w)
    if (st.partner[static_cast<std::size_t>(w)] < 0) free.push_back(w);
  // The master's own work, charged: the scan of every worker (both loops above) and the
  // compares its sort makes (the host's merge sort stands for the master's).
  std::uint64_t compares = 0;
  std::stable_sort(free.begin(), free.end(), [&](int a, int b) {
    ++compares;
    return L(a) > L(b);
  });
  ctx.charge(cost::lbu_scan * static_cast<std::uint64_t>(n) + cost::lbu_compare * compares);
  std::vector<char> taken(static_cast<std::size_t>(n), 0);  // paired in this sweep
  for (std::size_t i = 0, j = free.size(); i + 1 < j; ++i) {
    const int o = free[i];
    if (taken[static_cast<std::size_t>(o)]) continue;
    if (st.rest[static_cast<std::size_t>(o)] > 0) continue;  // resting: not a giver now
    while (j > i + 1 && taken[static_cast<std::size_t>(free[j - 1])]) --j;
    if (j <= i + 1) break;
    // The least loaded free worker decides whether o can give at all.
    if (!lbu_unbalanced(spec, L(o), L(free[j - 1]))) break;
    int u = free[j - 1];
    if (spec.lbu_pairing == LbuPairing::nearest) {
      // The nearest of the free workers o is unbalanced against (ties: the less loaded).
      // The master's own work, charged: one candidate after another from the least
      // loaded up, until the disparity no longer holds (the list is in load order).
      int best_d = spec.grid.distance(o, u);
      std::uint64_t looked = 1;
      for (std::size_t k = j - 1; k-- > i + 1;) {
        const int c = free[k];
        if (taken[static_cast<std::size_t>(c)]) continue;
        ++looked;
        if (!lbu_unbalanced(spec, L(o), L(c))) break;
        const int d = spec.grid.distance(o, c);
        if (d < best_d) {
          best_d = d;
          u = c;
        }
      }
      ctx.charge(cost::lbu_candidate * looked);
    }
    if (u == free[j - 1]) --j;
    taken[static_cast<std::size_t>(o)] = taken[static_cast<std::size_t>(u)] = 1;
    program(1, o, u);  // C004 link pair: o's LBU link <-> u's
    settle = true;
    st.partner[static_cast<std::size_t>(o)] = u;
    st.partner[static_cast<std::size_t>(u)] = o;
    st.giver[static_cast<std::size_t>(o)] = 1;
    ++stats->lbu_pairings;
    if (stats->lbu_pairings_of.size() < static_cast<std::size_t>(n)) stats->lbu_pairings_of.resize(static_cast<std::size_t>(n), 0);
    ++stats->lbu_pairings_of[static_cast<std::size_t>(o)];
    ++stats->lbu_pairings_of[static_cast<std::size_t>(u)];
    stats->lbu_log.push_back({ctx.now_ps(), o, u});
    pending.push_back({o, u});
  }
  // The new paths settle before the workers are told to use them.
  if (settle) ctx.wait_until(ctx.timer() + std::max<runtime::Ticks>(1, static_cast<runtime::Ticks>(
                                 spec.lbu_settle_seconds * runtime::ticks_per_second(ctx.priority()) + 0.999)));
  for (const auto& pr : pending) command(pr.first, pr.second);
  std::uint64_t pairs = 0;
  for (int w = 0; w < n; ++w) pairs += st.giver[static_cast<std::size_t>(w)] != 0;
  stats->lbu_max_pairs = std::max(stats->lbu_max_pairs, pairs);
}

}  // namespace transray::fw
