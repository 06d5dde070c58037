#include "sweep/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "render/output.h"

namespace transray::app::sweep {

const std::vector<std::string>& default_metrics() {
  static const std::vector<std::string> m = {
      "simulated_seconds",     "last_pixel_seconds",    "parallel_efficiency",  "charged_work_seconds", "rays.total",
      "messages.link_messages", "links.busiest_utilisation", "trace_seconds",   "host_seconds"};
  return m;
}

std::string metric_text(const nlohmann::json& doc, const std::string& path) {
  const nlohmann::json* j = &doc;
  std::size_t from = 0;
  for (;;) {
    const auto dot = path.find('.', from);
    const std::string key = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!j->is_object() || !j->contains(key)) return "";
    j = &(*j)[key];
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  if (j->is_number_integer() || j->is_number_unsigned()) return j->dump();
  if (j->is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", j->get<double>());
    return buf;
  }
  if (j->is_string()) return j->get<std::string>();
  if (j->is_boolean()) return j->get<bool>() ? "true" : "false";
  return j->dump();  // an object or array: its JSON
}

// The machine is deterministic: a metric that does not repeat is a bug worth seeing.
Row row_of_runs(const Point& point, const std::vector<Run>& runs, const std::vector<std::string>& metrics) {
  Row r;
  r.point = point;
  const auto bad = std::find_if(runs.begin(), runs.end(), [](const Run& x) { return x.status != 0; });
  if (runs.empty() || bad != runs.end()) {
    r.status = runs.empty() || bad->status < 0 ? "not run" : "exit " + std::to_string(bad->status) + ": " + bad->first_line;
    r.metrics.assign(metrics.size(), "");
    if (!runs.empty()) r.host_seconds = bad->wall;
    return r;
  }
  auto host_time = [](const Run& x) {
    const nlohmann::json* h = x.doc.is_object() && x.doc.contains("host_seconds") ? &x.doc["host_seconds"] : nullptr;
    return h && h->is_number() ? h->get<double>() : x.wall;
  };
  std::size_t fastest = 0;
  for (std::size_t k = 1; k < runs.size(); ++k)
    if (host_time(runs[k]) < host_time(runs[fastest])) fastest = k;
  r.host_seconds =
      std::min_element(runs.begin(), runs.end(), [](const Run& x, const Run& y) { return x.wall < y.wall; })->wall;
  for (const std::string& m : metrics) {
    const bool host = host_measured(m);
    r.metrics.push_back(metric_text(runs[host ? fastest : 0].doc, m));
    if (host) continue;
    for (std::size_t k = 1; k < runs.size() && r.status == "ok"; ++k)
      if (metric_text(runs[k].doc, m) != r.metrics.back()) r.status = "differs across repeats: " + m;
  }
  return r;
}

namespace {

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::vector<std::string> header(const Table& t) {
  std::vector<std::string> h{"point"};
  for (const Axis& a : t.axes) h.push_back(a.name);
  for (const std::string& m : t.metrics) h.push_back(m);
  if (!t.sensitivity_metric.empty()) {
    h.push_back(t.sensitivity_metric + "/base");
    h.push_back("elasticity");
  }
  h.push_back("image");
  if (t.native_column) h.push_back("native");
  h.push_back("status");
  h.push_back("point_wall_seconds");
  return h;
}

std::vector<std::string> cells(const Table& t, std::size_t i) {
  const Row& r = t.rows[i];
  std::vector<std::string> c{std::to_string(i + 1)};
  for (const std::string& v : r.point.values) c.push_back(v);
  for (const std::string& v : r.metrics) c.push_back(v);
  if (!t.sensitivity_metric.empty()) {
    c.push_back(r.vs_base);
    c.push_back(r.elasticity);
  }
  c.push_back(r.image);
  if (t.native_column) c.push_back(r.native);
  c.push_back(r.status);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", r.host_seconds);
  c.push_back(buf);
  return c;
}

bool number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}

}  // namespace

std::string to_csv(const Table& t) {
  std::ostringstream o;
  auto line = [&o](const std::vector<std::string>& v) {
    for (std::size_t k = 0; k < v.size(); ++k) o << (k ? "," : "") << csv_cell(v[k]);
    o << "\n";
  };
  line(header(t));
  for (std::size_t i = 0; i < t.rows.size(); ++i) line(cells(t, i));
  return o.str();
}

std::string to_markdown(const Table& t) {
  std::ostringstream o;
  const auto h = header(t);
  o << "|";
  for (const auto& c : h) o << " " << c << " |";
  o << "\n|";
  for (std::size_t k = 0; k < h.size(); ++k) o << "---|";
  o << "\n";
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    o << "|";
    for (auto c : cells(t, i)) {
      for (char& ch : c)
        if (ch == '|') ch = '/';
      o << " " << c << " |";
    }
    o << "\n";
  }
  return o.str();
}

namespace {
// A value as the plot shows it: a scene by its file name (the table keeps the path).
std::string shown(const Axis& axis, const std::string& value) {
  if (axis.name != "scene") return value;
  const auto slash = value.find_last_of('/');
  return slash == std::string::npos ? value : value.substr(slash + 1);
}
}  // namespace

