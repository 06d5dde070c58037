#pragma once
// The tracing service behind `--vcd FILE --trace PATTERN`.  Models register traceable
// signals (or plain values) under their hierarchical names; nothing is written unless a
// VCD file was opened and the name matches one of the glob patterns (comma-separated,
// fnmatch syntax without FNM_PATHNAME, so '*' also crosses '.'; e.g. "top.link3.*,*.busy*").
//
// Registration may happen before or after open(): whatever is registered is kept, and
// open() traces the matching part of it.  Traces must be in place before the first
// sc_start (a SystemC rule); later matching registrations are reported and skipped.
// The VCD timescale is 1 ps (the sc_time resolution).  The file is closed by close(),
// by vcd_session's destructor (every exit path, exceptions included) and at process exit.
#include <functional>
#include <string>
#include <vector>

#include <systemc>

namespace transray::hw::trace {

class trace_service {
 public:
  static trace_service& instance();

  // Open `file` (written as given; ".vcd" is appended if missing, as SystemC does) and
  // select the signals matching `patterns`.  Throws std::invalid_argument on an empty
  // file name or empty pattern list, std::runtime_error if the file cannot be created.
  void open(const std::string& file, const std::string& patterns);
  void close();  // idempotent
  bool is_open() const;
  const std::string& file() const { return file_; }

  // Does `name` match the selection?  (false while no file is open)
  bool matches(const std::string& name) const;
  // Does one pattern of the selection match `name` without matching `sibling`?  (A
  // pattern that names a link's wires, not the whole link: '*.os.*' does, '*' does not.)
  bool selects_apart(const std::string& name, const std::string& sibling) const;

  // Register a signal / value under its hierarchical name.  Returns true if it is traced
  // now.  The referenced object must outlive the trace file (until close()).
  template <class T, sc_core::sc_writer_policy P>
  bool add(const sc_core::sc_signal<T, P>& sig, const std::string& name) {
    return add_entry(name, [&sig](sc_core::sc_trace_file* tf, const std::string& n) {
      sc_core::sc_trace(tf, sig, n);
    });
  }
  template <class T, sc_core::sc_writer_policy P>
  bool add(const sc_core::sc_signal<T, P>& sig) {
    return add(sig, sig.name());
  }
  template <class T>
  bool add_value(const T& value, const std::string& name) {
    return add_entry(name, [&value](sc_core::sc_trace_file* tf, const std::string& n) {
      sc_core::sc_trace(tf, value, n);
    });
  }
  // Forget every registration (e.g. a model being destroyed).  Only while closed.
  void clear_registrations();

  std::vector<std::string> registered_names() const;
  std::vector<std::string> traced_names() const;
  // The patterns of the open selection that match no registered name (a misspelt
  // --trace would otherwise give a VCD without the signal and no word why).  Call it
  // once the models are built; empty while closed.
  std::vector<std::string> unmatched_patterns() const;

  ~trace_service();

 private:
  using tracer = std::function<void(sc_core::sc_trace_file*, const std::string&)>;
  struct entry {
    std::string name;
    tracer fn;
    bool traced = false;
  };
  trace_service() = default;
  bool add_entry(const std::string& name, tracer fn);
  bool try_trace(entry& e);

  std::vector<entry> entries_;
  std::vector<std::string> patterns_;
  std::string file_;
  sc_core::sc_trace_file* tf_ = nullptr;
};

// Split a comma-separated pattern list (blanks trimmed, empties dropped).
std::vector<std::string> split_patterns(const std::string& patterns);
bool glob_match(const std::string& pattern, const std::string& name);

// RAII: opens the service if `file` is non-empty, closes it on destruction.
class vcd_session {
 public:
  vcd_session(const std::string& file, const std::string& patterns);
  ~vcd_session();
  vcd_session(const vcd_session&) = delete;
  vcd_session& operator=(const vcd_session&) = delete;
  bool active() const { return active_; }

 private:
  bool active_ = false;
};

}  // namespace transray::hw::trace
