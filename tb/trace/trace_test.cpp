// The tracing service: only matching names are traced, nothing unless asked, the VCD is
// well formed (header, scopes, ids, increasing times) and closed on every exit path, and
// vcd2fst converts it (skipped with a message when gtkwave's tools are not installed).
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <boost/test/unit_test.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"
#include "trace/trace.h"

namespace fs = std::filesystem;
using namespace transray::hw;

namespace {

// A per-process scratch folder, removed at exit.
struct scratch_dir {
  fs::path d = fs::temp_directory_path() / ("transray_trace_" + std::to_string(getpid()));
  ~scratch_dir() {
    std::error_code ec;
    fs::remove_all(d, ec);
  }
};

fs::path scratch(const std::string& leaf) {
  static scratch_dir dir;
  fs::create_directories(dir.d);
  return dir.d / leaf;
}

struct vcd_file {
  std::string timescale;
  std::set<std::string> names;  // hierarchical, without SystemC's root scope
  std::map<std::string, std::string> id_to_name;
  std::size_t changes = 0;
  std::uint64_t last_time = 0;
  std::vector<std::string> problems;
};

// A small VCD reader: enough to check the structure SystemC writes.
vcd_file read_vcd(const fs::path& p) {
  vcd_file v;
  std::ifstream in(p);
  if (!in) {
    v.problems.push_back("cannot open " + p.string());
    return v;
  }
  std::vector<std::string> scopes;
  std::string tok, line;
  bool defs_done = false, saw_time = false, in_timescale = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> t;
    while (ls >> tok) t.push_back(tok);
    if (t.empty()) continue;
    if (in_timescale) {
      if (t[0] == "$end") in_timescale = false;
      else v.timescale += (v.timescale.empty() ? "" : " ") + line.substr(line.find_first_not_of(" \t"));
      continue;
    }
    if (t[0] == "$timescale") {
      in_timescale = true;
    } else if (t[0] == "$scope") {
      if (t.size() < 4 || t.back() != "$end") v.problems.push_back("bad $scope: " + line);
      else scopes.push_back(t[2]);
    } else if (t[0] == "$upscope") {
      if (scopes.empty()) v.problems.push_back("unbalanced $upscope");
      else scopes.pop_back();
    } else if (t[0] == "$var") {
      if (t.size() < 6 || t.back() != "$end") {
        v.problems.push_back("bad $var: " + line);
        continue;
      }
      std::string full;
      for (std::size_t i = 0; i < scopes.size(); ++i) {
        if (i == 0 && scopes[i] == "SystemC") continue;
        full += scopes[i] + ".";
      }
      full += t[4];
      v.names.insert(full);
      v.id_to_name[t[3]] = full;
    } else if (t[0] == "$enddefinitions") {
      defs_done = true;
      if (!scopes.empty()) v.problems.push_back("scopes left open at $enddefinitions");
    } else if (t[0][0] == '#') {
      const std::uint64_t tm = std::stoull(t[0].substr(1));
      if (saw_time && tm <= v.last_time) v.problems.push_back("time not increasing: " + line);
      saw_time = true;
      v.last_time = tm;
    } else if (defs_done && (t[0][0] == '0' || t[0][0] == '1') && t.size() == 1) {
      if (!v.id_to_name.count(t[0].substr(1))) v.problems.push_back("unknown id: " + line);
      ++v.changes;
    }
  }
  if (!defs_done) v.problems.push_back("no $enddefinitions");
  return v;
}

struct bench : sc_core::sc_module {
  explicit bench(const sc_core::sc_module_name& nm) : sc_core::sc_module(nm) {
    link::link_params p;
    p.proto = link::protocol::ds;
    p.rate_bps = 100'000'000;
    p.level = link::fidelity::bit;
    l = link::make_link("link3", p);
    trace::trace_service::instance().add_value(counter, std::string(name()) + ".counter");
    sc_core::sc_spawn([this] {
      std::uint8_t msg[4] = {1, 2, 3, 4}, got[4];
      sc_core::sc_spawn([this, &got] { l->end(1).receive(got, 4); });
      l->end(0).send(msg, 4);
      ++counter;
    });
  }
  std::unique_ptr<link::link_if> l;
  int counter = 0;
};

sc_core::sc_time us(double v) { return sc_core::sc_time(v, sc_core::SC_US); }

}  // namespace

