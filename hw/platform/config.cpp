#include "platform/config.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sched/time_range.h"

namespace transray::hw::platform {

using nlohmann::json;

const char* to_string(Topology t) { return t == Topology::mesh ? "mesh" : "torus"; }
const char* to_string(Allocation a) {
  return a == Allocation::blocked ? "blocked" : a == Allocation::folded ? "folded" : "wrapped";
}
const char* to_string(Strategy s) { return s == Strategy::farm ? "farm" : "distributed"; }
const char* to_string(Subdivision s) { return s == Subdivision::adaptive ? "adaptive" : "uniform"; }
const char* to_string(Network n) { return n == Network::switched ? "switched" : "routers"; }
const char* to_string(LinkProtocol p) { return p == LinkProtocol::ds ? "ds" : "os"; }
const char* to_string(Fidelity f) {
  return f == Fidelity::bit ? "bit" : f == Fidelity::character ? "character" : "message";
}
namespace {

// A value that does not fit its field: the reason, without the key (the caller adds it).
struct BadValue {
  std::string why;
};

std::string q(const std::string& s) { return "'" + s + "'"; }

std::string trim(std::string s) {
  auto sp = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && sp(s.back())) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && sp(s[i])) ++i;
  return s.substr(i);
}

// Parses a whole string as a finite double ("20e6"); the unit suffix, if any, goes to `rest`.
bool parse_real_prefix(const std::string& text, double& v, std::string& rest) {
  const char* b = text.c_str();
  char* e = nullptr;
  errno = 0;
  v = std::strtod(b, &e);
  if (e == b || errno == ERANGE || !std::isfinite(v)) return false;
  rest = trim(std::string(e));
  return true;
}

long long parse_integer_text(const std::string& text) {
  const std::string t = trim(text);
  const char* b = t.c_str();
  char* e = nullptr;
  errno = 0;
  long long v = std::strtoll(b, &e, 10);
  if (t.empty() || *e != '\0' || errno == ERANGE) throw BadValue{"expected an integer, got " + q(text)};
  return v;
}

int to_int(long long v) {
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw BadValue{"integer " + std::to_string(v) + " is out of range"};
  return static_cast<int>(v);
}

// Sizes: "8388608", "8e6", "512KiB", "8MiB", "4 KB".
std::uint64_t parse_bytes_text(const std::string& text) {
  double v;
  std::string unit;
  if (!parse_real_prefix(trim(text), v, unit))
    throw BadValue{"expected a byte count (e.g. 8388608, 512KiB, 8MiB), got " + q(text)};
  double scale = 1;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "KiB") scale = 1024.0;
  else if (unit == "MiB") scale = 1024.0 * 1024;
  else if (unit == "GiB") scale = 1024.0 * 1024 * 1024;
  else if (unit == "KB" || unit == "kB") scale = 1e3;
  else if (unit == "MB") scale = 1e6;
  else if (unit == "GB") scale = 1e9;
  else throw BadValue{"unknown size unit " + q(unit) + " (B, KiB, MiB, GiB, KB, MB, GB)"};
  double b = v * scale;
  if (b < 0) throw BadValue{"a byte count cannot be negative, got " + q(text)};
  if (b != std::floor(b) || b > 1.8e19) throw BadValue{"expected a whole byte count, got " + q(text)};
  return static_cast<std::uint64_t>(b);
}

// Durations: seconds as a number, or a number with a unit ("10us", "2 ms", "1e-5s").
double parse_duration_text(const std::string& text) {
  double v;
  std::string unit;
  if (!parse_real_prefix(trim(text), v, unit))
    throw BadValue{"expected a duration (seconds, or with a unit: 10us, 2ms), got " + q(text)};
  // Divide by the exact power of ten so "10us" is the same double as 10e-6.
  double per_second;
  if (unit.empty() || unit == "s") per_second = 1;
  else if (unit == "ms") per_second = 1e3;
  else if (unit == "us") per_second = 1e6;
  else if (unit == "ns") per_second = 1e9;
  else if (unit == "ps") per_second = 1e12;
  else throw BadValue{"unknown time unit " + q(unit) + " (s, ms, us, ns, ps)"};
  return v / per_second;
}

double parse_real_text(const std::string& text) {
  double v;
  std::string rest;
  if (!parse_real_prefix(trim(text), v, rest) || !rest.empty())
    throw BadValue{"expected a number, got " + q(text)};
  return v;
}

bool parse_bool_text(const std::string& text) {
  std::string t = trim(text);
  if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "0" || t == "no" || t == "off") return false;
  throw BadValue{"expected true or false, got " + q(text)};
}

std::string json_text(const json& j) { return j.dump(); }

// One configurable field: how to set it from JSON and from text, and read it back.
struct Field {
  std::string key;
  std::function<void(Config&, const json&)> set_json;
  std::function<void(Config&, const std::string&)> set_text;
  std::function<json(const Config&)> get;
};

// A whole-number field: JSON integers (or floats with no fraction) and integer text,
// turned into the field's type by `convert`, which refuses what is out of its range;
// `what` names the kind of number in the message for anything else.
template <class Acc, class Convert>
Field whole_field(std::string key, Acc acc, Convert convert, const char* what) {
  return {key,
          [acc, convert, what](Config& c, const json& j) {
            if (j.is_number_integer()) { acc(c) = convert(j.get<long long>()); return; }
            if (j.is_number_float()) {
              const double d = j.get<double>();
              if (d == std::floor(d) && std::fabs(d) < 9e15) { acc(c) = convert(static_cast<long long>(d)); return; }
            }
            throw BadValue{std::string("expected ") + what + ", got " + json_text(j)};
          },
          [acc, convert](Config& c, const std::string& t) { acc(c) = convert(parse_integer_text(t)); },
          [acc](const Config& c) { return json(acc(const_cast<Config&>(c))); }};
}

