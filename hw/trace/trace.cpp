// The tracing service: registry of named traceables, glob selection, one VCD file.
#include "trace/trace.h"

#include <fnmatch.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace transray::hw::trace {

namespace {
const char* const msg_type = "transray/hw/trace";

// Closing at process exit covers paths that skip destructors of locals (std::exit).
void close_at_exit() { trace_service::instance().close(); }
}  // namespace

trace_service& trace_service::instance() {
  static trace_service service;
  static const int registered = std::atexit(&close_at_exit);
  (void)registered;
  return service;
}

trace_service::~trace_service() { close(); }

std::vector<std::string> split_patterns(const std::string& patterns) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= patterns.size()) {
    std::size_t comma = patterns.find(',', pos);
    if (comma == std::string::npos) comma = patterns.size();
    std::string p = patterns.substr(pos, comma - pos);
    const auto first = p.find_first_not_of(" \t");
    const auto last = p.find_last_not_of(" \t");
    if (first != std::string::npos) out.push_back(p.substr(first, last - first + 1));
    pos = comma + 1;
  }
  return out;
}

bool glob_match(const std::string& pattern, const std::string& name) {
  return fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
}

void trace_service::open(const std::string& file, const std::string& patterns) {
  if (file.empty()) throw std::invalid_argument("--vcd: empty file name");
  auto pats = split_patterns(patterns);
  if (pats.empty())
    throw std::invalid_argument("--trace: expected one or more glob patterns (e.g. 'top.link0.*')");
  close();
  // sc_create_vcd_trace_file appends ".vcd" itself; strip it so FILE.vcd stays FILE.vcd.
  std::string base = file;
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".vcd") == 0)
    base.resize(base.size() - 4);
  const std::string full = base + ".vcd";
  // Fail early and clearly if the file cannot be written (SystemC would only warn).
  if (std::FILE* probe = std::fopen(full.c_str(), "w")) {
    std::fclose(probe);
  } else {
    throw std::runtime_error("--vcd: cannot create '" + full + "'");
  }
  tf_ = sc_core::sc_create_vcd_trace_file(base.c_str());
  if (!tf_) throw std::runtime_error("--vcd: cannot create '" + full + "'");
  // SystemC announces the time unit as an info report on stdout; stdout belongs to the
  // commands (JSON), so that one message is silenced.
  sc_core::sc_report_handler::set_actions("tracing timescale unit set", sc_core::SC_INFO,
                                          sc_core::SC_DO_NOTHING);
  tf_->set_time_unit(1, sc_core::SC_PS);
  file_ = full;
  patterns_ = std::move(pats);
  for (auto& e : entries_) {
    e.traced = false;
    try_trace(e);
  }
}

void trace_service::close() {
  if (tf_) {
    // Closed before any time was simulated (an early error): SystemC writes nothing and
    // says so on stdout; stay quiet and leave no empty file behind.
    const bool empty = !sc_core::sc_start_of_simulation_invoked();
    sc_core::sc_report_handler::set_actions(
        "trace file closed before any cycles were traced, file not written", sc_core::SC_WARNING,
        sc_core::SC_DO_NOTHING);
    sc_core::sc_close_vcd_trace_file(tf_);
    tf_ = nullptr;
    if (empty) std::remove(file_.c_str());
  }
  for (auto& e : entries_) e.traced = false;
}

bool trace_service::is_open() const { return tf_ != nullptr; }

bool trace_service::matches(const std::string& name) const {
  if (!tf_) return false;
  for (const auto& p : patterns_)
    if (glob_match(p, name)) return true;
  return false;
}

bool trace_service::selects_apart(const std::string& name, const std::string& sibling) const {
  if (!tf_) return false;
  for (const auto& p : patterns_)
    if (glob_match(p, name) && !glob_match(p, sibling)) return true;
  return false;
}

bool trace_service::try_trace(entry& e) {
  if (!matches(e.name)) return false;
  if (sc_core::sc_start_of_simulation_invoked()) {
    SC_REPORT_WARNING(msg_type, ("'" + e.name +
                                 "' registered after the simulation started; not traced").c_str());
    return false;
  }
  e.fn(tf_, e.name);
  e.traced = true;
  return true;
}

bool trace_service::add_entry(const std::string& name, tracer fn) {
  entries_.push_back({name, std::move(fn), false});
  return try_trace(entries_.back());
}

void trace_service::clear_registrations() {
  if (tf_)
    SC_REPORT_WARNING(msg_type, "clear_registrations() while a VCD file is open; ignored");
  else
    entries_.clear();
}

std::vector<std::string> trace_service::registered_names() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.name);
  return out;
}

std::vector<std::string> trace_service::unmatched_patterns() const {
  std::vector<std::string> out;
  if (!tf_) return out;
  for (const auto& p : patterns_) {
    bool any = false;
    for (const auto& e : entries_)
      if ((any = glob_match(p, e.name))) break;
    if (!any) out.push_back(p);
  }
  return out;
}

std::vector<std::string> trace_service::traced_names() const {
  std::vector<std::string> out;
  for (const auto& e : entries_)
    if (e.traced) out.push_back(e.name);
  return out;
}

vcd_session::vcd_session(const std::string& file, const std::string& patterns) {
  if (file.empty()) {
    if (!patterns.empty()) throw std::invalid_argument("--trace given without --vcd FILE");
    return;
  }
  trace_service::instance().open(file, patterns);
  active_ = true;
}

vcd_session::~vcd_session() {
  if (active_) trace_service::instance().close();
}

}  // namespace transray::hw::trace
