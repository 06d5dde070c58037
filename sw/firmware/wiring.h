#pragma once
// Node wiring of the distributed machine (docs/machine.md "Node wiring"): what each of
// the four links of a grid node's transputers is connected to.  The platform builder
// wires links by this table and the firmware finds its ports by it, so the two cannot
// disagree.
//
// A node is one worker plus `routers` router transputers:
//   routers = 2  worker: row router, column router, LBU crossbar, display switch
//                row router: worker, east, west, column router      (the X ring)
//                column router: worker, south, north, row router    (the Y ring)
//   routers = 1  worker: router, LBU, display;  router: worker, east, west, south, north
//   routers = 0  worker: east, west, south, north, LBU, display (it routes itself)
//   rays by switch (network = switched): worker: crossbar, display; no routers and no
//                rings: the master connects two workers through the crossbar for each
//                communication (the seed's "partially reconfigure the network for each
//                communication", which it rejected), ray_switch.h
// Ring directions collapse on short rings: a ring of 1 needs no link, a ring of 2 one
// link ("east"/"south": both neighbours are the same transputer), 3 or more two links.
// On a mesh (no wrap-around links) the nodes are alike too, but the links that would
// wrap round are not cabled: the east link of the last column, the west link of the
// first, and so on (`cabled`); a line of 2 is the same as on a torus.
// A worker has an LBU or display link only when the machine has that switch
// (Attachments): a link kept for an absent switch would be a link the T800 lacks, so a
// worker that routes itself fits more grids without them.
#include <string>
#include <vector>