template <class Acc>
Field int_field(std::string key, Acc acc) {
  return whole_field(std::move(key), acc, to_int, "an integer");
}

// A price in processor cycles: a whole number from 0 (free) to max_cycles.  The bound
// keeps every product of a price and an op count well inside 64 bits.
constexpr long long max_cycles = 1'000'000;

std::uint32_t to_cycles(long long v) {
  if (v < 0 || v > max_cycles)
    throw BadValue{"expected a cycle count from 0 to " + std::to_string(max_cycles) + ", got " + std::to_string(v)};
  return static_cast<std::uint32_t>(v);
}

template <class Acc>
Field cycles_field(std::string key, Acc acc) {
  return whole_field(std::move(key), acc, to_cycles, "a cycle count (a whole number)");
}

template <class Acc>
Field bytes_field(std::string key, Acc acc) {
  return {key,
          [acc](Config& c, const json& j) {
            if (j.is_number_unsigned()) { acc(c) = j.get<std::uint64_t>(); return; }
            if (j.is_number_integer()) throw BadValue{"a byte count cannot be negative, got " + json_text(j)};
            if (j.is_number_float() || j.is_string()) {
              acc(c) = parse_bytes_text(j.is_string() ? j.get<std::string>() : json_text(j));
              return;
            }
            throw BadValue{"expected a byte count, got " + json_text(j)};
          },
          [acc](Config& c, const std::string& t) { acc(c) = parse_bytes_text(t); },
          [acc](const Config& c) { return json(acc(const_cast<Config&>(c))); }};
}

template <class Acc>
Field real_field(std::string key, Acc acc) {
  return {key,
          [acc](Config& c, const json& j) {
            if (!j.is_number()) throw BadValue{"expected a number, got " + json_text(j)};
            acc(c) = j.get<double>();
          },
          [acc](Config& c, const std::string& t) { acc(c) = parse_real_text(t); },
          [acc](const Config& c) { return json(acc(const_cast<Config&>(c))); }};
}

template <class Acc>
Field duration_field(std::string key, Acc acc) {
  return {key,
          [acc](Config& c, const json& j) {
            if (j.is_number()) { acc(c) = j.get<double>(); return; }
            if (j.is_string()) { acc(c) = parse_duration_text(j.get<std::string>()); return; }
            throw BadValue{"expected a duration (seconds, or a string such as \"10us\"), got " + json_text(j)};
          },
          [acc](Config& c, const std::string& t) { acc(c) = parse_duration_text(t); },
          [acc](const Config& c) { return json(acc(const_cast<Config&>(c))); }};
}

template <class Acc>
Field bool_field(std::string key, Acc acc) {
  return {key,
          [acc](Config& c, const json& j) {
            if (!j.is_boolean()) throw BadValue{"expected true or false, got " + json_text(j)};
            acc(c) = j.get<bool>();
          },
          [acc](Config& c, const std::string& t) { acc(c) = parse_bool_text(t); },
          [acc](const Config& c) { return json(acc(const_cast<Config&>(c))); }};
}

template <class Acc>
Field string_field(std::string key, Acc acc) {
  return {key,
          [acc](Config& c, const json& j) {
            if (!j.is_string()) throw BadValue{"expected a string, got " + json_text(j)};
            acc(c) = j.get<std::string>();
          },
          [acc](Config& c, const std::string& t) { acc(c) = t; },
          [acc](const Config& c) { return json(acc(const_cast<Config&>(c))); }};
}

template <class E, class Acc>
Field enum_field(std::string key, Acc acc, std::vector<E> values) {
  auto from = [values](const std::string& t) {
    std::string names;
    for (E v : values) {
      if (t == to_string(v)) return v;
      names += (names.empty() ? "" : ", ") + std::string(to_string(v));
    }
    throw BadValue{"expected one of " + names + ", got " + q(t)};
  };
  return {key,
          [acc, from](Config& c, const json& j) {
            if (!j.is_string()) throw BadValue{"expected a string, got " + json_text(j)};
            acc(c) = from(j.get<std::string>());
          },
          [acc, from](Config& c, const std::string& t) { acc(c) = from(trim(t)); },
          [acc](const Config& c) { return json(to_string(acc(const_cast<Config&>(c)))); }};
}

#define TR_ACC(path) [](Config& c) -> auto& { return c.path; }

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      string_field("name", TR_ACC(name)),
      string_field("description", TR_ACC(description)),
      int_field("grid.rows", TR_ACC(grid.rows)),
      int_field("grid.cols", TR_ACC(grid.cols)),
      enum_field<Topology>("topology", TR_ACC(topology), {Topology::torus, Topology::mesh}),
      int_field("routers_per_worker", TR_ACC(routers_per_worker)),
      enum_field<Strategy>("strategy", TR_ACC(strategy), {Strategy::distributed, Strategy::farm}),
      enum_field<Subdivision>("subdivision", TR_ACC(subdivision),
                              {Subdivision::uniform, Subdivision::adaptive}),
      enum_field<Network>("network", TR_ACC(network), {Network::routers, Network::switched}),
      duration_field("quantum", TR_ACC(quantum)),
      enum_field<LinkProtocol>("link.protocol", TR_ACC(link.protocol), {LinkProtocol::os, LinkProtocol::ds}),
      real_field("link.rate", TR_ACC(link.rate)),
      enum_field<Fidelity>("link.fidelity", TR_ACC(link.fidelity),
                           {Fidelity::message, Fidelity::character, Fidelity::bit}),
      real_field("link.os_ack_delay_bits", TR_ACC(link.os_ack_delay_bits)),
      real_field("link.os_gap_bits", TR_ACC(link.os_gap_bits)),
      duration_field("link.cable_delay_seconds", TR_ACC(link.cable_delay_seconds)),
      int_field("link.ds_rx_buffer_fcts", TR_ACC(link.ds_rx_buffer_fcts)),
      real_field("t800.clock_hz", TR_ACC(t800.clock_hz)),
      bytes_field("t800.onchip_bytes", TR_ACC(t800.onchip_bytes)),
      bytes_field("t800.reserved_onchip_bytes", TR_ACC(t800.reserved_onchip_bytes)),
      bytes_field("t800.external_memory_bytes", TR_ACC(t800.external_memory_bytes)),
      int_field("t800.wait_states", TR_ACC(t800.wait_states)),
      bool_field("t800.rewind_preemption", TR_ACC(t800.rewind_preemption)),
      bool_field("t800.sync_on_communication", TR_ACC(t800.sync_on_communication)),
