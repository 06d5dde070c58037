#define BOOST_TEST_MODULE platform_config
#include <boost/test/unit_test.hpp>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/source_dir.h"
#include "common/temp_dir.h"
#include "platform/config.h"

using namespace transray::hw::platform;

namespace transray::hw::platform {
// Boost.Test prints values of failed checks.
template <class E, class = decltype(to_string(E{}))>
std::ostream& operator<<(std::ostream& os, E e) { return os << to_string(e); }
}  // namespace transray::hw::platform

namespace {
std::string configs() { return transray::tb::source_dir() + "/hw/configs/"; }

// The refusal's message, or "" if it was accepted.
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

Config from(const std::string& json) {
  Config c = load_config_string(json, "test.json");
  return c;
}
}  // namespace

BOOST_AUTO_TEST_CASE(shipped_configs_load_and_validate) {
  Config s = load_machine(configs() + "supernode64.json", {});
  BOOST_TEST(s.name == "supernode64");
  BOOST_TEST(s.grid.rows == 8);
  BOOST_TEST(s.grid.cols == 8);
  BOOST_TEST(s.workers() == 64);
  BOOST_TEST(s.routers_per_worker == 2);
  BOOST_TEST(s.link.protocol == LinkProtocol::os);
  BOOST_TEST(s.link.rate == 20e6);
  BOOST_TEST(s.link.fidelity == Fidelity::message);
  BOOST_TEST(s.t800.clock_hz == 20e6);
  BOOST_TEST(s.t800.external_memory_bytes == 8u * 1024 * 1024);
  BOOST_TEST(s.crossbar.ports == 72);
  BOOST_TEST(s.quantum == 100e-6);
  BOOST_TEST(s.set_by.at("grid.rows") == configs() + "supernode64.json");
  Config g2 = load_machine(configs() + "grid2x2.json", {});
  BOOST_TEST(g2.workers() == 4);
  Config g4 = load_machine(configs() + "grid4x4.json", {});
  BOOST_TEST(g4.workers() == 16);
  // supernode64 with the seed's rejected scheme: the same parts, rays by crossbar.
  Config sw = load_machine(configs() + "supernode64-switched.json", {});
  BOOST_TEST(sw.workers() == 64);
  BOOST_TEST((sw.network == Network::switched));
  BOOST_TEST(sw.routers_per_worker == 0);
  BOOST_TEST(!sw.lbu.enabled);
}

