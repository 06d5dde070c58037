#include "platform/timeline.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <sstream>

namespace transray::hw::platform {

using runtime::Priority;

std::size_t utilisation_bins(const MachineReport& r) {
  if (!r.utilisation_bin_ps) return 0;
  std::size_t n = static_cast<std::size_t>((r.simulated_ps + r.utilisation_bin_ps - 1) / r.utilisation_bin_ps);
  for (const NodeUtilisation& u : r.utilisation) {
    n = std::max(n, u.worker.bins());
    for (const auto& t : u.routers) n = std::max(n, t.bins());
  }
  return n;
}

namespace {

struct Shares {
  double compute, worker_other, routers;
};

Shares shares(const NodeUtilisation& u, std::size_t bin, std::uint64_t bin_ps) {
  const double w = static_cast<double>(bin_ps);
  double routers = 0;
  for (const auto& t : u.routers) routers += static_cast<double>(t.busy_ps(bin, Priority::high) + t.busy_ps(bin, Priority::low));
  return {static_cast<double>(u.worker.busy_ps(bin, Priority::low)) / w,
          static_cast<double>(u.worker.busy_ps(bin, Priority::high)) / w,
          u.routers.empty() ? 0.0 : routers / (w * static_cast<double>(u.routers.size()))};
}

std::string xml_escaped(const std::string& t) {
  std::string o;
  for (char c : t) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace

std::string utilisation_csv(const Config& config, const MachineReport& r) {
  const std::uint64_t bin_ps = r.utilisation_bin_ps;
  std::ostringstream os;
  os << "time_s,worker,row,col,compute,worker_other,routers\n";
  const std::size_t bins = utilisation_bins(r);
  for (std::size_t b = 0; b < bins; ++b) {
    const std::string t = fixed(static_cast<double>(b * bin_ps) * 1e-12, 9);
    for (std::size_t n = 0; n < r.utilisation.size(); ++n) {
      const Shares s = shares(r.utilisation[n], b, bin_ps);
      os << t << ',' << n << ',' << n / static_cast<std::size_t>(config.grid.cols) << ','
         << n % static_cast<std::size_t>(config.grid.cols) << ',' << fixed(s.compute, 6) << ','
         << fixed(s.worker_other, 6) << ',' << fixed(s.routers, 6) << '\n';
    }
  }
  return os.str();
}

std::string utilisation_svg(const Config& config, const MachineReport& r,
                            const std::string& title) {
  const std::uint64_t bin_ps = r.utilisation_bin_ps;
  const std::size_t bins = std::max<std::size_t>(1, utilisation_bins(r));
  const std::size_t workers = r.utilisation.size();
  const double cell_w = std::clamp(900.0 / static_cast<double>(bins), 0.5, 12.0);
  const double row_h = std::clamp(240.0 / static_cast<double>(std::max<std::size_t>(1, workers)), 1.0, 14.0);
  const double left = 70, top = 40, panel_gap = 46;
  const double plot_w = cell_w * static_cast<double>(bins), panel_h = row_h * static_cast<double>(workers);
  struct Panel {
    const char* name;
    std::function<double(const Shares&)> value;
  };
  std::vector<Panel> panels = {{"compute (worker, low priority)", [](const Shares& s) { return s.compute; }},
                               {"worker, high priority (links, LBU, control, display)",
                                [](const Shares& s) { return s.worker_other; }}};
  if (config.routers_per_worker > 0)
    panels.push_back({"routers (mean of the node's)", [](const Shares& s) { return s.routers; }});
  const double height = top + static_cast<double>(panels.size()) * (panel_h + panel_gap) + 30;
  const double width = left + plot_w + 110;
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fixed(width, 0) << "\" height=\"" << fixed(height, 0)
     << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
     << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
     << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\">" << xml_escaped(title) << "</text>\n";
  // Twenty levels from white to dark blue; a run of equal cells in a row is one rectangle.
  constexpr int levels = 20;
  auto colour = [](int level) {
    const double f = static_cast<double>(level) / levels;
    const int rr = static_cast<int>(255 - f * 235), gg = static_cast<int>(255 - f * 185), bb = static_cast<int>(255 - f * 95);
    char b[16];
    std::snprintf(b, sizeof b, "#%02x%02x%02x", rr, gg, bb);
    return std::string(b);
  };
  const double end_s = static_cast<double>(bins * bin_ps) * 1e-12;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const double y0 = top + static_cast<double>(p) * (panel_h + panel_gap);
    os << "<text x=\"" << left << "\" y=\"" << fixed(y0 - 6, 1) << "\">" << panels[p].name << "</text>\n";
    for (std::size_t n = 0; n < workers; ++n) {
      const double y = y0 + static_cast<double>(n) * row_h;
      std::size_t run_start = 0;
      int run_level = -1;
      auto flush = [&](std::size_t end) {
        if (run_level > 0)
          os << "<rect x=\"" << fixed(left + static_cast<double>(run_start) * cell_w, 2) << "\" y=\"" << fixed(y, 2)
             << "\" width=\"" << fixed(static_cast<double>(end - run_start) * cell_w, 2) << "\" height=\""
             << fixed(row_h, 2) << "\" fill=\"" << colour(run_level) << "\"/>\n";
      };
      for (std::size_t b = 0; b < bins; ++b) {
        const double v = std::clamp(panels[p].value(shares(r.utilisation[n], b, bin_ps)), 0.0, 1.0);
        const int level = static_cast<int>(v * levels + 0.5);
        if (level != run_level) {
          flush(b);
          run_start = b;
          run_level = level;
        }
      }
      flush(bins);
    }
    os << "<rect x=\"" << left << "\" y=\"" << fixed(y0, 1) << "\" width=\"" << fixed(plot_w, 1) << "\" height=\""
       << fixed(panel_h, 1) << "\" fill=\"none\" stroke=\"#444\"/>\n";
    os << "<text x=\"" << left - 6 << "\" y=\"" << fixed(y0 + 9, 1) << "\" text-anchor=\"end\">w0</text>\n";
    os << "<text x=\"" << left - 6 << "\" y=\"" << fixed(y0 + panel_h, 1) << "\" text-anchor=\"end\">w" << workers - 1
       << "</text>\n";
    for (int k = 0; k <= 4; ++k) {
      const double x = left + plot_w * k / 4;
      os << "<text x=\"" << fixed(x, 1) << "\" y=\"" << fixed(y0 + panel_h + 14, 1) << "\" text-anchor=\"middle\">"
         << fixed(end_s * k / 4 * 1e3, 2) << " ms</text>\n";
    }
  }
  // The scale.
  const double sx = left + plot_w + 20;
  for (int l = 0; l <= levels; ++l)
    os << "<rect x=\"" << fixed(sx, 1) << "\" y=\"" << fixed(top + (levels - l) * 8.0, 1)
       << "\" width=\"14\" height=\"8\" fill=\"" << colour(l) << "\"/>\n";
  os << "<text x=\"" << fixed(sx + 18, 1) << "\" y=\"" << fixed(top + 8, 1) << "\">100 %</text>\n"
     << "<text x=\"" << fixed(sx + 18, 1) << "\" y=\"" << fixed(top + levels * 8.0 + 8, 1) << "\">0 %</text>\n"
     << "</svg>\n";
  return os.str();
}

}  // namespace transray::hw::platform
