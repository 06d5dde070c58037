#define BOOST_TEST_MODULE firmware_routing
#include <boost/test/unit_test.hpp>

#include <cstdlib>
#include <set>
#include <tuple>

#include "firmware/credit.h"
#include "firmware/protocol.h"
#include "firmware/routing.h"
#include "firmware/wiring.h"

using namespace transray::fw;

namespace transray::fw {
std::ostream& operator<<(std::ostream& os, Port p) { return os << port_name(p); }
}  // namespace transray::fw

namespace {
// Follows a frame from worker `from` to `dest` through the node's routers (routers = 2),
// returning the hops taken (each (node, port, class)).  Fails on a loop.
struct Step {
  int node;
  Port port;
  int cls;
};
std::vector<Step> walk(int rows, int cols, int from, int dest, bool torus = true) {
  std::vector<Step> path;
  NodeAddress at{rows, cols, from / cols, from % cols, torus};
  Port inj = injection_port(2, at, dest);
  if (inj == Port::worker) return path;
  Role role = inj == Port::router_x ? Role::row_router : Role::column_router;
  std::uint8_t cls = 0, dim = inj == Port::router_x ? 0 : 1;
  bool injected = true;
  for (int guard = 0; guard < 4 * (rows + cols) + 4; ++guard) {
    const Hop h = route(role, at, dest, cls, dim, injected);
    injected = false;
    path.push_back({at.worker_id(), h.port, h.cls});
    // Only cabled links (a mesh has none off its edges; wiring.h).
    BOOST_REQUIRE_MESSAGE(cabled(h.port, rows, cols, torus, at.row, at.col),
                          "node " << at.worker_id() << " routes to its uncabled " << port_name(h.port) << " link");
    cls = h.cls;
    dim = h.dim;
    switch (h.port) {
      case Port::worker: return path;
      case Port::cross: role = Role::column_router; break;
      case Port::east: at.col = (cols == 2) ? 1 - at.col : (at.col + 1) % cols; break;
      case Port::west: at.col = (at.col + cols - 1) % cols; break;
      case Port::south: at.row = (rows == 2) ? 1 - at.row : (at.row + 1) % rows; break;
      case Port::north: at.row = (at.row + rows - 1) % rows; break;
      default: BOOST_FAIL("unexpected port");
    }
  }
  BOOST_FAIL("routing loop");
  return path;
}
}  // namespace

BOOST_AUTO_TEST_CASE(every_pair_arrives_by_a_shortest_dimension_order_path) {
  for (auto [rows, cols] : {std::pair{1, 1}, {2, 2}, {3, 5}, {4, 4}, {8, 8}, {1, 7}}) {
    for (int a = 0; a < rows * cols; ++a)
      for (int b = 0; b < rows * cols; ++b) {
        auto p = walk(rows, cols, a, b);
        if (a == b) {
          BOOST_TEST(p.empty());
          continue;
        }
        int ring_hops = 0, wraps_x = 0, wraps_y = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
          const Port k = p[i].port;
          if (k == Port::east || k == Port::west || k == Port::south || k == Port::north) ++ring_hops;
          // Class never goes back from 1 to 0 within a ring.
          if (i > 0 && (k == Port::east || k == Port::west) && p[i - 1].port != Port::worker)
            if (p[i - 1].port == Port::east || p[i - 1].port == Port::west) BOOST_TEST(p[i].cls >= p[i - 1].cls);
          if ((k == Port::east || k == Port::west) && p[i].cls == 1) wraps_x = 1;
          if ((k == Port::south || k == Port::north) && p[i].cls == 1) wraps_y = 1;
        }
        auto ring = [](int d, int k) { d = ((d % k) + k) % k; return std::min(d, k - d); };
        const int expect = ring(b % cols - a % cols, cols) + ring(b / cols - a / cols, rows);
        BOOST_TEST(ring_hops == expect);
        BOOST_TEST(p.back().port == Port::worker);
        (void)wraps_x;
        (void)wraps_y;
      }
  }
}

// A mesh: no wrap-around link, so every frame goes the straight way in class 0 (dimension
// order alone keeps the channel dependency graph acyclic).
BOOST_AUTO_TEST_CASE(mesh_routes_straight_in_class_0) {
  for (auto [rows, cols] : {std::pair{1, 1}, {2, 2}, {3, 5}, {4, 4}, {8, 8}, {1, 7}, {6, 2}}) {
    for (int a = 0; a < rows * cols; ++a)
      for (int b = 0; b < rows * cols; ++b) {
        BOOST_TEST_CONTEXT(rows << "x" << cols << " mesh, " << a << " -> " << b) {
          auto p = walk(rows, cols, a, b, false);
          if (a == b) {
            BOOST_TEST(p.empty());
            continue;
          }
          int hops = 0;
          for (const Step& st : p) {
            BOOST_TEST(st.cls == 0);
            if (st.port == Port::east || st.port == Port::west || st.port == Port::south || st.port == Port::north)
              ++hops;
          }
          BOOST_TEST(hops == std::abs(b % cols - a % cols) + std::abs(b / cols - a / cols));
          BOOST_TEST(p.back().port == Port::worker);
        }
      }
  }
  // 1x8: from column 6 to column 1 goes west, where the torus goes east over the wrap.
  auto p = walk(1, 8, 6, 1, false);
  BOOST_REQUIRE(p.size() == 6u);  // 6->5->4->3->2->1, deliver
  for (std::size_t i = 0; i + 1 < p.size(); ++i) BOOST_TEST(p[i].port == Port::west);
}