#define TR_PRICES(prefix, member)                                               \
  cycles_field(prefix ".int_alu", TR_ACC(member.int_alu)),                      \
      cycles_field(prefix ".int_mul", TR_ACC(member.int_mul)),                  \
      cycles_field(prefix ".branch", TR_ACC(member.branch)),                    \
      cycles_field(prefix ".fp_add", TR_ACC(member.fp_add)),                    \
      cycles_field(prefix ".fp_mul", TR_ACC(member.fp_mul)),                    \
      cycles_field(prefix ".fp_div", TR_ACC(member.fp_div)),                    \
      cycles_field(prefix ".fp_sqrt", TR_ACC(member.fp_sqrt)),                  \
      cycles_field(prefix ".fp_cmp", TR_ACC(member.fp_cmp))
      TR_PRICES("t800.cycles.single", t800.cycles_single),
      TR_PRICES("t800.cycles.double", t800.cycles_double),
#undef TR_PRICES
      real_field("t800.fpu_overlap", TR_ACC(t800.fpu_overlap)),
      cycles_field("t800.cycles.switch", TR_ACC(t800.switch_cycles)),
      cycles_field("t800.cycles.preempt", TR_ACC(t800.preempt_cycles)),
      cycles_field("t800.cycles.resume", TR_ACC(t800.resume_cycles)),
      cycles_field("t800.cycles.chan", TR_ACC(t800.chan_cycles)),
      cycles_field("t800.cycles.copy_word", TR_ACC(t800.copy_word_cycles)),
      cycles_field("t800.cycles.link", TR_ACC(t800.link_cycles)),
      cycles_field("t800.cycles.alt", TR_ACC(t800.alt_cycles)),
      cycles_field("t800.cycles.alt_guard", TR_ACC(t800.alt_guard_cycles)),
      cycles_field("t800.cycles.timer", TR_ACC(t800.timer_cycles)),
      cycles_field("t800.cycles.timer_wait", TR_ACC(t800.timer_wait_cycles)),
      int_field("crossbar.ports", TR_ACC(crossbar.ports)),
      real_field("crossbar.hop_delay_bits", TR_ACC(crossbar.hop_delay_bits)),
      duration_field("crossbar.config_seconds", TR_ACC(crossbar.config_seconds)),
      duration_field("ctrlbus.word_seconds", TR_ACC(ctrlbus.word_seconds)),
      duration_field("ctrlbus.arbitration_seconds", TR_ACC(ctrlbus.arbitration_seconds)),
      bool_field("lbu.enabled", TR_ACC(lbu.enabled)),
      duration_field("lbu.poll_seconds", TR_ACC(lbu.poll_seconds)),
      real_field("lbu.disparity", TR_ACC(lbu.disparity)),
      int_field("lbu.min_load", TR_ACC(lbu.min_load)),
      int_field("lbu.max_transfer_rays", TR_ACC(lbu.max_transfer_rays)),
      bytes_field("lbu.cache_bytes", TR_ACC(lbu.cache_bytes)),
      enum_field<fw::LbuPairing>("lbu.pairing", TR_ACC(lbu.pairing), {fw::LbuPairing::extremes, fw::LbuPairing::nearest}),
      enum_field<fw::SwitchedRequest>("switched.request", TR_ACC(switched.request),
                                      {fw::SwitchedRequest::oldest, fw::SwitchedRequest::fullest}),
      bool_field("switched.both_ways", TR_ACC(switched.both_ways)),
      bool_field("display.enabled", TR_ACC(display.enabled)),
      int_field("display.switch_ports", TR_ACC(display.switch_ports)),
      int_field("display.links", TR_ACC(display.links)),
      duration_field("display.poll_seconds", TR_ACC(display.poll_seconds)),
      enum_field<fw::DisplayReply>("display.reply", TR_ACC(display.reply),
                                   {fw::DisplayReply::pixels, fw::DisplayReply::sums}),
      int_field("display.max_per_poll", TR_ACC(display.max_per_poll)),
      int_field("farm.chunk_pixels", TR_ACC(farm.chunk_pixels)),
      int_field("router.buffers_per_class", TR_ACC(router.buffers_per_class)),
      int_field("regions.block", TR_ACC(regions.block)),
      int_field("regions.adaptive_max_primitives", TR_ACC(regions.adaptive_max_primitives)),
      enum_field<Allocation>("regions.allocation", TR_ACC(regions.allocation),
                             {Allocation::wrapped, Allocation::folded, Allocation::blocked}),
      int_field("worker.eye_threshold", TR_ACC(worker.eye_threshold)),
      bool_field("worker.owner_by_entry", TR_ACC(worker.owner_by_entry)),
      bool_field("worker.collect_by_slot", TR_ACC(worker.collect_by_slot)),
      int_field("worker.collect_window", TR_ACC(worker.collect_window)),
      duration_field("worker.poll_seconds", TR_ACC(worker.poll_seconds)),
      int_field("debug.schedule_perturbation", TR_ACC(debug.schedule_perturbation)),
  };
  return f;
}
#undef TR_ACC

