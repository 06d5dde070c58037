// `transray machine --arch FILE [overrides] [--json] [--signals [PATTERN]]`: what a
// configuration builds, without rendering: the transputers and links of a node and of the
// whole machine, the memories, switches and timing (or the effective configuration as
// JSON), and with --signals every name a `render --vcd --trace` pattern can select.
// Exit 2 for a configuration the builder refuses (the same message `render` gives).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "platform/config.h"
#include "platform/elaborate.h"
#include "platform/render_machine.h"
#include "trace/trace.h"

namespace {

namespace pf = transray::hw::platform;

std::string mib(std::uint64_t bytes) {
  char b[32];
  if (bytes >= (1u << 20) && bytes % (1u << 20) == 0)
    std::snprintf(b, sizeof b, "%llu MiB", static_cast<unsigned long long>(bytes >> 20));
  else if (bytes >= 1024 && bytes % 1024 == 0)
    std::snprintf(b, sizeof b, "%llu KiB", static_cast<unsigned long long>(bytes >> 10));
  else
    std::snprintf(b, sizeof b, "%llu bytes", static_cast<unsigned long long>(bytes));
  return b;
}

void describe(const pf::Config& c, const std::vector<pf::Override>& overrides, const std::string& arch) {
  const int workers = c.workers(), routers = workers * c.routers_per_worker;
  const bool display = c.display.enabled;
  const transray::fw::Attachments at = pf::attachments(c);
  const std::size_t grid_links =
      transray::fw::grid_links(c.grid.rows, c.grid.cols, c.topology == pf::Topology::torus, c.routers_per_worker, at).size();
  std::printf("%s%s%s\n", c.name.c_str(), c.description.empty() ? "" : ": ", c.description.c_str());
  if (const std::vector<std::string> files = pf::config_files(arch); files.size() > 1) {
    std::printf("  extends     ");  // the files the configuration was read from, the file given first
    for (std::size_t k = 1; k < files.size(); ++k) std::printf(" %s", files[k].c_str());
    std::printf("\n");
  }
  if (!overrides.empty()) {  // the description is the file's: say what the command line changed
    std::printf("  overridden  ");
    for (const pf::Override& o : overrides) std::printf(" %s %s", o.option.c_str(), o.value.c_str());
    std::printf("\n");
  }
  std::printf("  workers      %d (%dx%d %s), %s strategy, %s regions (%s allocation)\n", workers, c.grid.rows,
              c.grid.cols, pf::to_string(c.topology), pf::to_string(c.strategy), pf::to_string(c.subdivision),
              pf::to_string(c.regions.allocation));
  std::printf("  transputers  %d: %d workers, %d routers (%d per worker), the master%s\n",
              workers + routers + 1 + (display ? 1 : 0), workers, routers, c.routers_per_worker,
              display ? ", the display" : "");
  std::printf("  a node       ");
  bool first = true;
  for (const pf::TransputerLinks& t : pf::node_wiring(c)) {
    std::printf("%s%s [", first ? "" : "; ", t.role.c_str());
    for (std::size_t l = 0; l < t.links.size(); ++l) std::printf("%s%s", l ? " " : "", pf::to_string(t.links[l]));
    std::printf("]");
    first = false;
  }
  std::printf("\n");
  std::string link_extras;  // what differs from a plain backplane link
  if (c.link.protocol == pf::LinkProtocol::ds)
    link_extras += ", " + std::to_string(8 * c.link.ds_rx_buffer_fcts) + "-character receive buffers";
  if (c.link.cable_delay_seconds > 0) {
    char d[48];
    std::snprintf(d, sizeof d, ", %g us of cable each way", c.link.cable_delay_seconds * 1e6);
    link_extras += d;
  }
  std::printf("  links        %zu on the grid, %s at %g Mbit/s, %s fidelity%s\n", grid_links,
              pf::to_string(c.link.protocol), c.link.rate / 1e6, pf::to_string(c.link.fidelity), link_extras.c_str());
  std::printf("  T800         %g MHz, %s on-chip, %s external (%d wait state%s), quantum %g us%s\n",
              c.t800.clock_hz / 1e6, mib(c.t800.onchip_bytes).c_str(), mib(c.t800.external_memory_bytes).c_str(),
              c.t800.wait_states, c.t800.wait_states == 1 ? "" : "s", c.quantum * 1e6,
              c.t800.sync_on_communication ? ", syncs on communication" : "");
  // The cycle table and costs, every one a field (docs/t800.md 3 and 4).
  const auto& sn = c.t800.cycles_single;
  const auto& db = c.t800.cycles_double;
  char db_int[64] = "";  // REAL64 code's integer prices, said only where they differ
  if (db.int_alu != sn.int_alu || db.int_mul != sn.int_mul || db.branch != sn.branch)
    std::snprintf(db_int, sizeof db_int, " (REAL64 %u/%u/%u)", db.int_alu, db.int_mul, db.branch);
  std::printf("  T800 cycles  FP add/mul/div/sqrt/cmp %u/%u/%u/%u/%u (REAL64 %u/%u/%u/%u/%u), integer alu/mul/branch "
              "%u/%u/%u%s, %g %% of integer cycles under the FPU; switch %u, channel %u, link %u\n",
              sn.fp_add, sn.fp_mul, sn.fp_div, sn.fp_sqrt, sn.fp_cmp, db.fp_add, db.fp_mul, db.fp_div, db.fp_sqrt,
              db.fp_cmp, sn.int_alu, sn.int_mul, sn.branch, db_int, c.t800.fpu_overlap * 100, c.t800.switch_cycles,
              c.t800.chan_cycles, c.t800.link_cycles);
  std::printf("  control bus  the master and %d worker registers, %g us a register access (%g us grant + %g us word)\n",
              c.workers(), (c.ctrlbus.arbitration_seconds + c.ctrlbus.word_seconds) * 1e6,
              c.ctrlbus.arbitration_seconds * 1e6, c.ctrlbus.word_seconds * 1e6);
  if (at.rays_by_switch)
    std::printf("  rays         switched: the master joins two workers through the %d-port crossbar for each "
                "communication (sweeps every %g ms); workers ask for their %s queue, %s; no LBU\n",
                c.crossbar.ports, c.lbu.poll_seconds * 1e3, transray::fw::to_string(c.switched.request),
                c.switched.both_ways ? "frames go both ways" : "frames go one way");
  else if (at.lbu_switch)
    std::printf("  LBU          crossbar of %d ports, polls every %g ms, pairs at disparity %g with the %s\n",
                c.crossbar.ports, c.lbu.poll_seconds * 1e3, c.lbu.disparity,
                c.lbu.pairing == transray::fw::LbuPairing::nearest ? "nearest free worker" : "least loaded free worker");
  else
    std::printf("  LBU          none\n");
  if (display)
    std::printf("  display      switch of %d ports, %d display links, polls every %g ms, workers reply with %s\n",
                c.display.switch_ports, c.display.links, c.display.poll_seconds * 1e3,
                c.display.reply == transray::fw::DisplayReply::pixels ? "resolved pixels (6 bytes)" : "slot sums (32 bytes)");
  else
    std::printf("  display      none (the host collects the image)\n");
}

int run_machine_command(int argc, char** argv) {
  CLI::App app{"Describe the machine a configuration builds (nothing is rendered): its nodes, links, memories and "
               "switches, the effective configuration (--json), or the signals a VCD can trace (--signals)",
               argv[0]};
  std::string arch;
  std::vector<pf::Override> overrides;
  bool json = false;
  std::string signals;
  app.add_option("--arch", arch, "the machine's JSON file")->required();
  pf::add_override_options(app, overrides);
  auto* json_opt =
      app.add_flag("--json", json, "print the effective configuration as JSON (what a render's stats call `machine`)");
  auto* signals_opt = app.add_option("--signals", signals,
                                     "list the traceable signals matching PATTERN (comma-separated globs; "
                                     "default *), one a line")
                          ->expected(0, 1)
                          ->default_str("*")
                          ->excludes(json_opt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  pf::Config config;
  try {
    config = pf::load_machine(arch, overrides);
  } catch (const pf::ConfigError& e) {
    std::cerr << "transray machine: " << e.what() << "\n";
    return 2;
  }
  if (signals_opt->count() > 0) {
    if (signals.empty()) signals = "*";
    // Build the machine (SystemC elaboration, no simulation): every model registers what
    // it can trace as it is constructed.
    transray::render::FilmLayout layout;
    layout.width = layout.height = 1;
    try {
      (void)pf::elaborate(config, layout);
    } catch (const std::exception& e) {
      std::cerr << "transray machine: " << e.what() << "\n";
      return 2;
    }
    const auto patterns = transray::hw::trace::split_patterns(signals);
    std::size_t n = 0;
    for (const std::string& name : transray::hw::trace::trace_service::instance().registered_names()) {
      bool hit = false;
      for (const std::string& p : patterns) hit = hit || transray::hw::trace::glob_match(p, name);
      if (!hit) continue;
      std::printf("%s\n", name.c_str());
      ++n;
    }
    if (config.link.fidelity != pf::Fidelity::bit)
      std::fprintf(stderr,
                   "(%zu signals; a link's wires, LINK.%s, exist at bit fidelity: a --trace pattern that names "
                   "them builds that link so)\n",
                   n, config.link.protocol == pf::LinkProtocol::os ? "os.data0/1" : "ds.d0/s0/d1/s1");
    return 0;
  }
  if (json) {
    std::cout << pf::to_json(config).dump(2) << "\n";
    return 0;
  }
  describe(config, overrides, arch);
  return 0;
}

const transray::app::RegisterCommand reg{"machine", "describe a machine configuration (nodes, links, signals)",
                                         &run_machine_command};

}  // namespace