// The mesh's links: the torus's less the wrap-around ones, each edge port uncabled.
BOOST_AUTO_TEST_CASE(mesh_wiring_leaves_out_the_wrap_links) {
  for (int routers : {0, 1, 2})
    for (auto [rows, cols] : {std::pair{1, 1}, {2, 2}, {3, 5}, {4, 4}, {1, 7}, {6, 2}}) {
      BOOST_TEST_CONTEXT(rows << "x" << cols << ", " << routers << " routers") {
        const auto torus = grid_links(rows, cols, true, routers, {});
        const auto mesh = grid_links(rows, cols, false, routers, {});
        const int wraps = (cols >= 3 ? rows : 0) + (rows >= 3 ? cols : 0);
        BOOST_TEST(mesh.size() + wraps == torus.size());
        const auto ports = node_ports(rows, cols, routers, {});
        std::set<std::tuple<int, int, int>> ends;
        for (const GridLink& g : mesh) {
          BOOST_TEST(ends.insert({g.node_a, g.t_a, g.link_a}).second);
          BOOST_TEST(ends.insert({g.node_b, g.t_b, g.link_b}).second);
          for (auto [n, t, l] : {std::tuple{g.node_a, g.t_a, g.link_a}, std::tuple{g.node_b, g.t_b, g.link_b}}) {
            BOOST_TEST(cabled(ports[t].links[l], rows, cols, false, n / cols, n % cols));
          }
          // A mesh link joins nodes at most one row or column apart.
          BOOST_TEST(std::abs(g.node_a / cols - g.node_b / cols) + std::abs(g.node_a % cols - g.node_b % cols) <= 1);
        }
        // Every cabled port has its link.
        for (int n = 0; n < rows * cols; ++n)
          for (std::size_t t = 0; t < ports.size(); ++t)
            for (std::size_t l = 0; l < ports[t].links.size(); ++l)
              BOOST_TEST(ends.count({n, static_cast<int>(t), static_cast<int>(l)}) ==
                         (cabled(ports[t].links[l], rows, cols, false, n / cols, n % cols) ? 1u : 0u));
      }
    }
}

BOOST_AUTO_TEST_CASE(dateline_class_only_after_the_wrap_link) {
  // 1x8 ring: from column 6 to column 1 goes east over the wrap 7 -> 0.
  auto p = walk(1, 8, 6, 1);
  BOOST_REQUIRE(p.size() == 4u);  // 6->7, 7->0, 0->1, deliver
  BOOST_TEST(p[0].cls == 0);      // leaves 6 in class 0
  BOOST_TEST(p[1].cls == 1);      // the wrap hop 7 -> 0 is class 1
  BOOST_TEST(p[2].cls == 1);
}

BOOST_AUTO_TEST_CASE(flow_control_credits_ride_in_headers) {
  FrameHeader h;
  int owed0 = 3, owed1 = 20;
  attach_credits(owed0, owed1, h);
  BOOST_TEST(credit_count(h, 0) == 3);
  BOOST_TEST(credit_count(h, 1) == max_credits_per_frame);
  BOOST_TEST(owed0 == 0);
  BOOST_TEST(owed1 == 20 - max_credits_per_frame);
  Frame f;
  BOOST_TEST(take_credit_frame(owed0, owed1, f));
  BOOST_TEST((f.h.type == FrameType::credit));
  BOOST_TEST(f.h.bytes == 0);
  BOOST_TEST(credit_count(f.h, 0) == 0);
  BOOST_TEST(credit_count(f.h, 1) == 20 - max_credits_per_frame);
  BOOST_TEST(!take_credit_frame(owed0, owed1, f));
  // A credit frame is due at half the buffers of a class (at once with one or two).
  BOOST_TEST(credit_batch(1) == 1);
  BOOST_TEST(credit_batch(2) == 1);
  BOOST_TEST(credit_batch(4) == 2);
  BOOST_TEST(credit_batch(5) == 3);
  BOOST_TEST(!credit_frame_due(1, 1, 2));
  BOOST_TEST(credit_frame_due(0, 2, 2));
}

BOOST_AUTO_TEST_CASE(credit_splits_are_exact) {
  for (std::uint32_t n = 0; n < 40; ++n) {
    const CreditSplit s = split_credit(3, n);
    CreditSum sum = credit_units(s.m_back, s.back_exp);
    for (std::uint32_t i = 0; i < n; ++i) sum += credit_units(1, s.child_exp);
    BOOST_TEST((sum == credit_units(1, 3)));
  }
  for (std::uint32_t n = 1; n < 40; ++n) {
    const CreditSplit s = split_credit(5, n, true);  // a report always keeps a share
    BOOST_TEST(s.m_back >= 1u);
    CreditSum sum = credit_units(s.m_back, s.back_exp);
    for (std::uint32_t i = 0; i < n; ++i) sum += credit_units(1, s.child_exp);
    BOOST_TEST((sum == credit_units(1, 5)));
  }
  BOOST_CHECK_THROW(split_credit(credit_bits, 3), std::runtime_error);
}