const Field* find_field(const std::string& key) {
  for (auto& f : fields())
    if (f.key == key) return &f;
  return nullptr;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string unknown_key_message(const std::string& key) {
  std::string msg = "unknown key " + q(key);
  // A group name given a scalar ("grid": 8) or a near miss ("grid.row").
  std::vector<std::string> under;
  for (auto& f : fields())
    if (f.key.rfind(key + ".", 0) == 0) under.push_back(f.key);
  if (!under.empty()) {
    msg += " (a group: its fields are";
    for (auto& u : under) msg += " " + u;
    return msg + ")";
  }
  std::string best;
  std::size_t bd = 4;
  for (auto& f : fields()) {
    std::size_t d = edit_distance(key, f.key);
    if (d < bd) bd = d, best = f.key;
  }
  if (!best.empty()) msg += " (did you mean " + best + "?)";
  return msg;
}

// 1-based line and column of a byte offset, for JSON errors.
std::pair<int, int> line_column(const std::string& text, std::size_t byte) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') ++line, col = 1;
    else ++col;
  }
  return {line, col};
}

// The byte offset of the key `path` ("grid.rows": key "rows" of the object at key
// "grid") in JSON text that has already parsed, or npos.  nlohmann's DOM keeps no
// positions, so a field's error finds its line by this scan, which runs only then.  It
// tracks strings (escapes included) and nesting; a key inside an array is not found.
std::size_t key_offset(const std::string& text, const std::string& path) {
  struct Level {
    bool object;
    std::string prefix;  // the path of this object ("" at the top)
    bool want_key;
  };
  std::vector<Level> levels;
  std::string last_key;  // the path of the key just read, for an object that follows it
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '{' || ch == '[') {
      // The top object has no path; one inside an array gets one no key can have.
      const std::string prefix = levels.empty() ? std::string() : levels.back().object ? last_key : std::string(1, '\0');
      levels.push_back({ch == '{', prefix, ch == '{'});
    } else if (ch == '}' || ch == ']') {
      if (!levels.empty()) levels.pop_back();
    } else if (ch == ',') {
      if (!levels.empty() && levels.back().object) levels.back().want_key = true;
    } else if (ch == '"') {
      const std::size_t start = i;
      std::string str;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\') ++i;  // an escape: the next character is not the end
        else str += text[i];
      }
      if (!levels.empty() && levels.back().object && levels.back().want_key) {
        Level& l = levels.back();
        l.want_key = false;
        last_key = l.prefix.empty() ? str : l.prefix + "." + str;
        if (last_key == path) return start;
      }
    }
  }
  return std::string::npos;
}

// The top-level key naming the machine file a file starts from (load_text_into).
constexpr const char* extends_key = "extends";
// How deep "extends" may go: far beyond any real chain, short of a runaway.
constexpr std::size_t max_extends_depth = 16;

// Loads the fields of `obj`; `where(key)` is what an error about that key starts with
// (the file, and the key's line and column when they can be found).
void load_object(Config& c, const json& obj, const std::string& prefix, const std::string& origin,
                 const std::function<std::string(const std::string&)>& where) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (prefix.empty() && it.key() == extends_key) continue;  // the file it starts from, loaded first
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const Field* f = find_field(key);
    if (!f) {
      if (it->is_object()) {
        load_object(c, *it, key, origin, where);
        continue;
      }
      throw ConfigError(where(key) + ": " + unknown_key_message(key));
    }
    try {
      f->set_json(c, *it);
    } catch (const BadValue& e) {
      throw ConfigError(where(key) + ": field " + key + ": " + e.why);
    }
    c.set_by[key] = origin;
  }
}


std::string field_origin(const Config& c, const std::string& key) {
  auto it = c.set_by.find(key);
  return it == c.set_by.end() ? "default" : it->second;
}

[[noreturn]] void refuse(const Config& c, const std::string& key, const std::string& why) {
  throw ConfigError(key + " (from " + field_origin(c, key) + "): " + why);
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Where the parser stopped: a SAX pass that accepts everything and records the position
// of the error.  Only for errors whose exception carries no position (a number too large
// for a double, out_of_range 406), so the message can still name line and column.
std::size_t json_error_byte(const std::string& text) {
  struct locator : nlohmann::json_sax<json> {
    std::size_t at = 0;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception&) override {
      at = position;
      return false;
    }
  } sax;
  json::sax_parse(text, &sax);
  return sax.at;
}

// nlohmann's message without its "[json.exception.parse_error.101] parse error at line 1,
// column 5: " prefix (the position is said our way).
std::string json_reason(const json::exception& e) {
  std::string what = e.what();
  if (what.compare(0, 16, "[json.exception.") == 0) {
    const auto close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
  }
  const auto p = what.find(": ");
  if (p != std::string::npos && what.find("parse error") < p) what = what.substr(p + 2);
  return what;
}

}  // namespace

std::vector<std::string> field_keys() {
  std::vector<std::string> k;
  for (auto& f : fields()) k.push_back(f.key);
  return k;
}

