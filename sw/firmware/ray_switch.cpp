#include "firmware/ray_switch.h"

#include <algorithm>
#include <string>
#include <utility>

#include "firmware/costs.h"
#include "firmware/lbu_master.h"

namespace transray::fw {

void switched_sweep(runtime::Context& ctx, const MasterSpec& spec, const std::vector<std::uint32_t>& loads,
                    SwitchedMasterState& st, MasterStats* stats) {
  ControlBus& bus = *spec.bus;
  const int n = static_cast<int>(loads.size());
  auto idle = [&](int w) {
    return transfers_done(loads[static_cast<std::size_t>(w)], st.commanded[static_cast<std::size_t>(w)]);
  };
  auto program = [&](std::uint8_t op, int a, int b) { crossbar_command(ctx, spec, op, a, b, stats); };
  ctx.charge(cost::lbu_scan * static_cast<std::uint64_t>(n));  // both loops below, per worker
  // 1. connections whose transfer is over come apart
  for (int s = 0; s < n; ++s) {
    const int d = st.partner[static_cast<std::size_t>(s)];
    if (d < 0 || !st.sender[static_cast<std::size_t>(s)] || !idle(s) || !idle(d)) continue;
    program(6, s, d);  // C004 disconnect pair
    stats->switched_log.push_back({st.joined_ps[static_cast<std::size_t>(s)], ctx.now_ps(), s, d});
    st.partner[static_cast<std::size_t>(s)] = st.partner[static_cast<std::size_t>(d)] = -1;
    st.sender[static_cast<std::size_t>(s)] = 0;
    ++stats->lbu_disconnects;
  }
  // 2. requests, in turn, joined where both ends are free
  std::vector<std::pair<int, int>> joined;
  for (int k = 0; k < n; ++k) {
    const int s = (st.first + k) % n;
    const std::uint32_t want = load::queued(loads[static_cast<std::size_t>(s)]);
    if (want == 0) continue;
    const int d = static_cast<int>(want) - 1;
    if (d >= n || d == s)
      throw runtime::RuntimeError(spec.name + ": worker " + std::to_string(s) + " asked for worker " +
                                  std::to_string(d) + ", which it cannot be connected to");
    if (st.partner[static_cast<std::size_t>(s)] >= 0 || st.partner[static_cast<std::size_t>(d)] >= 0) {
      ++stats->switched_busy;
      continue;
    }
    program(1, s, d);  // C004 link pair: s's crossbar link <-> d's
    st.joined_ps[static_cast<std::size_t>(s)] = ctx.now_ps();
    st.partner[static_cast<std::size_t>(s)] = d;
    st.partner[static_cast<std::size_t>(d)] = s;
    st.sender[static_cast<std::size_t>(s)] = 1;
    ++stats->switched_connections;
    joined.push_back({s, d});
  }
  if (n > 0) st.first = (st.first + 1) % n;
  // 3. the new paths settle, then both ends are told
  if (!joined.empty())
    ctx.wait_until(ctx.timer() + std::max<runtime::Ticks>(1, static_cast<runtime::Ticks>(
                                     spec.lbu_settle_seconds * runtime::ticks_per_second(ctx.priority()) + 0.999)));
  const std::uint8_t link = static_cast<std::uint8_t>(spec.lbu_link);
  // Both ways, each end's two commands are in the order the transfers happen (s gives
  // while d takes, then d gives while s takes): the link is used one way at a time.
  const auto give = [link](int to) { return cmd::word(cmd::send_work, link, static_cast<std::uint16_t>(to)); };
  for (const auto& [s, d] : joined) {
    bus.write_command(ctx, d, cmd::take(link, s));
    if (spec.switched_both_ways) bus.write_command(ctx, d, give(s));
    bus.write_command(ctx, s, give(d));
    if (spec.switched_both_ways) bus.write_command(ctx, s, cmd::take(link, d));
    const std::uint32_t transfers = spec.switched_both_ways ? 2 : 1;
    st.commanded[static_cast<std::size_t>(s)] += transfers;
    st.commanded[static_cast<std::size_t>(d)] += transfers;
    stats->lbu_transfers += transfers;
  }
  std::uint64_t connected = 0;
  for (int w = 0; w < n; ++w) connected += st.sender[static_cast<std::size_t>(w)] != 0;
  stats->switched_max_connections = std::max(stats->switched_max_connections, connected);
}

void switched_close(const SwitchedMasterState& st, std::uint64_t end_ps, MasterStats* stats) {
  for (std::size_t s = 0; s < st.sender.size(); ++s)
    if (st.sender[s]) stats->switched_log.push_back({st.joined_ps[s], end_ps, static_cast<int>(s), st.partner[s]});
}

}  // namespace transray::fw
