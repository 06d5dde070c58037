#include "platform/network_map.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "platform/svg_style.h"
#include "render/output.h"

namespace transray::hw::platform {

namespace {

using svg::fixed;

struct Point {
  double x, y;
};

// Where transputer t of a node sits in its cell, in cell widths.  The row ring runs
// through the row routers (or the single router, or the workers that route themselves)
// and the column ring through the column routers, so no ring line crosses a worker.
Point place(int routers, int t) {
  if (routers <= 0) return {0.5, 0.5};
  if (t == 0) return {0.30, 0.30};
  if (routers == 1) return {0.78, 0.78};
  return t == 1 ? Point{0.30, 0.78} : Point{0.78, 0.30};
}

double share(std::uint64_t part_ps, std::uint64_t whole_ps) {
  return whole_ps ? std::min(1.0, static_cast<double>(part_ps) / static_cast<double>(whole_ps)) : 0.0;
}

std::string percent(double f) { return fixed(100.0 * f, 1) + " %"; }

}  // namespace

std::string network_svg(const Config& config, const MachineReport& r, const std::string& title) {
  const int rows = config.grid.rows, cols = config.grid.cols;
  const int routers = config.network == Network::switched ? 0 : config.routers_per_worker;
  const double cell = std::clamp(720.0 / std::max(rows, cols), 28.0, 96.0);
  const double overhang = 0.45 * cell;  // how far a wrap-around link leaves the grid
  // Row numbers and an overhang at the left; six lines of text, column numbers and an
  // overhang above.
  const double left = 30 + overhang, top = 112 + overhang;
  const double width = std::max(left + cols * cell + overhang + 30, 640.0);
  const double height = top + rows * cell + overhang + 70;  // the colour scale below
  const std::uint64_t frame = r.simulated_ps;
  auto at = [&](int node, int t) {
    const Point p = place(routers, t);
    return Point{left + (node % cols + p.x) * cell, top + (node / cols + p.y) * cell};
  };

  std::string busiest;
  double busiest_u = -1;
  for (const LinkReport& l : r.links)
    for (int d = 0; d < 2; ++d)
      if (share(l.busy_ps[d], frame) > busiest_u) {
        busiest_u = share(l.busy_ps[d], frame);
        busiest = l.end_names[d] + " -> " + l.end_names[1 - d] + " (" + l.name + (d ? ".b_to_a" : ".a_to_b") + ")";
      }

  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fixed(width, 0) << "\" height=\""
     << fixed(height, 0) << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
     << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
     << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\">" << render::xml_escaped(title) << "</text>\n"
     << "<text x=\"" << left << "\" y=\"34\" font-size=\"10\">the transputers' CPU busy share of the frame ("
     << fixed(static_cast<double>(frame) * 1e-12, 6) << " s): squares workers, circles routers</text>\n"
     << "<text x=\"" << left << "\" y=\"48\" font-size=\"10\">a link is two lines, each direction on the right of "
        "its travel, coloured by its wire's utilisation</text>\n"
     << "<text x=\"" << left << "\" y=\"62\" font-size=\"10\">"
     << (r.links.empty() ? std::string("no grid links (network = switched: rays travel through the crossbar)")
                         : "busiest wire: " + render::xml_escaped(busiest) + ", " + percent(busiest_u))
     << "</text>\n";
  const fw::Attachments switches = attachments(config);
  const char* undrawn = switches.lbu_switch && switches.display_switch ? "the LBU crossbar and the display switch"
                        : switches.lbu_switch                          ? "the LBU crossbar"
                        : switches.display_switch                      ? "the display switch"
                                                                       : nullptr;
  if (undrawn)
    os << "<text x=\"" << left << "\" y=\"76\" font-size=\"10\">not drawn: " << undrawn
       << (switches.lbu_switch && switches.display_switch ? " (their" : " (its")
       << " paths change during the frame)</text>\n";
  // What the LBU moved: beside each worker an orange bar for the rays it gave and a
  // green one for those it took (the --timeline-svg marks' colours), to one scale.
  std::uint64_t most_moved = 0;
  for (const fw::WorkerStats& w : r.run.workers)
    most_moved = std::max({most_moved, w.lbu.rays_given + w.lbu.eyes_given, w.lbu.rays_taken + w.lbu.eyes_taken});
  if (most_moved > 0)
    os << "<text x=\"" << left << "\" y=\"90\" font-size=\"10\">bars beside a worker: the rays it gave (orange) and "
          "took (green) over the LBU, full height "
       << most_moved << " rays</text>\n";
  for (int c = 0; c < cols; ++c)
    os << "<text x=\"" << fixed(left + (c + 0.5) * cell, 1) << "\" y=\"" << fixed(top - overhang - 6, 1)
       << "\" text-anchor=\"middle\">" << c << "</text>\n";
  for (int row = 0; row < rows; ++row)
    os << "<text x=\"" << fixed(left - overhang - 6, 1) << "\" y=\"" << fixed(top + (row + 0.5) * cell + 4, 1)
       << "\" text-anchor=\"end\">" << row << "</text>\n";

  // Links first, so the transputers sit on top of their ends.
  const double lane = std::max(2.0, 0.045 * cell);  // a direction's offset from the link's axis
  const double pen = std::clamp(0.06 * cell, 2.0, 5.0);
  for (const LinkReport& l : r.links) {
    const Point a = at(l.node[0], l.transputer[0]), b = at(l.node[1], l.transputer[1]);
    // The segments from end a towards end b: one, or two for a wrap-around link (out at
    // one edge of the grid, in at the other).
    std::vector<std::pair<Point, Point>> seg;
    const int ra = l.node[0] / cols, ca = l.node[0] % cols, rb = l.node[1] / cols, cb = l.node[1] % cols;
    const bool wrap_x = ra == rb && std::abs(ca - cb) > 1, wrap_y = ca == cb && std::abs(ra - rb) > 1;
    if (wrap_x) {
      const double s = cb < ca ? overhang : -overhang;  // a -> b leaves to the east when b is west of a
      const double out = s > 0 ? left + cols * cell + s : left + s, in = s > 0 ? left - s : left + cols * cell - s;
      seg.push_back({a, {out, a.y}});
      seg.push_back({{in, b.y}, b});
    } else if (wrap_y) {
      const double s = rb < ra ? overhang : -overhang;
      const double out = s > 0 ? top + rows * cell + s : top + s, in = s > 0 ? top - s : top + rows * cell - s;
      seg.push_back({a, {a.x, out}});
      seg.push_back({{b.x, in}, b});
    } else {
      seg.push_back({a, b});
    }
    for (const auto& [p, q] : seg)
      os << "<line x1=\"" << fixed(p.x, 1) << "\" y1=\"" << fixed(p.y, 1) << "\" x2=\"" << fixed(q.x, 1)
         << "\" y2=\"" << fixed(q.y, 1) << "\" stroke=\"#e6e6e6\" stroke-width=\"" << fixed(2 * lane + pen, 1)
         << "\"/>\n";
    for (int d = 0; d < 2; ++d) {
      const double u = share(l.busy_ps[d], frame);
      os << "<g stroke=\"" << svg::heat_hex(u) << "\" stroke-width=\"" << fixed(pen, 1) << "\"><title>"
         << render::xml_escaped(l.end_names[d] + " -> " + l.end_names[1 - d]) << ": wire " << percent(u)
         << " of the frame, " << l.bytes[d] << " bytes (" << render::xml_escaped(l.name) << (d ? ".b_to_a" : ".a_to_b")
         << ")</title>\n";
      for (const auto& [p, q] : seg) {
        // Travel from a to b for d = 0, from b to a for d = 1; the lane is on its right
        // (y grows downwards, so the right of (dx, dy) is (-dy, dx)).
        const double dx = q.x - p.x, dy = q.y - p.y, len = std::hypot(dx, dy);
        if (len == 0) continue;
        const double side = d == 0 ? 1 : -1;
        const double ox = -dy / len * lane * side, oy = dx / len * lane * side;
        os << "<line x1=\"" << fixed(p.x + ox, 1) << "\" y1=\"" << fixed(p.y + oy, 1) << "\" x2=\""
           << fixed(q.x + ox, 1) << "\" y2=\"" << fixed(q.y + oy, 1) << "\"/>\n";
      }
      os << "</g>\n";
    }
  }

  // Transputers: the worker, then its routers (MachineReport::router_cpu is node by node).
  const std::size_t nodes = static_cast<std::size_t>(rows * cols);
  for (std::size_t n = 0; n < nodes && n < r.worker_cpu.size(); ++n) {
    const int node = static_cast<int>(n);
    const std::string name = "n" + std::to_string(node / cols) + "_" + std::to_string(node % cols);
    const double busy = share(r.worker_cpu[n].busy_ps, frame);
    const double compute = n < r.worker_trace_ps.size() ? share(r.worker_trace_ps[n], frame) : 0.0;
    const Point w = at(node, 0);
    const double h = 0.17 * cell;
    std::string lbu;  // its load balancing, which the picture does not draw
    if (n < r.run.workers.size() && (r.run.workers[n].lbu.gives || r.run.workers[n].lbu.takes)) {
      const fw::LbuWorkerStats& l = r.run.workers[n].lbu;
      lbu = "; LBU: gave " + std::to_string(l.rays_given + l.eyes_given) + " rays in " + std::to_string(l.gives) +
            " transfers, took " + std::to_string(l.rays_taken + l.eyes_taken) + " in " + std::to_string(l.takes) +
            ", " + std::to_string(l.link_bytes_out) + " bytes out, " + std::to_string(l.link_bytes_in) + " in";
    }
    os << "<rect x=\"" << fixed(w.x - h, 1) << "\" y=\"" << fixed(w.y - h, 1) << "\" width=\"" << fixed(2 * h, 1)
       << "\" height=\"" << fixed(2 * h, 1) << "\" fill=\"" << svg::heat_hex(busy)
       << "\" stroke=\"#404040\"><title>" << name << "_w (worker " << n << "): CPU busy " << percent(busy)
       << " of the frame, ray work " << percent(compute) << lbu << "</title></rect>\n";
    if (most_moved > 0 && n < r.run.workers.size()) {
      const fw::LbuWorkerStats& l = r.run.workers[n].lbu;
      const std::uint64_t moved[2] = {l.rays_given + l.eyes_given, l.rays_taken + l.eyes_taken};
      for (int k = 0; k < 2; ++k) {
        const double bar = 2 * h * static_cast<double>(moved[k]) / static_cast<double>(most_moved);
        if (bar <= 0) continue;
        os << "<rect x=\"" << fixed(w.x - h - (0.11 - 0.05 * k) * cell, 1) << "\" y=\"" << fixed(w.y + h - bar, 1)
           << "\" width=\"" << fixed(0.04 * cell, 1) << "\" height=\"" << fixed(bar, 1) << "\" fill=\""
           << (k == 0 ? "#e07000" : "#2a9d3a") << "\"/>\n";
      }
    }
    for (int t = 1; t <= routers; ++t) {
      const std::size_t k = n * static_cast<std::size_t>(routers) + static_cast<std::size_t>(t - 1);
      if (k >= r.router_cpu.size()) break;
      const double rb = share(r.router_cpu[k].busy_ps, frame);
      const Point p = at(node, t);
      const char* role = routers == 1 ? "router" : t == 1 ? "row router" : "column router";
      os << "<circle cx=\"" << fixed(p.x, 1) << "\" cy=\"" << fixed(p.y, 1) << "\" r=\"" << fixed(0.11 * cell, 1)
         << "\" fill=\"" << svg::heat_hex(rb) << "\" stroke=\"#404040\"><title>" << name
         << (routers == 1 || t == 1 ? "_rx" : "_ry") << " (" << role << "): CPU busy " << percent(rb)
         << " of the frame</title></circle>\n";
    }
  }

  // The colour scale.
  const double ly = top + rows * cell + overhang + 24;
  const int steps = 20;
  for (int s = 0; s < steps; ++s)
    os << "<rect x=\"" << fixed(left + s * 14.0, 1) << "\" y=\"" << fixed(ly, 1) << "\" width=\"14\" height=\"10\" fill=\""
       << svg::heat_hex((s + 0.5) / steps) << "\"/>\n";
  os << "<text x=\"" << left << "\" y=\"" << fixed(ly + 24, 1) << "\">0 %</text>\n"
     << "<text x=\"" << fixed(left + steps * 14.0, 1) << "\" y=\"" << fixed(ly + 24, 1)
     << "\" text-anchor=\"end\">100 % of the frame</text>\n"
     << "</svg>\n";
  return os.str();
}

}  // namespace transray::hw::platform