void set_field(Config& config, const std::string& key, const std::string& value,
               const std::string& origin) {
  const Field* f = find_field(key);
  if (!f) throw ConfigError(origin + " " + key + "=" + value + ": " + unknown_key_message(key));
  try {
    f->set_text(config, value);
  } catch (const BadValue& e) {
    throw ConfigError(origin + " " + key + "=" + value + ": " + e.why);
  }
  config.set_by[key] = origin;
}

namespace {
void load_file_into(Config& c, const std::string& path, std::vector<std::string>& chain);

// Loads the JSON text of one machine description into `c`: first the file its "extends"
// names (relative to `dir`), then its own fields over that.  `chain` holds the files
// being loaded, outermost first, to refuse a cycle.
void load_text_into(Config& c, const std::string& text, const std::string& origin, const std::filesystem::path& dir,
                    std::vector<std::string>& chain) {
  json j;
  auto malformed = [&](std::size_t byte, const json::exception& e) {
    auto [line, col] = line_column(text, byte > 0 ? byte - 1 : 0);
    return ConfigError(origin + ":" + std::to_string(line) + ":" + std::to_string(col) +
                       ": malformed JSON: " + json_reason(e));
  };
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw malformed(e.byte, e);
  } catch (const json::exception& e) {  // e.g. 1e400: "number overflow parsing '1e400'"
    throw malformed(json_error_byte(text), e);
  }
  if (!j.is_object()) throw ConfigError(origin + ": expected a JSON object of configuration fields");
  const auto where = [&](const std::string& key) {
    const std::size_t at = key_offset(text, key);
    if (at == std::string::npos) return origin;
    const auto [line, col] = line_column(text, at);
    return origin + ":" + std::to_string(line) + ":" + std::to_string(col);
  };
  if (j.contains(extends_key)) {
    const json& e = j[extends_key];
    if (!e.is_string() || e.get<std::string>().empty())
      throw ConfigError(where(extends_key) + ": " + extends_key + ": expected the path of a machine file, got " +
                        json_text(e));
    const std::filesystem::path base = (dir / e.get<std::string>()).lexically_normal();
    if (chain.size() >= max_extends_depth)
      throw ConfigError(where(extends_key) + ": " + extends_key + ": more than " + std::to_string(max_extends_depth) +
                        " files deep");
    std::error_code ec;
    const std::string id = std::filesystem::weakly_canonical(base, ec).string();
    if (std::find(chain.begin(), chain.end(), id) != chain.end()) {
      std::string cycle;
      for (const std::string& f : chain) cycle += f + " -> ";
      throw ConfigError(where(extends_key) + ": " + extends_key + " makes a cycle: " + cycle + id);
    }
    if (!std::filesystem::is_regular_file(base, ec))
      throw ConfigError(where(extends_key) + ": " + extends_key + ": cannot open architecture file " + base.string());
    load_file_into(c, base.string(), chain);
    // A variant is not its base: unless it names itself, it is called by its file's name
    // and described as what it extends.
    if (!j.contains("name")) c.name = std::filesystem::path(origin).stem().string();
    if (!j.contains("description"))
      c.description = "Extends " + base.filename().string() + (c.description.empty() ? "" : ": " + c.description);
  }
  load_object(c, j, "", origin, where);
}

void load_file_into(Config& c, const std::string& path, std::vector<std::string>& chain) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open architecture file");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::error_code ec;
  chain.push_back(std::filesystem::weakly_canonical(path, ec).string());
  load_text_into(c, ss.str(), path, std::filesystem::path(path).parent_path(), chain);
  chain.pop_back();
}
}  // namespace

Config load_config_string(const std::string& text, const std::string& origin) {
  Config c;
  std::vector<std::string> chain;
  load_text_into(c, text, origin, std::filesystem::current_path(), chain);
  return c;
}

Config load_config_file(const std::string& path) {
  Config c;
  std::vector<std::string> chain;
  load_file_into(c, path, chain);
  return c;
}

std::vector<std::string> config_files(const std::string& path) {
  std::vector<std::string> files;
  for (std::string at = path; files.size() <= max_extends_depth;) {
    files.push_back(at);
    std::ifstream in(at, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    const json j = json::parse(ss.str(), nullptr, false);
    if (!in || !j.is_object() || !j.contains(extends_key) || !j[extends_key].is_string()) break;
    at = (std::filesystem::path(at).parent_path() / j[extends_key].get<std::string>()).lexically_normal().string();
  }
  return files;
}

json to_json(const Config& config) {
  json out = json::object();
  for (auto& f : fields()) {
    json* node = &out;
    std::string key = f.key;
    std::size_t p;
    while ((p = key.find('.')) != std::string::npos) {
      node = &(*node)[key.substr(0, p)];
      key = key.substr(p + 1);
    }
    (*node)[key] = f.get(config);
  }
  return out;
}

const std::vector<std::string>& override_options() {
  static const std::vector<std::string> o = {"--set",  "--grid",      "--strategy", "--routers",
                                             "--link", "--link-rate", "--fidelity"};
  return o;
}

std::optional<std::pair<int, int>> parse_grid(const std::string& text) {
  auto x = text.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return std::nullopt;
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 6 &&
           std::all_of(s.begin(), s.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; });
  };
  std::string r = text.substr(0, x), c = text.substr(x + 1);
  if (!digits(r) || !digits(c)) return std::nullopt;
  return std::make_pair(std::stoi(r), std::stoi(c));
}