namespace transray::fw {

enum class Port {
  router_x,       // worker -> its row router (or its only router)
  router_y,       // worker -> its column router
  worker,         // router -> its worker
  east, west,     // row: column + 1 / column - 1 (wrapping round on a torus)
  south, north,   // column: row + 1 / row - 1 (wrapping round on a torus)
  cross,          // row router <-> column router of the same node (the X -> Y turn)
  lbu_switch,     // worker -> the LBU crossbar
  display_switch  // worker -> the display switch
};
inline const char* port_name(Port p) {
  switch (p) {
    case Port::router_x: return "row router";
    case Port::router_y: return "column router";
    case Port::worker: return "worker";
    case Port::east: return "east";
    case Port::west: return "west";
    case Port::south: return "south";
    case Port::north: return "north";
    case Port::cross: return "other router";
    case Port::lbu_switch: return "LBU crossbar";
    case Port::display_switch: return "display switch";
  }
  return "?";
}

enum class Role { worker, row_router, column_router, router };
inline const char* role_name(Role r) {
  switch (r) {
    case Role::worker: return "worker";
    case Role::row_router: return "row router";
    case Role::column_router: return "column router";
    case Role::router: return "router";
  }
  return "?";
}

struct TransputerPorts {
  Role role;
  std::vector<Port> links;  // link 0, 1, ... in order (at most 4 fit a T800)
};

// Links a ring of k transputers needs per transputer.
inline int ring_links(int k) { return k <= 1 ? 0 : k == 2 ? 1 : 2; }

namespace detail {
inline void push_ring(std::vector<Port>& v, int k, Port a, Port b) {
  if (k >= 2) v.push_back(a);
  if (k >= 3) v.push_back(b);
}
}  // namespace detail

// The switches every worker has a link to.  The LBU crossbar exists for the distributed
// strategy with the LBU on and two or more workers; the display switch when the display
// is on.  The platform builder and the firmware loader derive it from the same settings.
struct Attachments {
  bool lbu_switch = false;
  bool display_switch = false;
  // The crossbar (lbu_switch, then set too) carries every ray and report: there is no
  // router network (node_ports has no rings, grid_links no links).
  bool rays_by_switch = false;
};

// All transputers of one node (all nodes are alike): the worker first.
// `routers` > 2 is not a machine (the firmware has a router role per ring dimension); it
// gives the worker one router link per router so the caller can count and refuse.
inline std::vector<TransputerPorts> node_ports(int rows, int cols, int routers, Attachments at) {
  std::vector<TransputerPorts> nodes;
  TransputerPorts w{Role::worker, {}};
  if (at.rays_by_switch) {
    // no ray network: the crossbar link below is the worker's only way to the others
  } else if (routers <= 0) {
    detail::push_ring(w.links, cols, Port::east, Port::west);
    detail::push_ring(w.links, rows, Port::south, Port::north);
  } else {
    for (int r = 0; r < routers; ++r) w.links.push_back(r % 2 == 0 ? Port::router_x : Port::router_y);
  }
  if (at.lbu_switch) w.links.push_back(Port::lbu_switch);
  if (at.display_switch) w.links.push_back(Port::display_switch);
  nodes.push_back(w);
  if (at.rays_by_switch) return nodes;
  if (routers == 1) {
    TransputerPorts r{Role::router, {Port::worker}};
    detail::push_ring(r.links, cols, Port::east, Port::west);
    detail::push_ring(r.links, rows, Port::south, Port::north);
    nodes.push_back(r);
  } else if (routers >= 2) {
    TransputerPorts rx{Role::row_router, {Port::worker}};
    detail::push_ring(rx.links, cols, Port::east, Port::west);
    rx.links.push_back(Port::cross);
    TransputerPorts ry{Role::column_router, {Port::worker}};
    detail::push_ring(ry.links, rows, Port::south, Port::north);
    ry.links.push_back(Port::cross);
    nodes.push_back(rx);
    nodes.push_back(ry);
  }
  return nodes;
}

// Whether port `p` of a transputer in node (row, col) has a cable: every port but a
// mesh's edge ports that would wrap round.
inline bool cabled(Port p, int rows, int cols, bool torus, int row, int col) {
  if (torus) return true;
  switch (p) {
    case Port::east: return cols == 2 || col < cols - 1;
    case Port::west: return col > 0;
    case Port::south: return rows == 2 || row < rows - 1;
    case Port::north: return row > 0;
    default: return true;
  }
}

// Link index of `p` on a transputer, -1 if it has none.
inline int link_of(const TransputerPorts& t, Port p) {
  for (std::size_t i = 0; i < t.links.size(); ++i)
    if (t.links[i] == p) return static_cast<int>(i);
  return -1;
}

// A link between two transputers of the grid: node n (= row * cols + col), transputer t
// of the node (index into node_ports: 0 the worker), link l.
struct GridLink {
  int node_a, t_a, link_a;
  int node_b, t_b, link_b;
};

// Every link of the ray network: worker <-> routers, row <-> column router, the rows
// and columns (closed into rings on a torus).
inline std::vector<GridLink> grid_links(int rows, int cols, bool torus, int routers, Attachments at) {
  const std::vector<TransputerPorts> ports = node_ports(rows, cols, routers, at);
  std::vector<GridLink> out;
  if (at.rays_by_switch) return out;
  auto find = [&](Port p, int& t, int& l) {
    for (std::size_t i = 0; i < ports.size(); ++i) {
      const int k = link_of(ports[i], p);
      if (k >= 0) {
        t = static_cast<int>(i);
        l = k;
        return true;
      }
    }
    return false;
  };
  const int nodes = rows * cols;
  for (int n = 0; n < nodes; ++n) {
    const int r = n / cols, c = n % cols;
    // worker <-> routers, and the X -> Y turn
    for (std::size_t t = 1; t < ports.size(); ++t) {
      const Port wp = (ports[t].role == Role::column_router) ? Port::router_y : Port::router_x;
      out.push_back({n, 0, link_of(ports[0], wp), n, static_cast<int>(t), link_of(ports[t], Port::worker)});
    }
    if (routers >= 2) out.push_back({n, 1, link_of(ports[1], Port::cross), n, 2, link_of(ports[2], Port::cross)});
    int t, l, t2, l2;
    if (cols == 2 && c == 0 && find(Port::east, t, l)) out.push_back({n, t, l, r * cols + 1, t, l});
    if (cols >= 3 && cabled(Port::east, rows, cols, torus, r, c) && find(Port::east, t, l) &&
        find(Port::west, t2, l2))
      out.push_back({n, t, l, r * cols + (c + 1) % cols, t2, l2});
    if (rows == 2 && r == 0 && find(Port::south, t, l)) out.push_back({n, t, l, cols + c, t, l});
    if (rows >= 3 && cabled(Port::south, rows, cols, torus, r, c) && find(Port::south, t, l) &&
        find(Port::north, t2, l2))
      out.push_back({n, t, l, ((r + 1) % rows) * cols + c, t2, l2});
  }
  return out;
}

}  // namespace transray::fw
