#pragma once
// Dimension-order routing on the grid (docs/machine.md "Routing and deadlock freedom").
// A frame first travels along its row (X) to the destination column, then along its
// column (Y) to the destination row.  On a torus each row and column is a ring: a frame
// goes the shorter way round (ties: east / south), starts each ring in class 0 and moves
// to class 1 when it takes that ring's wrap-around link (the dateline); a turn into Y
// starts class 0 again.  Each input keeps separate buffers per class, granted by credits,
// so the channel dependency graph (injection -> X0 -> X1 -> Y0 -> Y1 -> ejection, each
// class ordered along its ring without the wrap hop) has no cycle, and the worker
// always consumes what reaches it: the network cannot deadlock.  On a mesh there is no
// wrap-around link: a frame goes straight toward its destination in class 0, and
// dimension order alone keeps the graph acyclic.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/protocol.h"
#include "firmware/wiring.h"

namespace transray::fw {

struct NodeAddress {
  int rows = 1, cols = 1;
  int row = 0, col = 0;
  bool torus = true;  // rows and columns are rings (else a mesh: no wrap-around links)
  int worker_id() const { return row * cols + col; }
  int row_of(int w) const { return w / cols; }
  int col_of(int w) const { return w % cols; }
};

struct Hop {
  Port port;
  std::uint8_t cls, dim;
};

namespace detail {
inline int mod(int a, int k) { return ((a % k) + k) % k; }
// One step toward `to` from `at` along a line of k: +1 or -1, and whether it crosses
// the dateline (on a ring, the link between k-1 and 0; a mesh line has none).
inline void line_step(int at, int to, int k, bool ring, int& dir, bool& wraps) {
  if (!ring) {
    dir = to > at ? +1 : -1;
    wraps = false;
    return;
  }
  const int d = mod(to - at, k);
  dir = (2 * d <= k) ? +1 : -1;
  wraps = (dir > 0 && at == k - 1) || (dir < 0 && at == 0);
}
}  // namespace detail

// Next hop of a frame at a switch of `role` in node `at`, given the class and dimension
// of the hop it arrived on (arrived_from_worker: it was just injected).  Port::worker
// means "deliver here".  Throws std::logic_error for a frame that dimension order cannot
// have brought here.
inline Hop route(Role role, const NodeAddress& at, int dest, std::uint8_t cls, std::uint8_t dim,
                 bool injected) {
  const int dr = at.row_of(dest), dc = at.col_of(dest);
  const bool can_x = role != Role::column_router, can_y = role != Role::row_router;
  if (dc != at.col) {
    if (!can_x) throw std::logic_error("column router got a frame for another column");
    int dir;
    bool wraps;
    detail::line_step(at.col, dc, at.cols, at.torus, dir, wraps);
    std::uint8_t c = (!injected && dim == 0) ? cls : 0;
    if (wraps && at.cols > 2) c = 1;
    const Port p = (at.cols == 2 || dir > 0) ? Port::east : Port::west;
    return {p, c, 0};
  }
  if (dr != at.row) {
    if (!can_y) return {Port::cross, 0, 1};  // turn: the column router starts class 0
    int dir;
    bool wraps;
    detail::line_step(at.row, dr, at.rows, at.torus, dir, wraps);
    std::uint8_t c = (!injected && dim == 1) ? cls : 0;
    if (wraps && at.rows > 2) c = 1;
    const Port p = (at.rows == 2 || dir > 0) ? Port::south : Port::north;
    return {p, c, 1};
  }
  return {Port::worker, 0, dim};
}

// The port a worker injects a frame for `dest` on (Port::worker: it is for itself).
inline Port injection_port(int routers, const NodeAddress& at, int dest) {
  if (dest == at.worker_id()) return Port::worker;
  if (routers == 1) return Port::router_x;
  if (at.col_of(dest) != at.col) return Port::router_x;
  return Port::router_y;
}

}  // namespace transray::fw