void apply_overrides(Config& config, const std::vector<Override>& overrides) {
  for (auto& o : overrides) {
    if (o.option == "--set") {
      auto eq = o.value.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ConfigError("--set " + q(o.value) + ": expected KEY=VALUE (e.g. --set grid.rows=4)");
      set_field(config, trim(o.value.substr(0, eq)), o.value.substr(eq + 1), "--set");
    } else if (o.option == "--grid") {
      auto g = parse_grid(o.value);
      if (!g) throw ConfigError("--grid " + q(o.value) + ": expected ROWSxCOLS (e.g. 8x8)");
      set_field(config, "grid.rows", std::to_string(g->first), "--grid");
      set_field(config, "grid.cols", std::to_string(g->second), "--grid");
    } else if (o.option == "--strategy") {
      set_field(config, "strategy", o.value, "--strategy");
    } else if (o.option == "--routers") {
      set_field(config, "routers_per_worker", o.value, "--routers");
    } else if (o.option == "--link") {
      set_field(config, "link.protocol", o.value, "--link");
    } else if (o.option == "--link-rate") {
      set_field(config, "link.rate", o.value, "--link-rate");
    } else if (o.option == "--fidelity") {
      set_field(config, "link.fidelity", o.value, "--fidelity");
    } else {
      throw ConfigError("unknown machine option " + q(o.option));
    }
  }
}

Config load_machine(const std::string& arch_path, const std::vector<Override>& overrides) {
  Config c = load_config_file(arch_path);
  apply_overrides(c, overrides);
  validate(c);
  return c;
}

fw::Attachments attachments(const Config& c) {
  fw::Attachments a;
  a.rays_by_switch = c.network == Network::switched && c.strategy == Strategy::distributed && c.workers() >= 2;
  a.lbu_switch = (c.lbu.enabled || a.rays_by_switch) && c.strategy == Strategy::distributed && c.workers() >= 2;
  a.display_switch = c.display.enabled;
  return a;
}

std::vector<TransputerLinks> node_wiring(const Config& c) {
  std::vector<TransputerLinks> out;
  for (auto& t : fw::node_ports(c.grid.rows, c.grid.cols, c.routers_per_worker, attachments(c)))
    out.push_back({fw::role_name(t.role), t.links});
  return out;
}