std::string to_svg(const Table& t, const std::string& metric) {
  const auto mi = static_cast<std::size_t>(std::find(t.metrics.begin(), t.metrics.end(), metric) - t.metrics.begin());
  const Axis& x_axis = t.axes.front();
  // One series per combination of the other axes, in first-seen order.
  std::vector<std::string> series_names;
  std::map<std::string, std::vector<std::pair<std::size_t, double>>> series;
  double y_max = 0;
  for (const Row& r : t.rows) {
    double v;
    if (mi >= r.metrics.size() || !number(r.metrics[mi], v)) continue;
    std::string name;
    for (std::size_t k = 1; k < t.axes.size(); ++k) {
      if (t.axes[k].group >= 0 && t.axes[k].group == x_axis.group) continue;  // moves with x
      name += (name.empty() ? "" : " ") + t.axes[k].name + "=" + shown(t.axes[k], r.point.values[k]);
    }
    if (!series.count(name)) series_names.push_back(name);
    const auto xi = static_cast<std::size_t>(
        std::find(x_axis.values.begin(), x_axis.values.end(), r.point.values[0]) - x_axis.values.begin());
    series[name].push_back({xi, v});
    y_max = std::max(y_max, v);
  }
  if (!(y_max > 0)) y_max = 1;
  // A "nice" top for the y axis: 1, 2 or 5 times a power of ten, at least the maximum.
  const double mag = std::pow(10.0, std::floor(std::log10(y_max)));
  double top = mag;
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * mag >= y_max) {
      top = f * mag;
      break;
    }
  // The legend beside the plot is as wide as its longest name and as tall as its list
  // (about 7 px a character at 12 px sans-serif, 18 px a line), so no name is cut off.
  std::size_t longest = 0;
  for (const std::string& n : series_names) longest = std::max(longest, n.size());
  const std::size_t nx = x_axis.values.size();
  // The x axis's labels: level if each fits the space between two ticks, else turned by
  // 35 degrees (ending at their tick), with the margins below and left made to hold them.
  std::vector<std::string> ticks;
  std::size_t widest = 0;
  for (const std::string& v : x_axis.values) {
    ticks.push_back(shown(x_axis, v));
    widest = std::max(widest, ticks.back().size());
  }
  const double pw = 430, spacing = nx > 1 ? pw / static_cast<double>(nx - 1) : pw;
  const bool turned = 7.0 * static_cast<double>(widest) > spacing - 6;
  const double label_w = 7.0 * static_cast<double>(widest);
  const double first_w = ticks.empty() ? 0 : 7.0 * static_cast<double>(ticks.front().size());
  const double L = turned ? std::max(90.0, 0.82 * first_w + 12) : 90, T = 40;
  const double B = turned ? 60 + 0.57 * label_w : 60;
  const double R = std::max(200.0, 24 + 7.0 * static_cast<double>(longest));
  const double W = L + pw + R, H = T + B + std::max(340.0, 18.0 * static_cast<double>(series_names.size()) + 10);
  const double ph = H - T - B;
  auto X = [&](std::size_t i) { return L + (nx > 1 ? pw * static_cast<double>(i) / static_cast<double>(nx - 1) : pw / 2); };
  auto Y = [&](double v) { return T + ph * (1 - v / top); };
  static const char* const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                        "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << L << "\" y=\"22\" font-size=\"14\">" << render::xml_escaped(metric) << " against "
    << render::xml_escaped(x_axis.name) << "</text>\n";
  for (int k = 0; k <= 5; ++k) {
    const double v = top * k / 5, y = Y(v);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    o << "<line x1=\"" << L << "\" y1=\"" << y << "\" x2=\"" << L + pw << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << L - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << buf
      << "</text>\n";
  }
  for (std::size_t i = 0; i < nx; ++i) {
    const double y = T + ph + 18;
    o << "<text x=\"" << X(i) << "\" y=\"" << y << "\" text-anchor=\"" << (turned ? "end" : "middle") << "\"";
    if (turned) o << " transform=\"rotate(-35 " << X(i) << " " << y - 6 << ")\"";
    o << ">" << render::xml_escaped(ticks[i]) << "</text>\n";
  }
  o << "<text x=\"" << L + pw / 2 << "\" y=\"" << H - 14 << "\" text-anchor=\"middle\">" << render::xml_escaped(x_axis.name)
    << "</text>\n<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (std::size_t s = 0; s < series_names.size(); ++s) {
    const char* c = colours[s % (sizeof colours / sizeof *colours)];
    auto pts = series[series_names[s]];
    std::sort(pts.begin(), pts.end());
    o << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"";
    for (const auto& [xi, v] : pts) o << X(xi) << "," << Y(v) << " ";
    o << "\"/>\n";
    for (const auto& [xi, v] : pts) o << "<circle cx=\"" << X(xi) << "\" cy=\"" << Y(v) << "\" r=\"3\" fill=\"" << c << "\"/>\n";
    if (!series_names[s].empty())
      o << "<text x=\"" << L + pw + 12 << "\" y=\"" << T + 14 + 18 * static_cast<double>(s) << "\" fill=\"" << c << "\">"
        << render::xml_escaped(series_names[s]) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace transray::app::sweep