BOOST_AUTO_TEST_CASE(overrides_in_order_and_typed) {
  Config c = load_machine(configs() + "supernode64.json",
                          {{"--grid", "4x2"},
                           {"--strategy", "farm"},
                           {"--routers", "1"},
                           {"--link", "ds"},
                           {"--link-rate", "100e6"},
                           {"--fidelity", "bit"},
                           {"--set", "t800.external_memory_bytes=512KiB"},
                           {"--set", "quantum=250ns"},
                           {"--set", "lbu.enabled=false"},
                           {"--set", "grid.cols=1"}});  // later wins over --grid
  BOOST_TEST(c.grid.rows == 4);
  BOOST_TEST(c.grid.cols == 1);
  BOOST_TEST(c.strategy == Strategy::farm);
  BOOST_TEST(c.routers_per_worker == 1);
  BOOST_TEST(c.link.protocol == LinkProtocol::ds);
  BOOST_TEST(c.link.rate == 100e6);
  BOOST_TEST(c.link.fidelity == Fidelity::bit);
  BOOST_TEST(c.t800.external_memory_bytes == 512u * 1024);
  BOOST_TEST(c.quantum == 250e-9, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(!c.lbu.enabled);
  BOOST_TEST(c.set_by.at("grid.cols") == "--set");
  BOOST_TEST(c.set_by.at("grid.rows") == "--grid");
}

BOOST_AUTO_TEST_CASE(every_field_can_be_set_and_round_trips_through_json) {
  Config c;
  auto j = to_json(c);
  // Every key is present in the JSON and reloading it gives the same JSON.
  for (auto& k : field_keys()) {
    nlohmann::json::json_pointer p("/" + [&] {
      std::string s = k;
      for (auto& ch : s) if (ch == '.') ch = '/';
      return s;
    }());
    BOOST_TEST_CONTEXT(k) { BOOST_TEST(j.contains(p)); }
  }
  Config back = load_config_string(j.dump(), "round-trip");
  BOOST_TEST(to_json(back) == j);
}

// docs/machine.md's configuration table names every field the builder accepts (the
// table is the users' reference for --set and sweep --vary axes).
BOOST_AUTO_TEST_CASE(every_field_is_in_the_documented_table) {
  std::ifstream in(transray::tb::source_dir() + "/docs/machine.md");
  BOOST_REQUIRE(in);
  std::stringstream all;
  all << in.rdbuf();
  const std::string doc = all.str();
  const std::size_t from = doc.find("## Configuration");
  const std::size_t to = doc.find("\n## ", from + 1);
  BOOST_REQUIRE(from != std::string::npos);
  const std::string table = doc.substr(from, to - from);
  for (const std::string& k : field_keys()) {
    if (k == "name" || k == "description") continue;  // the file's own labels
    BOOST_TEST_CONTEXT(k) { BOOST_TEST(table.find("`" + k + "`") != std::string::npos); }
  }
}

// The T800's prices (docs/t800.md 3 and 4) are fields whose defaults are the T800
// model's own, so a configuration that sets none builds the T800 the testbenches check.
BOOST_AUTO_TEST_CASE(t800_cycle_prices_are_fields) {
  const Config d;
  const transray::hw::t800::Params p;
  const auto same = [](const transray::hw::t800::OpPrices& a, const transray::hw::t800::OpPrices& b) {
    return a.int_alu == b.int_alu && a.int_mul == b.int_mul && a.branch == b.branch && a.fp_add == b.fp_add &&
           a.fp_mul == b.fp_mul && a.fp_div == b.fp_div && a.fp_sqrt == b.fp_sqrt && a.fp_cmp == b.fp_cmp;
  };
  BOOST_TEST(same(d.t800.cycles_single, p.single_length));
  BOOST_TEST(same(d.t800.cycles_double, p.double_length));
  BOOST_TEST(d.t800.fpu_overlap == p.fpu_overlap);
  BOOST_TEST(d.t800.switch_cycles == p.switch_cycles);
  BOOST_TEST(d.t800.preempt_cycles == p.preempt_cycles);
  BOOST_TEST(d.t800.resume_cycles == p.resume_cycles);
  BOOST_TEST(d.t800.chan_cycles == p.chan_cycles);
  BOOST_TEST(d.t800.copy_word_cycles == p.copy_word_cycles);
  BOOST_TEST(d.t800.link_cycles == p.link_cycles);
  BOOST_TEST(d.t800.alt_cycles == p.alt_cycles);
  BOOST_TEST(d.t800.alt_guard_cycles == p.alt_guard_cycles);
  BOOST_TEST(d.t800.timer_cycles == p.timer_cycles);
  BOOST_TEST(d.t800.timer_wait_cycles == p.timer_wait_cycles);

  Config c = from(R"({"t800": {"cycles": {"double": {"fp_mul": 19}, "switch": 12}, "fpu_overlap": 0.25}})");
  BOOST_TEST(c.t800.cycles_double.fp_mul == 19u);
  BOOST_TEST(c.t800.cycles_single.fp_mul == p.single_length.fp_mul);  // the other table keeps its own
  BOOST_TEST(c.t800.switch_cycles == 12u);
  BOOST_TEST(c.t800.fpu_overlap == 0.25);
  set_field(c, "t800.cycles.single.fp_sqrt", "131");
  BOOST_TEST(c.t800.cycles_single.fp_sqrt == 131u);
  set_field(c, "t800.cycles.single.fp_add", "0");  // free: an ideal FPU adder
  BOOST_TEST(c.t800.cycles_single.fp_add == 0u);

  auto set = [](const std::string& kv) {
    return refusal([&] { load_machine(configs() + "grid2x2.json", {{"--set", kv}}); });
  };
  BOOST_TEST(contains(set("t800.cycles.single.fp_mul=-1"), "expected a cycle count from 0 to 1000000, got -1"));
  BOOST_TEST(contains(set("t800.cycles.chan=1000001"), "t800.cycles.chan=1000001: expected a cycle count"));
  BOOST_TEST(set("t800.cycles.chan=1000000") == "");
  BOOST_TEST(contains(set("t800.cycles.double.fp_div=2.5"), "expected an integer"));
  BOOST_TEST(contains(refusal([] { from(R"({"t800": {"cycles": {"link": 2.5}}})"); }),
                      "field t800.cycles.link: expected a cycle count (a whole number), got 2.5"));
  BOOST_TEST(contains(refusal([] { from(R"({"t800": {"cycles": {"link": -3}}})"); }), "got -3"));
  BOOST_TEST(contains(set("t800.fpu_overlap=1.5"), "t800.fpu_overlap (from --set): must be a share from 0 to 1"));
  BOOST_TEST(contains(set("t800.fpu_overlap=-0.1"), "t800.fpu_overlap"));
  BOOST_TEST(set("t800.fpu_overlap=1") == "");
  BOOST_TEST(contains(set("t800.cycles.single.fp_muls=3"), "did you mean t800.cycles.single.fp_mul?"));
}

// "extends": a machine file starts from another (relative to itself), to any depth; its
// own fields win, the base's errors name the base, a cycle or a missing base is refused.
BOOST_AUTO_TEST_CASE(a_machine_file_extends_another) {
  const transray::tb::TempDir m("platform_config");
  const std::string base = m.write("base.json", R"({"name": "base", "grid": {"rows": 3, "cols": 5}, "t800": {"clock_hz": 25e6}})");
  const std::string mid = m.write("sub/mid.json", "{\"extends\": \"../base.json\", \"grid.cols\": 2,\n \"name\": \"mid\"}");
  const std::string top = m.write("top.json", R"({"extends": "sub/mid.json", "link": {"rate": 10e6}})");
  const Config c = load_config_file(top);
  BOOST_TEST(c.name == "top");  // a variant that does not name itself is called by its file
  BOOST_TEST(c.description == "Extends mid.json: Extends base.json");
  BOOST_TEST(load_config_file(mid).name == "mid");
  BOOST_TEST(c.grid.rows == 3);  // from base
  BOOST_TEST(c.grid.cols == 2);  // mid over base
  BOOST_TEST(c.t800.clock_hz == 25e6);
  BOOST_TEST(c.link.rate == 10e6);
  BOOST_TEST(c.set_by.at("grid.rows") == base);
  BOOST_TEST(c.set_by.at("grid.cols") == mid);
  BOOST_TEST(!to_json(c).contains("extends"));  // the effective configuration
  const std::vector<std::string> files = config_files(top);
  BOOST_REQUIRE(files.size() == 3u);
  BOOST_TEST(files[0] == top);
  BOOST_TEST(files[1] == mid);
  BOOST_TEST(files[2] == base);
  BOOST_TEST(config_files(base).size() == 1u);
  // A refusal about a base's field names the base, the field's line and where it came from.
  m.write("bad_base.json", "{\n \"grid\": {\"rows\": \"two\"}}");
  const std::string on_bad = m.write("on_bad.json", R"({"extends": "bad_base.json"})");
  BOOST_TEST(contains(refusal([&] { load_config_file(on_bad); }), "bad_base.json:2:"));
  m.write("zero.json", R"({"grid": {"rows": 0}})");
  const std::string on_zero = m.write("on_zero.json", R"({"extends": "zero.json"})");
  BOOST_TEST(contains(refusal([&] { load_machine(on_zero, {}); }), "(from " + (m.path / "zero.json").string() + ")"));
  const std::string missing = m.write("missing.json", "{\n  \"extends\": \"nowhere.json\"}");
  BOOST_TEST(contains(refusal([&] { load_config_file(missing); }),
                      missing + ":2:3: extends: cannot open architecture file " + (m.path / "nowhere.json").string()));
  const std::string a = m.write("a.json", R"({"extends": "b.json"})");
  m.write("b.json", R"({"extends": "a.json"})");
  BOOST_TEST(contains(refusal([&] { load_config_file(a); }), "extends makes a cycle: "));
  const std::string self = m.write("self.json", R"({"extends": "self.json"})");
  BOOST_TEST(contains(refusal([&] { load_config_file(self); }), "extends makes a cycle"));
  const std::string number = m.write("number.json", R"({"extends": 3})");
  BOOST_TEST(contains(refusal([&] { load_config_file(number); }), "extends: expected the path of a machine file, got 3"));
  // The shipped small machines are supernode64 but for their size, name and description.
  for (const char* small : {"grid2x2.json", "grid4x4.json"}) {
    nlohmann::json s = to_json(load_config_file(configs() + small)), big = to_json(load_config_file(configs() + "supernode64.json"));
    for (nlohmann::json* j : {&s, &big}) {
      j->erase("grid");
      j->erase("name");
      j->erase("description");
    }
    BOOST_TEST(s == big, small);
  }
}

BOOST_AUTO_TEST_CASE(dotted_keys_are_accepted) {
  Config c = from(R"({"grid.rows": 3, "grid": {"cols": 5}, "link.fidelity": "character"})");
  BOOST_TEST(c.grid.rows == 3);
  BOOST_TEST(c.grid.cols == 5);
  BOOST_TEST(c.link.fidelity == Fidelity::character);
}

BOOST_AUTO_TEST_CASE(refuses_malformed_json_with_line_and_column) {
  std::string m = refusal([] { from("{\n  \"grid\": {\"rows\": 8,,\n}"); });
  BOOST_TEST(contains(m, "test.json:2:"), m);
  BOOST_TEST(contains(m, "malformed JSON"), m);
  BOOST_TEST(contains(refusal([] { from("[1, 2]"); }), "expected a JSON object"));
  // A number beyond a double is the parser's out_of_range, not a parse_error: it too is
  // a refusal at its line and column (it escaped as an uncaught exception, exit 1).
  m = refusal([] { from("{\n  \"quantum\": 1e309\n}"); });
  BOOST_TEST(contains(m, "test.json:2:"), m);
  BOOST_TEST(contains(m, "malformed JSON: number overflow parsing '1e309'"), m);
  BOOST_TEST(!contains(m, "json.exception"), m);
  BOOST_TEST(contains(refusal([] { load_config_file("/nonexistent/x.json"); }), "/nonexistent/x.json: cannot open"));
}

BOOST_AUTO_TEST_CASE(refuses_unknown_keys) {
  std::string m = refusal([] { from(R"({"grid": {"row": 8}})"); });
  BOOST_TEST(contains(m, "test.json:1:11: unknown key 'grid.row'"), m);
  BOOST_TEST(contains(m, "did you mean grid.rows"), m);
  m = refusal([] { from(R"({"grid": 8})"); });
  BOOST_TEST(contains(m, "unknown key 'grid'"), m);
  BOOST_TEST(contains(m, "grid.rows"), m);
  Config c;
  m = refusal([&] { set_field(c, "link.speed", "20e6"); });
  BOOST_TEST(contains(m, "unknown key 'link.speed'"), m);
}

// A field's error names the line and column of its key: nested, after strings holding
// braces, quotes and the same key names, and beside arrays.
BOOST_AUTO_TEST_CASE(field_errors_name_the_keys_line) {
  const std::string text =
      "{\n"
      "  \"name\": \"a \\\"grid\\\" {rows: 1}\",\n"
      "  \"description\": \"[\\\"rows\\\"]\",\n"
      "  \"grid\": {\"cols\": 2,\n"
      "           \"rows\": \"two\"},\n"
      "  \"link\": {\"rate\": 20e6}\n"
      "}\n";
  std::string m = refusal([&] { load_config_string(text, "t.json"); });
  BOOST_TEST(contains(m, "t.json:5:12: field grid.rows: expected an integer"), m);
  // keys are taken in order of name, so 'rows' is refused first: the top one, not the
  // one in the array (1:9)
  m = refusal([] { load_config_string("{\"x\": [{\"rows\": 1}],\n \"rows\": 1}", "u.json"); });
  BOOST_TEST(contains(m, "u.json:2:2: unknown key 'rows'"), m);
  m = refusal([] { load_config_string("{\"grid\": {\"rows\": 1},\n \"rows\": 1}", "v.json"); });
  BOOST_TEST(contains(m, "v.json:2:2: unknown key 'rows'"), m);
}

BOOST_AUTO_TEST_CASE(refuses_wrong_types) {
  BOOST_TEST(contains(refusal([] { from(R"({"grid": {"rows": "eight"}})"); }), "field grid.rows: expected an integer"));
  BOOST_TEST(contains(refusal([] { from(R"({"grid": {"rows": 2.5}})"); }), "field grid.rows"));
  BOOST_TEST(contains(refusal([] { from(R"({"strategy": "pipeline"})"); }), "expected one of distributed, farm"));
  BOOST_TEST(contains(refusal([] { from(R"({"link": {"rate": "fast"}})"); }), "field link.rate: expected a number"));
  BOOST_TEST(contains(refusal([] { from(R"({"quantum": "10 parsecs"})"); }), "unknown time unit"));
  BOOST_TEST(contains(refusal([] { from(R"({"t800": {"external_memory_bytes": -1}})"); }), "cannot be negative"));
  Config c;
  BOOST_TEST(contains(refusal([&] { set_field(c, "lbu.enabled", "maybe"); }), "expected true or false"));
  BOOST_TEST(contains(refusal([&] { set_field(c, "display.reply", "rgb"); }), "expected one of pixels, sums"));
  BOOST_TEST(contains(refusal([&] { set_field(c, "topology", "ring"); }), "expected one of torus, mesh, got 'ring'"));
  BOOST_TEST(contains(refusal([&] { set_field(c, "regions.allocation", "spread"); }),
                      "expected one of wrapped, folded, blocked"));
  BOOST_TEST(contains(refusal([&] { set_field(c, "lbu.pairing", "far"); }), "expected one of extremes, nearest"));
  BOOST_TEST(contains(refusal([] { from(R"({"topology": "hypercube"})"); }), "field topology: expected one of torus, mesh"));
  BOOST_TEST(contains(refusal([&] { set_field(c, "grid.rows", "8x"); }), "--set grid.rows=8x: expected an integer"));
}

BOOST_AUTO_TEST_CASE(refuses_zero_or_malformed_grid) {
  auto grid = [](const std::string& g) {
    return refusal([&] { load_machine(configs() + "grid2x2.json", {{"--grid", g}}); });
  };
  BOOST_TEST(contains(grid("0x4"), "grid.rows (from --grid): the grid needs at least one row"), grid("0x4"));
  BOOST_TEST(contains(grid("4x0"), "grid.cols"));
  BOOST_TEST(contains(grid("8"), "--grid '8': expected ROWSxCOLS"));
  BOOST_TEST(contains(grid("x8"), "expected ROWSxCOLS"));
  BOOST_TEST(contains(grid("4x-2"), "expected ROWSxCOLS"));
  BOOST_TEST(contains(grid("4x4x4"), "expected ROWSxCOLS"));
  BOOST_TEST(grid("3x5") == "");
  BOOST_TEST(contains(refusal([] { validate(from(R"({"grid": {"rows": -2}})")); }),
                      "grid.rows (from test.json)"));
}

BOOST_AUTO_TEST_CASE(refuses_bad_numbers) {
  auto set = [](const std::string& kv) {
    return refusal([&] { load_machine(configs() + "grid2x2.json", {{"--set", kv}}); });
  };
  BOOST_TEST(contains(set("link.rate=-20e6"), "link.rate (from --set): must be a positive bit rate"));
  BOOST_TEST(contains(refusal([] { load_machine(configs() + "grid2x2.json", {{"--link-rate", "-5"}}); }),
                      "link.rate (from --link-rate)"));
  BOOST_TEST(contains(set("link.rate=0"), "link.rate"));
  BOOST_TEST(contains(set("link.rate=1e5"), "link.rate (from --set): a T800 OS-link runs at 5e6, 10e6 or 20e6 bit/s with link.protocol os"));
  BOOST_TEST(contains(refusal([] { load_machine(configs() + "grid2x2.json", {{"--link", "ds"}, {"--link-rate", "5e6"}}); }),
                      "link.rate (from --link-rate): a DS-link runs at 10e6 to 200e6 bit/s with link.protocol ds (from --link), got 5e+06"));
  BOOST_TEST(contains(set("t800.clock_hz=0"), "t800.clock_hz"));
  BOOST_TEST(contains(set("quantum=0"), "quantum"));
  BOOST_TEST(contains(set("quantum=-1us"), "quantum"));
  // Below the 1 ps time resolution, and a cycle that would round to 0 ps.
  BOOST_TEST(contains(set("quantum=0.4e-12"), "quantum (from --set): must be at least 1 ps"));
  BOOST_TEST(set("quantum=1e-12") == "");
  BOOST_TEST(contains(set("t800.clock_hz=3e12"), "t800.clock_hz (from --set): must be at most 1e12 Hz"));
  BOOST_TEST(set("t800.clock_hz=1e12") == "");
  // Past the 64-bit picosecond range (1.8e7 s): held to 1e6 s, so time + duration fits.
  for (const char* kv : {"quantum=1e9", "t800.clock_hz=1e-7", "link.os_ack_delay_bits=1e18", "link.os_gap_bits=1e14",
                         "crossbar.hop_delay_bits=9e18", "crossbar.config_seconds=2e6", "ctrlbus.word_seconds=1e7",
                         "ctrlbus.arbitration_seconds=1e300", "lbu.poll_seconds=1e9", "display.poll_seconds=1e12",
                         "worker.poll_seconds=3e6"}) {
    const std::string key(kv, std::strchr(kv, '='));
    BOOST_TEST(contains(set(kv), key + " (from --set): must be at most 1e6 s"), kv);
  }
  BOOST_TEST(set("quantum=1e6") == "");
  BOOST_TEST(set("t800.clock_hz=1e-6") == "");
  BOOST_TEST(set("crossbar.hop_delay_bits=2e13") == "");  // 1e6 s at 20 Mbit/s
  // Polls shorter than one timer tick would silently wait a whole tick.
  for (const char* key : {"worker.poll_seconds", "lbu.poll_seconds", "display.poll_seconds"}) {
    BOOST_TEST(contains(set(std::string(key) + "=0.5us"), std::string(key) + " (from --set): must be at least 1e-6 s"));
    BOOST_TEST(set(std::string(key) + "=1us") == "");
  }
  BOOST_TEST(contains(set("t800.wait_states=-1"), "t800.wait_states"));
  BOOST_TEST(contains(set("link.cable_delay_seconds=-1ns"), "link.cable_delay_seconds (from --set): must be zero or more"));
  BOOST_TEST(contains(set("link.cable_delay_seconds=2e6"), "link.cable_delay_seconds (from --set): must be at most 1e6 s"));
  BOOST_TEST(set("link.cable_delay_seconds=50ns") == "");
  BOOST_TEST(contains(set("link.ds_rx_buffer_fcts=0"), "link.ds_rx_buffer_fcts (from --set): must be 1 to 64"));
  BOOST_TEST(contains(set("link.ds_rx_buffer_fcts=65"), "link.ds_rx_buffer_fcts"));
  BOOST_TEST(set("link.ds_rx_buffer_fcts=64") == "");
  BOOST_TEST(contains(set("lbu.disparity=0.5"), "lbu.disparity"));
  BOOST_TEST(contains(set("farm.chunk_pixels=0"), "farm.chunk_pixels"));
  BOOST_TEST(contains(set("router.buffers_per_class=0"), "router.buffers_per_class"));
  BOOST_TEST(contains(set("worker.collect_window=-1"), "worker.collect_window"));
  BOOST_TEST(contains(set("display.links=3"), "display.links"));
  BOOST_TEST(contains(set("display.max_per_poll=0"), "display.max_per_poll (from --set): must be 1 to 65536"));
  BOOST_TEST(set("display.max_per_poll=1") == "");
  BOOST_TEST(contains(set("debug.schedule_perturbation=-1"), "debug.schedule_perturbation (from --set): must be 0 (off)"));
  BOOST_TEST(contains(set("rows=3"), "unknown key 'rows'"));
  BOOST_TEST(contains(set("grid.rows"), "expected KEY=VALUE"));
}

BOOST_AUTO_TEST_CASE(link_budget_two_routers_fit_any_torus) {
  for (auto g : {"1x1", "1x2", "2x2", "3x3", "8x8", "16x16"}) {
    BOOST_TEST_CONTEXT(g) {
      Config c = load_machine(configs() + "supernode64.json",
                              {{"--grid", g}, {"--set", "crossbar.ports=256"}, {"--set", "display.enabled=false"},
                               {"--set", "lbu.enabled=false"}});
      for (auto& t : node_wiring(c)) BOOST_TEST(t.links.size() <= 4u);
    }
  }
  // 8x8 with two routers: worker, row router and column router use exactly 4 links each.
  Config c = load_machine(configs() + "supernode64.json", {});
  auto w = node_wiring(c);
  BOOST_REQUIRE(w.size() == 3u);
  BOOST_TEST(w[0].role == "worker");
  BOOST_TEST(w[0].links.size() == 4u);
  BOOST_TEST(w[1].links.size() == 4u);
  BOOST_TEST(w[2].links.size() == 4u);
}

BOOST_AUTO_TEST_CASE(refuses_more_than_four_links) {
  auto m = refusal([] { load_machine(configs() + "supernode64.json", {{"--routers", "1"}}); });
  BOOST_TEST(contains(m, "routers_per_worker (from --routers)"), m);
  BOOST_TEST(contains(m, "each router needs 5 links"), m);
  BOOST_TEST(contains(m, "but a T800 has 4"), m);
  m = refusal([] { load_machine(configs() + "supernode64.json", {{"--routers", "0"}}); });
  BOOST_TEST(contains(m, "each worker needs 6 links"), m);
  m = refusal([] { load_machine(configs() + "supernode64.json", {{"--routers", "3"}}); });
  BOOST_TEST(contains(m, "at most 2"), m);
  BOOST_TEST(contains(refusal([] { load_machine(configs() + "supernode64.json", {{"--routers", "-1"}}); }),
                      "cannot be negative"));
  // Short rings need fewer links: a 2x2 torus fits one router, or none.
  BOOST_TEST(refusal([] { load_machine(configs() + "grid2x2.json", {{"--routers", "1"}}); }) == "");
  BOOST_TEST(refusal([] { load_machine(configs() + "grid2x2.json", {{"--routers", "0"}}); }) == "");
  BOOST_TEST(refusal([] { load_machine(configs() + "grid2x2.json", {{"--routers", "0"}, {"--grid", "2x3"}}); }) != "");
  BOOST_TEST(refusal([] { load_machine(configs() + "grid2x2.json", {{"--routers", "1"}, {"--grid", "2x8"}}); }) == "");
  BOOST_TEST(refusal([] { load_machine(configs() + "grid2x2.json", {{"--routers", "1"}, {"--grid", "3x3"}}); }) != "");
}

// A worker keeps no link for a switch the machine does not have: the LBU crossbar only
// with the distributed strategy, the LBU on and 2+ workers; the display switch only with
// the display on.  Until the sixteenth session both were always counted, so a worker
// that routes itself was refused on any grid wider than 2x2.
BOOST_AUTO_TEST_CASE(worker_links_only_to_switches_that_exist) {
  auto uses = [](const std::vector<Override>& o) {
    std::string s;
    const std::vector<TransputerLinks> w = node_wiring(load_machine(configs() + "supernode64.json", o));
    for (auto u : w[0].links)
      s += (s.empty() ? "" : ",") + std::string(transray::fw::port_name(u));
    return s;
  };
  BOOST_TEST(uses({}) == "row router,column router,LBU crossbar,display switch");
  BOOST_TEST(uses({{"--set", "lbu.enabled=false"}}) == "row router,column router,display switch");
  BOOST_TEST(uses({{"--strategy", "farm"}}) == "row router,column router,display switch");
  BOOST_TEST(uses({{"--set", "display.enabled=false"}}) == "row router,column router,LBU crossbar");
  BOOST_TEST(uses({{"--grid", "1x1"}}) == "row router,column router,display switch");  // one worker: no LBU
  BOOST_TEST(uses({{"--routers", "0"}, {"--grid", "4x4"}, {"--set", "lbu.enabled=false"},
                   {"--set", "display.enabled=false"}}) == "east,west,south,north");
  BOOST_TEST(uses({{"--routers", "0"}, {"--grid", "2x3"}, {"--strategy", "farm"}}) == "east,west,south,display switch");
  // What is still too much is refused with the links it counted.
  auto m = refusal([] {
    load_machine(configs() + "supernode64.json", {{"--routers", "0"}, {"--grid", "4x4"}, {"--set", "lbu.enabled=false"}});
  });
  BOOST_TEST(contains(m, "each worker needs 5 links (east, west, south, north, display switch)"), m);
}

// network = switched: the crossbar link is the worker's only link to the others, so no
// ring or router links; the LBU and the routers must be off (said in one message), and
// the farm, which passes no rays, is refused.
BOOST_AUTO_TEST_CASE(switched_network_wiring_and_refusals) {
  const std::vector<Override> sw = {{"--set", "network=switched"}, {"--routers", "0"}, {"--set", "lbu.enabled=false"}};
  const Config c = load_machine(configs() + "supernode64.json", sw);
  BOOST_TEST((c.network == Network::switched));
  const std::vector<TransputerLinks> w = node_wiring(c);
  BOOST_TEST(w.size() == 1u);  // the worker alone: no routers
  std::string links;
  for (auto u : w[0].links) links += (links.empty() ? "" : ",") + std::string(transray::fw::port_name(u));
  BOOST_TEST(links == "LBU crossbar,display switch");
  BOOST_TEST(attachments(c).lbu_switch);
  BOOST_TEST(attachments(c).rays_by_switch);
  auto m = refusal([] { load_machine(configs() + "supernode64.json", {{"--set", "network=switched"}}); });
  BOOST_TEST(contains(m, "network (from --set): switched"), m);
  BOOST_TEST(contains(m, "lbu.enabled=false (from " + configs() + "supernode64.json)"), m);
  BOOST_TEST(contains(m, "add --set lbu.enabled=false --routers 0"), m);
  m = refusal([] {
    load_machine(configs() + "supernode64.json",
                 {{"--set", "network=switched"}, {"--routers", "0"}, {"--set", "lbu.enabled=false"}, {"--strategy", "farm"}});
  });
  BOOST_TEST(contains(m, "the farm passes none"), m);
  m = refusal([] {
    load_machine(configs() + "supernode64.json", {{"--set", "network=switched"}, {"--routers", "0"},
                                                   {"--set", "lbu.enabled=false"}, {"--set", "crossbar.ports=63"}});
  });
  BOOST_TEST(contains(m, "crossbar.ports"), m);
  m = refusal([] { load_machine(configs() + "supernode64.json", {{"--set", "network=ring"}}); });
  BOOST_TEST(contains(m, "network"), m);
  // the policies: oldest queue and one way unless set
  BOOST_TEST((c.switched.request == transray::fw::SwitchedRequest::oldest));
  BOOST_TEST(!c.switched.both_ways);
  std::vector<Override> policies = sw;
  policies.push_back({"--set", "switched.request=fullest"});
  policies.push_back({"--set", "switched.both_ways=true"});
  const Config p = load_machine(configs() + "supernode64.json", policies);
  BOOST_TEST((p.switched.request == transray::fw::SwitchedRequest::fullest));
  BOOST_TEST(p.switched.both_ways);
  m = refusal([] { load_machine(configs() + "supernode64.json", {{"--set", "switched.request=longest"}}); });
  BOOST_TEST(contains(m, "switched.request"), m);
  BOOST_TEST(contains(m, "oldest, fullest"), m);
}

BOOST_AUTO_TEST_CASE(refuses_too_few_switch_ports) {
  auto m = refusal([] { load_machine(configs() + "supernode64.json", {{"--grid", "9x9"}}); });
  BOOST_TEST(contains(m, "crossbar.ports"), m);
  m = refusal([] {
    load_machine(configs() + "supernode64.json", {{"--grid", "9x9"}, {"--set", "crossbar.ports=81"}});
  });
  BOOST_TEST(contains(m, "display.switch_ports"), m);
  // The LBU crossbar has one C004 port per worker: 256 workers need the LBU off.
  m = refusal([] {
    load_machine(configs() + "supernode64.json",
                 {{"--grid", "16x16"}, {"--set", "crossbar.ports=256"}, {"--set", "display.enabled=false"}});
  });
  BOOST_TEST(contains(m, "lbu.enabled"), m);
  BOOST_TEST(refusal([] {
               load_machine(configs() + "supernode64.json", {{"--grid", "16x16"}, {"--set", "crossbar.ports=256"},
                                                              {"--set", "display.enabled=false"},
                                                              {"--set", "lbu.enabled=false"}});
             }) == "");
  // Without the LBU there is no crossbar: its port count does not matter (it refused a
  // 16x16 machine with the LBU off unless crossbar.ports was raised too).
  BOOST_TEST(refusal([] {
               load_machine(configs() + "supernode64.json",
                            {{"--grid", "16x16"}, {"--set", "display.enabled=false"}, {"--set", "lbu.enabled=false"}});
             }) == "");
  BOOST_TEST(refusal([] {
               load_machine(configs() + "supernode64.json", {{"--grid", "9x9"}, {"--strategy", "farm"},
                                                              {"--set", "display.switch_ports=90"}});
             }) == "");
}

BOOST_AUTO_TEST_CASE(refuses_database_larger_than_memory) {
  Config c = load_machine(configs() + "grid2x2.json", {{"--set", "t800.external_memory_bytes=1000"}});
  BOOST_TEST(refusal([&] { check_databases_fit(c, {10, 1000, 0, 999}); }) == "");
  auto m = refusal([&] { check_databases_fit(c, {10, 1000, 1001, 999}); });
  BOOST_TEST(contains(m, "t800.external_memory_bytes (from --set)"), m);
  BOOST_TEST(contains(m, "worker 2 (row 1, column 0) needs 1001 bytes"), m);
}

BOOST_AUTO_TEST_CASE(unknown_override_option) {
  Config c;
  BOOST_TEST(contains(refusal([&] { apply_overrides(c, {{"--grd", "2x2"}}); }), "unknown machine option"));
}
