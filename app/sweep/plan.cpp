#include "sweep/plan.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "platform/machine_options.h"

namespace transray::app::sweep {

bool is_render_option(const std::string& name) {
  static const char* const names[] = {"arch",      "grid",  "strategy", "routers", "link",
                                      "link-rate", "fidelity", "resolution", "spp", "depth",
                                      "precision", "seed",  "threads", "subregions",
                                      "shadow-cache"};
  return std::find(std::begin(names), std::end(names), name) != std::end(names);
}

int scene_axis(const std::vector<Axis>& axes) {
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (axes[k].name == "scene") return static_cast<int>(k);
  return -1;
}

std::string point_scene(const std::vector<Axis>& axes, const Point& p, const std::string& scene) {
  const int k = scene_axis(axes);
  return k < 0 ? scene : p.values[static_cast<std::size_t>(k)];
}

namespace {

// A whole number, as a user would write it; else the fewest digits that give v back
// within the steps' own rounding (15 significant digits: 0.1:0.3:0.1 gives 0.3, not
// 0.30000000000000004).
std::string number_text(double v) {
  char t[40];
  if (std::fabs(v) < 1e15 && v == std::floor(v)) std::snprintf(t, sizeof t, "%.0f", v);
  else std::snprintf(t, sizeof t, "%.15g", v);
  return t;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  std::size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && std::isfinite(v);
}

// START:STOP:STEP (arithmetic) or START:STOP:xFACTOR (geometric), both ends included
// when a step lands on STOP; appends the values to `out`.  Throws with what was expected.
void expand_range(const std::string& spec, const std::string& v, std::vector<std::string>& out) {
  const auto c1 = v.find(':'), c2 = v.find(':', c1 + 1);
  const std::string why = "--vary " + spec + ": '" + v + "': expected START:STOP:STEP or START:STOP:xFACTOR (numbers)";
  if (c2 == std::string::npos || v.find(':', c2 + 1) != std::string::npos) throw std::invalid_argument(why);
  double a = 0, b = 0, step = 0;
  std::string st = v.substr(c2 + 1);
  const bool geometric = !st.empty() && (st[0] == 'x' || st[0] == '*');
  if (geometric) st.erase(0, 1);
  if (!parse_number(v.substr(0, c1), a) || !parse_number(v.substr(c1 + 1, c2 - c1 - 1), b) || !parse_number(st, step))
    throw std::invalid_argument(why);
  const bool up = b >= a;
  if (geometric ? (a <= 0 || b <= 0 || step <= 0 || step == 1 || (step > 1) != up) && a != b
                : (step == 0 || (step > 0) != up) && a != b)
    throw std::invalid_argument("--vary " + spec + ": '" + v + "': the " + (geometric ? "factor" : "step") +
                                " must go from START towards STOP");
  const double slack = 1e-9 * std::max(std::fabs(a), std::fabs(b));  // STOP reached despite rounding
  for (std::size_t k = 0;; ++k) {
    const double x = geometric ? a * std::pow(step, static_cast<double>(k)) : a + static_cast<double>(k) * step;
    if (up ? x > b + slack : x < b - slack) break;
    if (out.size() >= 10000) throw std::invalid_argument("--vary " + spec + ": '" + v + "' has more than 10000 values");
    out.push_back(number_text(std::fabs(x - b) <= slack ? b : x));
    if (a == b) break;
  }
}

}  // namespace

Axis parse_axis(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--vary " + spec + ": expected NAME=VALUE1,VALUE2,...");
  Axis a;
  a.name = spec.substr(0, eq);
  if (a.name.rfind("--", 0) == 0) a.name.erase(0, 2);  // --vary --grid=... reads the same
  a.render_option = is_render_option(a.name);
  std::string rest = spec.substr(eq + 1);
  std::size_t from = 0;
  for (;;) {
    const auto comma = rest.find(',', from);
    const std::string v = rest.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (v.empty()) throw std::invalid_argument("--vary " + spec + ": empty value (expected NAME=VALUE1,VALUE2,...)");
    // A range, except on the scene axis (a file name may hold a colon).
    if (v.find(':') != std::string::npos && a.name != "scene") expand_range(spec, v, a.values);
    else a.values.push_back(v);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return a;
}

namespace {
// The factor of a relative value (x0.5, *2), or nullopt.
std::optional<double> relative_factor(const std::string& v) {
  double f = 0;
  if (v.size() < 2 || (v[0] != 'x' && v[0] != '*') || v.find(':') != std::string::npos) return std::nullopt;
  if (!parse_number(v.substr(1), f)) return std::nullopt;
  return f;
}
}  // namespace

bool has_relative_values(const std::vector<Axis>& axes) {
  for (const Axis& a : axes)
    for (const std::string& v : a.values)
      if (relative_factor(v)) return true;
  return false;
}

void resolve_relative_values(std::vector<Axis>& axes,
                             const std::function<std::optional<BaseValue>(const std::string& field)>& base) {
  for (Axis& a : axes)
    for (std::string& v : a.values) {
      const std::optional<double> f = relative_factor(v);
      if (!f) continue;
      const std::string at = "--vary " + a.name + "=" + v + ": ";
      const std::vector<std::string> fields = fields_of(a);
      if (a.name == "scene" || fields.size() != 1 || (a.render_option && fields.front() == a.name))
        throw std::invalid_argument(at + "a relative value needs a machine field (its value in the machine file is the base)");
      if (!(*f > 0)) throw std::invalid_argument(at + "the factor must be a positive number");
      const std::optional<BaseValue> b = base(fields.front());
      if (!b) throw std::invalid_argument(at + "the machine file gives " + fields.front() + " no number to scale");
      const double x = b->value * *f;
      v = b->whole ? number_text(std::round(x)) : number_text(x);
    }
}

std::vector<Axis> parse_vary(const std::string& spec, int group) {
  // The parts: whitespace-separated words, a word without '=' joined to the one before.
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (i < spec.size()) {
    while (i < spec.size() && std::isspace(static_cast<unsigned char>(spec[i]))) ++i;
    std::size_t j = i;
    while (j < spec.size() && !std::isspace(static_cast<unsigned char>(spec[j]))) ++j;
    if (j > i) {
      const std::string word = spec.substr(i, j - i);
      if (word.find('=') == std::string::npos && !parts.empty()) parts.back() += spec.substr(i - 1, j - i + 1);
      else parts.push_back(word);
    }
    i = j;
  }
  if (parts.empty()) throw std::invalid_argument("--vary '" + spec + "': expected NAME=VALUE1,VALUE2,...");
  std::vector<Axis> axes;
  for (const std::string& p : parts) {
    axes.push_back(parse_axis(p));
    axes.back().group = group;
    if (axes.back().values.size() != axes.front().values.size())
      throw std::invalid_argument("--vary '" + spec + "': " + axes.front().name + " has " +
                                  std::to_string(axes.front().values.size()) + " values and " + axes.back().name +
                                  " " + std::to_string(axes.back().values.size()) +
                                  ": axes of one --vary change together, so give each as many");
  }
  return axes;
}

std::vector<std::string> fields_of(const Axis& a) {
  if (a.name == "grid") return {"grid.rows", "grid.cols"};
  if (a.name == "routers") return {"routers_per_worker"};
  if (a.name == "link") return {"link.protocol"};
  if (a.name == "link-rate") return {"link.rate"};
  if (a.name == "fidelity") return {"link.fidelity"};
  return {a.name};
}

namespace {
// The first setting both axes set, "" if none.
std::string shared_field(const Axis& a, const Axis& b) {
  const std::vector<std::string> fb = fields_of(b);
  for (const std::string& f : fields_of(a))
    if (std::find(fb.begin(), fb.end(), f) != fb.end()) return f;
  return "";
}
}  // namespace

namespace {
// The factors of a sweep: each group's axes (linked axes move as one), at the place of
// its first, checked: no two axes set one setting (the point would claim one value and
// run the other, as the later option wins), and linked axes have as many values each.
std::vector<std::vector<std::size_t>> factors(const std::vector<Axis>& axes) {
  if (axes.empty()) throw std::invalid_argument("nothing to sweep: give at least one --vary NAME=V1,V2,...");
  for (std::size_t i = 0; i < axes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (const std::string f = shared_field(axes[i], axes[j]); !f.empty())
        throw std::invalid_argument("--vary " + axes[j].name + " and --vary " + axes[i].name + " both set " + f +
                                    ": give all its values in one axis");
  std::vector<std::vector<std::size_t>> digits;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    auto same = std::find_if(digits.begin(), digits.end(), [&](const std::vector<std::size_t>& d) {
      return axes[k].group >= 0 && axes[d.front()].group == axes[k].group;
    });
    if (same == digits.end()) digits.push_back({k});
    else if (axes[k].values.size() != axes[same->front()].values.size())
      throw std::invalid_argument("linked axes " + axes[same->front()].name + " and " + axes[k].name +
                                  " have different numbers of values");
    else same->push_back(k);
  }
  return digits;
}
}  // namespace

std::vector<Point> expand_one_at_a_time(const std::vector<Axis>& axes, std::size_t max_points) {
  const std::vector<std::vector<std::size_t>> digits = factors(axes);
  if (scene_axis(axes) >= 0)
    throw std::invalid_argument("--one-at-a-time changes settings of one scene: vary the scene in a full sweep");
  std::vector<Point> points(1);
  points[0].values.assign(axes.size(), "");  // the base: every setting as the machine file and defaults have it
  for (const auto& d : digits)
    for (std::size_t v = 0; v < axes[d.front()].values.size(); ++v) {
      if (points.size() >= max_points)
        throw std::invalid_argument("more than " + std::to_string(max_points) + " points: narrow the --vary axes");
      Point p;
      p.values.assign(axes.size(), "");
      for (std::size_t k : d) p.values[k] = axes[k].values[v];
      points.push_back(std::move(p));
    }
  return points;
}

std::size_t first_set_axis(const Point& p) {
  return static_cast<std::size_t>(
      std::find_if(p.values.begin(), p.values.end(), [](const std::string& v) { return !v.empty(); }) -
      p.values.begin());
}

std::vector<Point> expand(const std::vector<Axis>& axes, std::size_t max_points) {
  // The digits of the product: one a factor.
  const std::vector<std::vector<std::size_t>> digits = factors(axes);
  std::size_t n = 1;
  for (const auto& d : digits) {
    n *= axes[d.front()].values.size();
    if (n > max_points)
      throw std::invalid_argument("more than " + std::to_string(max_points) + " points: narrow the --vary axes");
  }
  std::vector<Point> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t rest = i;
    points[i].values.resize(axes.size());
    for (std::size_t g = digits.size(); g-- > 0;) {
      const std::size_t size = axes[digits[g].front()].values.size();
      for (std::size_t k : digits[g]) points[i].values[k] = axes[k].values[rest % size];
      rest /= size;
    }
  }
  return points;
}

std::string fixed_option_conflict(const std::vector<Axis>& axes, const std::vector<std::string>& fixed) {
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    const std::string& t = fixed[i];
    if (t.rfind("--", 0) != 0) continue;
    const auto eq = t.find('=');
    Axis set_here;
    set_here.name = t.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    if (set_here.name == "set") {  // --set FIELD=V or --set=FIELD=V
      const std::string kv = eq != std::string::npos ? t.substr(eq + 1) : i + 1 < fixed.size() ? fixed[i + 1] : "";
      set_here.name = kv.substr(0, kv.find('='));
    }
    for (const Axis& a : axes)
      if (const std::string f = shared_field(set_here, a); !f.empty())
        return "'" + t + (eq == std::string::npos && i + 1 < fixed.size() ? " " + fixed[i + 1] : "") +
               "' after -- sets " + f + ", which --vary " + a.name + " varies (it would override every point)";
  }
  return "";
}

