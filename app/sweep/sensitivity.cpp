#include "sweep/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "render/output.h"

namespace transray::app::sweep {

const nlohmann::json* value_at(const nlohmann::json& doc, const std::string& dotted) {
  std::string pointer = "/" + dotted;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  const nlohmann::json::json_pointer p(pointer);
  return doc.is_object() && doc.contains(p) ? &doc.at(p) : nullptr;
}

namespace {
std::optional<double> number_at(const nlohmann::json& doc, const std::string& dotted) {
  const nlohmann::json* v = value_at(doc, dotted);
  if (!v || !v->is_number()) return std::nullopt;
  return v->get<double>();
}

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (!end || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string text(const char* format, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
}  // namespace

std::optional<double> factor_value(const nlohmann::json& doc, const Axis& a) {
  const std::vector<std::string> fields = fields_of(a);
  if (fields.size() != 1) return std::nullopt;
  if (const auto v = number_at(doc, "machine." + fields.front())) return v;
  if (a.render_option) return number_at(doc, fields.front());
  return std::nullopt;
}

Sensitivity sensitivity(double m0, double m, std::optional<double> v0, std::optional<double> v) {
  Sensitivity s;
  if (!(m0 > 0) || !(m > 0)) return s;
  s.ratio = text("%.6g", m / m0);
  if (v0 && v && *v0 > 0 && *v > 0 && *v != *v0) s.elasticity = text("%.3f", std::log(m / m0) / std::log(*v / *v0));
  return s;
}

namespace {
// A row's value of metric number `mi`, if it ran and the value is a number.
std::optional<double> metric_value(const Row& r, std::size_t mi) {
  return r.status == "ok" && mi < r.metrics.size() ? number(r.metrics[mi]) : std::nullopt;
}
std::size_t metric_index(const Table& t, const std::string& metric) {
  return static_cast<std::size_t>(std::find(t.metrics.begin(), t.metrics.end(), metric) - t.metrics.begin());
}
}  // namespace

void fill_sensitivity(Table& t, const std::string& metric, const std::vector<const nlohmann::json*>& docs) {
  t.sensitivity_metric = metric;
  if (t.rows.empty()) return;
  const std::size_t mi = metric_index(t, metric);
  const double m0 = metric_value(t.rows.front(), mi).value_or(0);
  const nlohmann::json none;
  const auto doc = [&](std::size_t i) -> const nlohmann::json& { return i < docs.size() && docs[i] ? *docs[i] : none; };
  for (std::size_t i = 1; i < t.rows.size(); ++i) {
    Row& r = t.rows[i];
    const std::size_t k = first_set_axis(r.point);
    if (k >= t.axes.size()) continue;
    // The first axis stands for its linked axes.
    const Sensitivity s = sensitivity(m0, metric_value(r, mi).value_or(0), factor_value(doc(0), t.axes[k]),
                                      factor_value(doc(i), t.axes[k]));
    r.vs_base = s.ratio;
    r.elasticity = s.elasticity;
  }
}

std::vector<FactorChanges> ranked_changes(const Table& t, const std::string& metric) {
  const std::size_t mi = metric_index(t, metric);
  const double base = t.rows.empty() ? 0 : metric_value(t.rows.front(), mi).value_or(0);
  std::vector<FactorChanges> out;
  std::map<std::size_t, std::size_t> at;  // first axis -> index in out
  for (std::size_t i = 1; i < t.rows.size() && base > 0; ++i) {
    const Row& r = t.rows[i];
    const auto v = metric_value(r, mi);
    if (!v) continue;
    const std::size_t first = first_set_axis(r.point);
    auto [it, fresh] = at.emplace(first, out.size());
    if (fresh) out.push_back({first < t.axes.size() ? t.axes[first].name : "", {}, 0});
    FactorChanges& f = out[it->second];
    const double change = 100.0 * (*v / base - 1);
    f.points.push_back({point_label(t.axes, r.point), r.point.values[first], change, r.elasticity});
    f.largest = std::max(f.largest, std::fabs(change));
  }
  std::stable_sort(out.begin(), out.end(), [](const FactorChanges& a, const FactorChanges& b) { return a.largest > b.largest; });
  return out;
}

std::string ranking_text(const Table& t, const std::string& metric) {
  const std::size_t mi = metric_index(t, metric);
  const std::optional<double> base = t.rows.empty() ? std::nullopt : metric_value(t.rows.front(), mi);
  std::ostringstream o;
  o << "base " << metric << " " << (base ? text("%.9g", *base) : std::string("(none)"))
    << "; the factors by the larger change of it:\n";
  const std::vector<FactorChanges> ranked = ranked_changes(t, metric);
  std::size_t widest = 0;
  for (const FactorChanges& f : ranked) widest = std::max(widest, f.name.size());
  for (const FactorChanges& f : ranked) {
    o << f.name << std::string(widest + 2 - f.name.size(), ' ');
    for (const PointChange& p : f.points)
      o << "  " << p.value << ": " << text("%+.2f", p.change) << " % (elasticity "
        << (p.elasticity.empty() ? "-" : p.elasticity) << ")";
    o << "\n";
  }
  return o.str();
}

std::string to_tornado_svg(const Table& t, const std::string& metric) {
  const std::size_t mi = metric_index(t, metric);
  const double base = t.rows.empty() ? 0 : metric_value(t.rows.front(), mi).value_or(0);
  // A bar a point, each factor's values together, the factor that moves the metric most first.
  std::vector<PointChange> bars;
  std::size_t widest = 0;
  double span = 0;
  for (const FactorChanges& f : ranked_changes(t, metric))
    for (const PointChange& b : f.points) {
      bars.push_back(b);
      widest = std::max(widest, b.label.size());
      span = std::max(span, std::fabs(b.change));
    }
  if (!(span > 0)) span = 1;
  // Labels on the left (about 7 px a character at 12 px sans-serif), the bars either side
  // of a zero line, 22 px a bar, 60 px beside the longest bars for their figures.
  const double L = 16 + 7.0 * static_cast<double>(widest), pw = 440, T = 48, bar = 22;
  const double W = L + pw + 130, H = T + bar * static_cast<double>(bars.size()) + 46;
  const double zero = L + 60 + pw / 2;
  const auto X = [&](double change) { return zero + (pw / 2) * change / span; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"16\" y=\"22\" font-size=\"14\">" << render::xml_escaped(metric)
    << ": change against the base point, one factor at a time"
    << (base > 0 ? " (base " + text("%.6g", base) + ")" : std::string(", no base value")) << "</text>\n";
  for (double c : {-span, -span / 2, 0.0, span / 2, span}) {
    o << "<line x1=\"" << X(c) << "\" y1=\"" << T - 6 << "\" x2=\"" << X(c) << "\" y2=\"" << H - 40 << "\" stroke=\""
      << (c == 0 ? "black" : "#ddd") << "\"/>\n<text x=\"" << X(c) << "\" y=\"" << H - 24
      << "\" text-anchor=\"middle\">" << (c == 0 ? std::string("0 %") : text("%+.3g %%", c)) << "</text>\n";
  }
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const double y = T + bar * static_cast<double>(i);
    const double x0 = std::min(zero, X(bars[i].change)), x1 = std::max(zero, X(bars[i].change));
    o << "<text x=\"" << L - 8 << "\" y=\"" << y + 15 << "\" text-anchor=\"end\">" << render::xml_escaped(bars[i].label)
      << "</text>\n<rect x=\"" << x0 << "\" y=\"" << y + 3 << "\" width=\"" << std::max(1.0, x1 - x0)
      << "\" height=\"" << bar - 6 << "\" fill=\"" << (bars[i].change >= 0 ? "#d62728" : "#1f77b4") << "\"/>\n"
      << "<text x=\"" << (bars[i].change >= 0 ? x1 + 4 : x0 - 4) << "\" y=\"" << y + 15 << "\" text-anchor=\""
      << (bars[i].change >= 0 ? "start" : "end") << "\">" << text("%+.3g %%", bars[i].change) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace transray::app::sweep