void validate(const Config& c) {
  constexpr int links_per_t800 = 4;
  // The firmware's polls wait on the T800 timer, in whole ticks (runtime::ticks_of): a
  // shorter period would silently become one tick.
  const std::string poll_rule = "must be at least 1e-6 s (one tick of the T800's high-priority timer), got ";
  if (c.grid.rows < 1) refuse(c, "grid.rows", "the grid needs at least one row, got " + std::to_string(c.grid.rows));
  if (c.grid.cols < 1) refuse(c, "grid.cols", "the grid needs at least one column, got " + std::to_string(c.grid.cols));
  if (static_cast<long long>(c.grid.rows) * c.grid.cols > 65536)
    refuse(c, "grid.rows", "at most 65536 workers, got " + std::to_string(c.grid.rows) + "x" +
                               std::to_string(c.grid.cols));
  if (c.routers_per_worker < 0)
    refuse(c, "routers_per_worker", "cannot be negative, got " + std::to_string(c.routers_per_worker));
  if (c.routers_per_worker > 2) {
    refuse(c, "routers_per_worker",
           std::to_string(c.routers_per_worker) +
               " routers: at most 2 (a row router and a column router, one per grid dimension)");
  }
  if (c.network == Network::switched) {
    // The crossbar carries the rays: its one link per worker is taken, and no router
    // network is built.
    if (c.strategy != Strategy::distributed)
      refuse(c, "network", "switched carries the distributed strategy's rays between workers; the farm passes none "
                           "(strategy " + std::string(to_string(c.strategy)) + " from " + field_origin(c, "strategy") + ")");
    if (c.lbu.enabled || c.routers_per_worker != 0)
      refuse(c, "network",
             "switched: the crossbar link of each worker carries every ray and there is no router network, so it "
             "needs lbu.enabled=false (from " + field_origin(c, "lbu.enabled") + ") and routers_per_worker=0 (from " +
                 field_origin(c, "routers_per_worker") + "); add --set lbu.enabled=false --routers 0");
  }
  const std::string grid = std::to_string(c.grid.rows) + "x" + std::to_string(c.grid.cols) + " " + to_string(c.topology);
  for (auto& t : node_wiring(c)) {
    if (static_cast<int>(t.links.size()) <= links_per_t800) continue;
    std::string uses;
    for (auto u : t.links) uses += (uses.empty() ? "" : ", ") + std::string(to_string(u));
    std::string hint = c.routers_per_worker < 2
                           ? "; use routers_per_worker = 2 (one router per ring dimension)"
                           : "";
    refuse(c, "routers_per_worker",
           std::to_string(c.routers_per_worker) + " router(s) per worker on a " + grid + ": each " +
               t.role + " needs " + std::to_string(t.links.size()) + " links (" + uses +
               ") but a T800 has 4" + hint);
  }
  // Simulated time is integer picoseconds (docs/links.md "Time"): a quantum or a clock
  // cycle that rounds to 0 ps would silently be something else.
  if (!(c.quantum > 0) || !std::isfinite(c.quantum))
    refuse(c, "quantum", "must be a positive duration, got " + num(c.quantum));
  if (c.quantum < 0.5e-12)
    refuse(c, "quantum", "must be at least 1 ps (the simulation's time resolution), got " + num(c.quantum));
  if (!(c.link.rate > 0) || !std::isfinite(c.link.rate))
    refuse(c, "link.rate", "must be a positive bit rate (bits per second), got " + num(c.link.rate));
  // The link models' own ranges (hw/link/link_params.cpp), said here with the field.
  const long long rate = std::llround(c.link.rate);
  const std::string with_protocol = " with link.protocol " + std::string(to_string(c.link.protocol)) + " (from " +
                                    field_origin(c, "link.protocol") + ")";
  if (c.link.protocol == LinkProtocol::os && rate != 5'000'000 && rate != 10'000'000 && rate != 20'000'000)
    refuse(c, "link.rate", "a T800 OS-link runs at 5e6, 10e6 or 20e6 bit/s" + with_protocol + ", got " + num(c.link.rate));
  if (c.link.protocol == LinkProtocol::ds && (rate < 10'000'000 || rate > 200'000'000))
    refuse(c, "link.rate", "a DS-link runs at 10e6 to 200e6 bit/s" + with_protocol + ", got " + num(c.link.rate));
  if (!(c.link.os_ack_delay_bits >= 0) || !std::isfinite(c.link.os_ack_delay_bits))
    refuse(c, "link.os_ack_delay_bits", "must be zero or more bit times, got " + num(c.link.os_ack_delay_bits));
  if (!(c.link.os_gap_bits >= 0) || !std::isfinite(c.link.os_gap_bits))
    refuse(c, "link.os_gap_bits", "must be zero or more bit times, got " + num(c.link.os_gap_bits));
  if (!(c.link.cable_delay_seconds >= 0) || !std::isfinite(c.link.cable_delay_seconds))
    refuse(c, "link.cable_delay_seconds", "must be zero or more, got " + num(c.link.cable_delay_seconds));
  // The link model's own range (hw/link/link_params.cpp), said here with the field.
  if (c.link.ds_rx_buffer_fcts < 1 || c.link.ds_rx_buffer_fcts > 64)
    refuse(c, "link.ds_rx_buffer_fcts",
           "must be 1 to 64 flow-control tokens (8 characters each), got " + std::to_string(c.link.ds_rx_buffer_fcts));
  if (!(c.t800.clock_hz > 0) || !std::isfinite(c.t800.clock_hz))
    refuse(c, "t800.clock_hz", "must be a positive frequency, got " + num(c.t800.clock_hz));
  if (c.t800.clock_hz > 1e12)
    refuse(c, "t800.clock_hz",
           "must be at most 1e12 Hz (a cycle of at least 1 ps, the simulation's time resolution), got " +
               num(c.t800.clock_hz));
  if (c.t800.external_memory_bytes == 0) refuse(c, "t800.external_memory_bytes", "must be positive");
  if (c.t800.wait_states < 0)
    refuse(c, "t800.wait_states", "cannot be negative, got " + std::to_string(c.t800.wait_states));
  if (!(c.t800.fpu_overlap >= 0 && c.t800.fpu_overlap <= 1))
    refuse(c, "t800.fpu_overlap",
           "must be a share from 0 to 1 of the integer-unit cycles, got " + num(c.t800.fpu_overlap));
  // The crossbar exists only where the workers have LBU links (attachments); its size
  // matters only then (a 16x16 machine without the LBU needs no 256-port crossbar).
  if (attachments(c).lbu_switch && c.crossbar.ports < c.workers())
    refuse(c, "crossbar.ports",
           std::to_string(c.crossbar.ports) + " ports cannot connect " + std::to_string(c.workers()) +
               " workers (one LBU link each)");
  if (attachments(c).rays_by_switch && c.workers() > 255)
    refuse(c, "network",
           "switched: the crossbar is C004-like (at most 255 ports, one per worker): " + std::to_string(c.workers()) +
               " workers do not fit");
  if (c.lbu.enabled && c.strategy == Strategy::distributed && c.workers() > 255)
    refuse(c, "lbu.enabled",
           "the LBU crossbar is C004-like (at most 255 ports, one per worker): " + std::to_string(c.workers()) +
               " workers do not fit; set lbu.enabled=false for this size");
  if (!(c.crossbar.hop_delay_bits >= 0) || !std::isfinite(c.crossbar.hop_delay_bits))
    refuse(c, "crossbar.hop_delay_bits", "must be zero or more bit times, got " + num(c.crossbar.hop_delay_bits));
  if (!(c.crossbar.config_seconds >= 0) || !std::isfinite(c.crossbar.config_seconds))
    refuse(c, "crossbar.config_seconds", "must be zero or more, got " + num(c.crossbar.config_seconds));
  if (!(c.ctrlbus.word_seconds > 0) || !std::isfinite(c.ctrlbus.word_seconds))
    refuse(c, "ctrlbus.word_seconds", "must be positive, got " + num(c.ctrlbus.word_seconds));
  if (!(c.ctrlbus.arbitration_seconds >= 0) || !std::isfinite(c.ctrlbus.arbitration_seconds))
    refuse(c, "ctrlbus.arbitration_seconds", "must be zero or more, got " + num(c.ctrlbus.arbitration_seconds));
  if (!(c.lbu.poll_seconds >= 1e-6) || !std::isfinite(c.lbu.poll_seconds))
    refuse(c, "lbu.poll_seconds", poll_rule + num(c.lbu.poll_seconds));
  if (!(c.lbu.disparity >= 1) || !std::isfinite(c.lbu.disparity))
    refuse(c, "lbu.disparity", "must be at least 1 (a ratio of loads), got " + num(c.lbu.disparity));
  if (c.lbu.min_load < 0) refuse(c, "lbu.min_load", "cannot be negative, got " + std::to_string(c.lbu.min_load));
  if (c.lbu.max_transfer_rays < 1)
    refuse(c, "lbu.max_transfer_rays", "must be at least 1, got " + std::to_string(c.lbu.max_transfer_rays));
  if (c.display.links < 1 || c.display.links > 2)
    refuse(c, "display.links",
           "the display transputer has 4 links: 1 to the frame buffer, 1 to program the display switch, "
           "so 1 or 2 on the switch; got " + std::to_string(c.display.links));
  if (c.display.enabled && c.display.links + c.workers() > 255)
    refuse(c, "display.enabled",
           "the display switch is C004-like (at most 255 ports): " + std::to_string(c.workers()) +
               " workers and " + std::to_string(c.display.links) +
               " display links do not fit; set display.enabled=false for this size");
  if (c.display.enabled && c.display.switch_ports < c.workers() + c.display.links)
    refuse(c, "display.switch_ports",
           std::to_string(c.display.switch_ports) + " ports cannot connect " + std::to_string(c.workers()) +
               " workers and " + std::to_string(c.display.links) + " display links");
  if (!(c.display.poll_seconds >= 1e-6) || !std::isfinite(c.display.poll_seconds))
    refuse(c, "display.poll_seconds", poll_rule + num(c.display.poll_seconds));
  // The display keeps a buffer of max_per_poll values for a reply (2 MiB of sums at the bound).
  if (c.display.max_per_poll < 1 || c.display.max_per_poll > 65536)
    refuse(c, "display.max_per_poll",
           "must be 1 to 65536 slots a request; got " + std::to_string(c.display.max_per_poll));
  if (c.farm.chunk_pixels < 1)
    refuse(c, "farm.chunk_pixels", "must be at least 1, got " + std::to_string(c.farm.chunk_pixels));
  if (c.router.buffers_per_class < 1)
    refuse(c, "router.buffers_per_class", "must be at least 1, got " + std::to_string(c.router.buffers_per_class));
  if (c.regions.block < 1)
    refuse(c, "regions.block", "must be at least 1 sub-region, got " + std::to_string(c.regions.block));
  if (c.regions.adaptive_max_primitives < 1)
    refuse(c, "regions.adaptive_max_primitives",
           "must be at least 1, got " + std::to_string(c.regions.adaptive_max_primitives));
  if (c.worker.collect_window < 0)
    refuse(c, "worker.collect_window", "must be 0 (the whole machine) or more, got " + std::to_string(c.worker.collect_window));
  if (c.worker.eye_threshold < 1)
    refuse(c, "worker.eye_threshold", "must be at least 1, got " + std::to_string(c.worker.eye_threshold));
  if (!(c.worker.poll_seconds >= 1e-6) || !std::isfinite(c.worker.poll_seconds))
    refuse(c, "worker.poll_seconds", poll_rule + num(c.worker.poll_seconds));
  if (c.debug.schedule_perturbation < 0)
    refuse(c, "debug.schedule_perturbation",
           "must be 0 (off) or a positive seed, got " + std::to_string(c.debug.schedule_perturbation));
  // The other end of the time range (sched/time_range.h): a duration past it wrapped or
  // saturated silently (a 1e9 s quantum ran as if it were another).  Every duration, and
  // every one a count of bits or a clock makes, is held to the same bound.
  using sched::max_duration_seconds;
  const std::string range_rule = "must be at most 1e6 s (simulated time counts whole picoseconds in 64 bits, "
                                 "about 1.8e7 s in all), got ";
  auto in_range = [&](const char* key, double seconds, const std::string& what) {
    if (seconds > max_duration_seconds) refuse(c, key, range_rule + what);
  };
  in_range("quantum", c.quantum, num(c.quantum) + " s");
  in_range("t800.clock_hz", 1 / c.t800.clock_hz, "a cycle of " + num(1 / c.t800.clock_hz) + " s");
  const double bit_seconds = 1 / c.link.rate;
  in_range("link.os_ack_delay_bits", c.link.os_ack_delay_bits * bit_seconds,
           num(c.link.os_ack_delay_bits * bit_seconds) + " s at link.rate");
  in_range("link.os_gap_bits", c.link.os_gap_bits * bit_seconds, num(c.link.os_gap_bits * bit_seconds) + " s at link.rate");
  in_range("link.cable_delay_seconds", c.link.cable_delay_seconds, num(c.link.cable_delay_seconds) + " s");
  in_range("crossbar.hop_delay_bits", c.crossbar.hop_delay_bits * bit_seconds,
           num(c.crossbar.hop_delay_bits * bit_seconds) + " s at link.rate");
  in_range("crossbar.config_seconds", c.crossbar.config_seconds, num(c.crossbar.config_seconds) + " s");
  in_range("ctrlbus.word_seconds", c.ctrlbus.word_seconds, num(c.ctrlbus.word_seconds) + " s");
  in_range("ctrlbus.arbitration_seconds", c.ctrlbus.arbitration_seconds, num(c.ctrlbus.arbitration_seconds) + " s");
  in_range("lbu.poll_seconds", c.lbu.poll_seconds, num(c.lbu.poll_seconds) + " s");
  in_range("display.poll_seconds", c.display.poll_seconds, num(c.display.poll_seconds) + " s");
  in_range("worker.poll_seconds", c.worker.poll_seconds, num(c.worker.poll_seconds) + " s");
}

void check_databases_fit(const Config& c, const std::vector<std::uint64_t>& db_bytes) {
  for (std::size_t w = 0; w < db_bytes.size(); ++w) {
    if (db_bytes[w] <= c.t800.external_memory_bytes) continue;
    const int cols = std::max(1, c.grid.cols);
    refuse(c, "t800.external_memory_bytes",
           "worker " + std::to_string(w) + " (row " + std::to_string(w / cols) + ", column " +
               std::to_string(w % cols) + ") needs " + std::to_string(db_bytes[w]) +
               " bytes for its region database but has " + std::to_string(c.t800.external_memory_bytes));
  }
}

}  // namespace transray::hw::platform