std::vector<std::string> point_arguments(const std::vector<Axis>& axes, const Point& p) {
  std::vector<std::string> args;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (axes[k].name == "scene") continue;  // the SCENE itself
    if (p.values[k].empty()) continue;      // one at a time: this axis is at its default here
    if (axes[k].render_option) {
      args.push_back("--" + axes[k].name);
      args.push_back(p.values[k]);
    } else {
      args.push_back("--set");
      args.push_back(axes[k].name + "=" + p.values[k]);
    }
  }
  return args;
}

std::vector<std::string> native_arguments(const std::vector<std::string>& args) {
  auto is_machine = [](const std::string& a) {
    const std::string name = a.substr(0, a.find('='));
    if (name == "--arch" || name == "--progress") return true;
    for (const char* m : hw::platform::machine_only_options)
      if (name == m) return true;
    return false;
  };
  std::vector<std::string> out{"--native"};
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (is_machine(args[i])) {
      if (args[i].find('=') == std::string::npos) ++i;  // its value is the next argument
      continue;
    }
    if (args[i] == "--native") continue;
    out.push_back(args[i]);
  }
  return out;
}

namespace {
// A fixed option's name, for both "--name value" (the value next) and "--name=value".
struct OptionAt {
  std::string name;
  bool joined;  // "--name=value"
};
OptionAt option_at(const std::vector<std::string>& args, std::size_t i) {
  const std::string& a = args[i];
  const auto eq = a.find('=');
  if (eq != std::string::npos) return {a.substr(0, eq), true};
  return {a, false};
}
// The per-point file of each output option a sweep takes after --.
const char* point_output_ext(const std::string& name) {
  if (name == "--vcd") return "vcd";
  if (name == "--timeline") return "timeline.csv";
  if (name == "--timeline-svg") return "timeline.svg";
  if (name == "--timeline-links") return "timeline-links.csv";
  if (name == "--network-svg") return "network.svg";
  return nullptr;
}
}  // namespace

std::string fixed_output_refusal(const std::vector<std::string>& fixed) {
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    const std::string name = option_at(fixed, i).name;
    if (name == "--out" || name == "--stats")
      return "'" + name + "' after --: the sweep writes each point's image and statistics itself (DIR/points/NNN.png, "
             "NNN.json)";
  }
  return "";
}

std::vector<std::string> with_point_outputs(const std::vector<std::string>& fixed,
                                            const std::function<std::string(const char* ext)>& file) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    const OptionAt o = option_at(fixed, i);
    const char* ext = point_output_ext(o.name);
    if (!ext) {
      out.push_back(fixed[i]);
      continue;
    }
    out.push_back(o.name);
    out.push_back(file(ext));
    if (!o.joined) ++i;  // the value given, replaced
  }
  return out;
}

std::string point_label(const std::vector<Axis>& axes, const Point& p) {
  std::string s;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (p.values[k].empty()) continue;
    if (!s.empty()) s += ' ';
    s += axes[k].name + "=" + p.values[k];
  }
  return s.empty() ? "base" : s;
}

}  // namespace transray::app::sweep