BOOST_AUTO_TEST_CASE(only_matching_signals) {
  const fs::path f = scratch("match.vcd");
  {
    trace::vcd_session s(f.string(), "top.link3.ds.d*, top.link3.busy1");
    bench top("top");
    sc_core::sc_start(us(2));
    const auto traced = trace::trace_service::instance().traced_names();
    BOOST_TEST(traced.size() == 3u);
  }
  const auto v = read_vcd(f);
  BOOST_TEST(v.problems.empty(), "VCD problems: " << (v.problems.empty() ? "" : v.problems[0]));
  BOOST_TEST(v.timescale == "1 ps");
  const std::set<std::string> want{"top.link3.ds.d0", "top.link3.ds.d1", "top.link3.busy1"};
  BOOST_TEST((v.names == want));
  BOOST_TEST(v.changes > 100u);  // NULLs and data toggle D for 2 us
  BOOST_TEST(v.last_time > 1'000'000u);
}

BOOST_AUTO_TEST_CASE(unmatched_patterns) {
  const fs::path f = scratch("unmatched.vcd");
  trace::vcd_session s(f.string(), "top.link3.busy*, top.lnik3.*, *.counter, nothing");
  bench top("top");
  const auto un = trace::trace_service::instance().unmatched_patterns();
  const std::vector<std::string> want{"top.lnik3.*", "nothing"};
  BOOST_TEST(un == want, boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(nothing_unless_asked) {
  bench top("top");
  sc_core::sc_start(us(1));
  auto& ts = trace::trace_service::instance();
  BOOST_TEST(!ts.is_open());
  BOOST_TEST(ts.registered_names().size() >= 7u);  // d0 s0 d1 s1 busy0 busy1 counter
  BOOST_TEST(ts.traced_names().empty());
  BOOST_TEST(!ts.matches("top.link3.ds.d0"));
}

BOOST_AUTO_TEST_CASE(closed_on_exception) {
  const fs::path f = scratch("exception.vcd");
  try {
    trace::vcd_session s(f.string(), "*");
    bench top("top");
    sc_core::sc_start(us(1));
    throw std::runtime_error("early exit");
  } catch (const std::runtime_error&) {
  }
  BOOST_TEST(!trace::trace_service::instance().is_open());
  const auto v = read_vcd(f);
  BOOST_TEST(v.problems.empty(), "VCD problems: " << (v.problems.empty() ? "" : v.problems[0]));
  BOOST_TEST(v.names.count("top.link3.ds.s1") == 1u);
  BOOST_TEST(v.names.count("top.counter") == 1u);
  BOOST_TEST(v.last_time > 900'000u);  // buffered changes were flushed on close
}

BOOST_AUTO_TEST_CASE(vcd2fst_converts) {
  const fs::path f = scratch("convert.vcd");
  {
    trace::vcd_session s(f.string(), "top.*");
    bench top("top");
    sc_core::sc_start(us(1));
  }
  const auto v = read_vcd(f);
  BOOST_TEST(v.problems.empty());
  if (std::system("command -v vcd2fst >/dev/null 2>&1") != 0) {
    BOOST_TEST_MESSAGE("vcd2fst not installed (Debian package gtkwave): conversion not checked");
    return;
  }
  const fs::path out = scratch("convert.fst");
  const std::string cmd = "vcd2fst '" + f.string() + "' '" + out.string() + "' >/dev/null 2>&1";
  BOOST_TEST(std::system(cmd.c_str()) == 0);
  BOOST_TEST(fs::exists(out));
  BOOST_TEST(fs::file_size(out) > 0u);
}

BOOST_AUTO_TEST_CASE(bad_input) {
  auto& ts = trace::trace_service::instance();
  BOOST_CHECK_THROW(ts.open("", "top.*"), std::invalid_argument);
  BOOST_CHECK_THROW(ts.open(scratch("x.vcd").string(), " , "), std::invalid_argument);
  BOOST_CHECK_THROW(ts.open("/nonexistent-dir/x.vcd", "*"), std::runtime_error);
  BOOST_CHECK_THROW(trace::vcd_session("", "top.*"), std::invalid_argument);
  BOOST_TEST(!ts.is_open());
}

BOOST_AUTO_TEST_CASE(patterns) {
  const auto p = trace::split_patterns(" top.link*.ds.d0 ,, *.busy? ");
  BOOST_TEST(p.size() == 2u);
  BOOST_TEST(p[0] == "top.link*.ds.d0");
  BOOST_TEST(trace::glob_match(p[0], "top.link3.ds.d0"));
  BOOST_TEST(!trace::glob_match(p[0], "top.link3.ds.s0"));
  BOOST_TEST(trace::glob_match(p[1], "top.link0.busy1"));
  BOOST_TEST(!trace::glob_match(p[1], "top.link0.busy10"));
}
