// `transray bench-link`: one link, one transfer (optionally both ways at once), one JSON
// object on stdout.  Each run is its own SystemC elaboration.
#define SC_INCLUDE_DYNAMIC_PROCESSES  // sc_spawn
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdint>
#include <iostream>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <systemc>

#include "command.h"
#include "link/link_if.h"
#include "trace/trace.h"

namespace {

using namespace transray::hw::link;

struct bench_top : sc_core::sc_module {
  bench_top(const sc_core::sc_module_name& nm, const link_params& p, std::uint64_t bytes,
            std::uint64_t chunk, bool bidir)
      : sc_core::sc_module(nm), bytes_(bytes), chunk_(chunk), bidir_(bidir) {
    link = make_link("link0", p);
    for (unsigned d = 0; d < 2; ++d) {
      payload[d].resize(bytes);
      std::uint32_t x = 0x12345678u + d;  // fixed seed: runs are reproducible
      for (auto& b : payload[d]) {
        x = x * 1664525u + 1013904223u;
        b = static_cast<std::uint8_t>(x >> 24);
      }
      got[d].assign(bytes, 0);
    }
    const unsigned dirs = bidir ? 2 : 1;
    for (unsigned d = 0; d < dirs; ++d) {
      sc_core::sc_spawn([this, d] { sender(d); }, sc_core::sc_gen_unique_name("sender"));
      sc_core::sc_spawn([this, d] { receiver(d); }, sc_core::sc_gen_unique_name("receiver"));
    }
    pending_ = 2 * dirs;
  }
  void sender(unsigned d) {
    for (std::uint64_t off = 0; off < bytes_; off += chunk_)
      link->end(d).send(payload[d].data() + off, std::min(chunk_, bytes_ - off));
    send_done[d] = sc_core::sc_time_stamp().value();
    finish();
  }
  void receiver(unsigned d) {
    for (std::uint64_t off = 0; off < bytes_; off += chunk_)
      link->end(1 - d).receive(got[d].data() + off, std::min(chunk_, bytes_ - off));
    recv_done[d] = sc_core::sc_time_stamp().value();
    finish();
  }
  void finish() {
    if (--pending_ == 0) {
      for (unsigned d = 0; d < 2; ++d) final_stats[d] = link->stats(d);
      sc_core::sc_stop();
    }
  }
  std::unique_ptr<link_if> link;
  std::vector<std::uint8_t> payload[2], got[2];
  std::uint64_t send_done[2] = {0, 0}, recv_done[2] = {0, 0};
  direction_stats final_stats[2];
  std::uint64_t bytes_, chunk_;
  bool bidir_;
  int pending_ = 0;
};

int run_bench_link(int argc, char** argv) {
  CLI::App app{"Simulate one link transfer and print one JSON object with its timing.",
               "transray bench-link"};
  std::string proto_s = "os", fid_s = "message", vcd, trace_pat;
  double rate_d = 0;
  std::uint64_t rate = 0, bytes = 0, chunk = 0;
  unsigned hops = 0;
  bool bidir = false, no_eop = false;
  link_params p;
  app.add_option("--protocol", proto_s, "os | ds")->check(CLI::IsMember({"os", "ds"}));
  app.add_option("--rate", rate_d, "bit rate in bit/s (OS 5e6/10e6/20e6, DS 10e6..200e6)")
      ->required();
  app.add_option("--bytes", bytes, "payload bytes per direction")->required();
  app.add_flag("--bidirectional", bidir, "the same transfer in both directions at once");
  app.add_option("--fidelity", fid_s, "message | character | bit")
      ->check(CLI::IsMember({"message", "character", "bit"}));
  app.add_option("--hops", hops, "C004-like switches on the path (each adds the hop delay)");
  app.add_option("--chunk", chunk, "bytes per send()/receive() call (default: all)");
  app.add_option("--hop-delay-bits", p.hop_delay_bits, "delay per switch, bit times")
      ->capture_default_str();
  app.add_option("--ack-delay-bits", p.os_ack_delay_bits, "OS: ack start after data start bit")
      ->capture_default_str();
  app.add_option("--gap-bits", p.os_gap_bits, "OS: next data packet after the ack's end")
      ->capture_default_str();
  app.add_option("--rx-buffer-fcts", p.ds_rx_buffer_fcts, "DS: receive buffer in FCTs (x8 chars)")
      ->capture_default_str();
  app.add_flag("--no-eop", no_eop, "DS: no EOP after each send()");
  app.add_option("--vcd", vcd, "write a VCD file of the selected signals");
  app.add_option("--trace", trace_pat, "comma-separated glob patterns, e.g. 'top.link0.*'");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (!(rate_d >= 1 && rate_d <= 1e12) || rate_d != static_cast<double>(static_cast<std::uint64_t>(rate_d))) {
    std::cerr << "transray bench-link: --rate: expected a whole number of bit/s\n";
    return 2;
  }
  rate = static_cast<std::uint64_t>(rate_d);
  if (bytes == 0) {
    std::cerr << "transray bench-link: --bytes: expected a positive number of bytes\n";
    return 2;
  }
  if (chunk == 0) chunk = bytes;
  parse_protocol(proto_s, p.proto);
  parse_fidelity(fid_s, p.level);
  p.rate_bps = rate;
  p.hops = hops;
  p.ds_eop = !no_eop;

  std::unique_ptr<bench_top> top;
  std::unique_ptr<transray::hw::trace::vcd_session> vcd_s;
  try {
    derive_timing(p);  // parameter errors are bad input (exit 2), before any file is made
    vcd_s = std::make_unique<transray::hw::trace::vcd_session>(vcd, trace_pat);
    top = std::make_unique<bench_top>("top", p, bytes, chunk, bidir);
  } catch (const std::exception& e) {
    // bad parameters or an unwritable --vcd path: bad input, and no half-made VCD left
    if (dynamic_cast<const std::bad_alloc*>(&e))
      std::cerr << "transray bench-link: --bytes " << bytes << ": out of host memory for the transfer's buffers\n";
    else
      std::cerr << "transray bench-link: " << e.what() << "\n";
    if (vcd_s && vcd_s->active()) {
      const std::string f = transray::hw::trace::trace_service::instance().file();
      vcd_s.reset();
      std::remove(f.c_str());
    }
    return 2;
  }
  // stdout carries the JSON object only: silence the kernel's "stopped by user" info.
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  const auto h0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  sc_core::sc_start();
  const double host = std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  vcd_s.reset();  // close the VCD before reporting

  const auto& lt = top->link->timing();
  const unsigned dirs = bidir ? 2 : 1;
  std::uint64_t last = 0, events = 0, wire_bits = 0;
  bool ok = true;
  nlohmann::json per_dir = nlohmann::json::array();
  for (unsigned d = 0; d < dirs; ++d) {
    const auto& s = top->final_stats[d];
    last = std::max(last, top->recv_done[d]);
    ok = ok && top->got[d] == top->payload[d];
    per_dir.push_back({{"direction", d},
                       {"send_complete_seconds", top->send_done[d] * 1e-12},
                       {"receive_complete_seconds", top->recv_done[d] * 1e-12},
                       {"payload_MBps", bytes / (top->recv_done[d] * 1e-12) / 1e6},
                       {"credit_stalls", s.credit_stalls}});
  }
  nlohmann::json wires = nlohmann::json::array();
  for (unsigned d = 0; d < 2; ++d) {
    const auto& s = top->final_stats[d];
    events += s.kernel_events;
    wire_bits += s.wire_bits;
    wires.push_back({{"wire", d},
                     {"data_chars", s.data_chars},
                     {"acks", s.acks},
                     {"fcts", s.fcts},
                     {"eops", s.eops},
                     {"nulls", s.nulls},
                     {"busy_seconds", s.busy_ps * 1e-12},
                     {"wire_bits", s.wire_bits},
                     {"parity_errors", s.parity_errors},
                     {"disconnects", s.disconnects},
                     {"kernel_events", s.kernel_events}});
  }
  nlohmann::json j;
  j["protocol"] = proto_s;
  j["rate"] = rate;
  j["fidelity"] = fid_s;
  j["hops"] = hops;
  j["bidirectional"] = bidir;
  j["bytes"] = bytes;
  j["chunk"] = chunk;
  j["simulated_seconds"] = last * 1e-12;
  j["simulated_ps"] = last;
  j["payload_MBps"] = bytes / (last * 1e-12) / 1e6;
  j["host_seconds"] = host;
  j["host_cpu_seconds"] = cpu;  // process CPU time: steadier than wall time on a busy host
  j["bit_ps"] = lt.bit_ps;
  j["bit_ps_exact"] = lt.bit_ps_exact;
  j["events"] = events;
  j["characters"] = top->final_stats[0].data_chars + top->final_stats[1].data_chars;
  j["verified"] = ok;
  j["directions"] = per_dir;
  j["wires"] = wires;
  if (p.level == fidelity::bit) {
    j["wire_bits"] = wire_bits;
    j["wire_bits_per_host_second"] = host > 0 ? wire_bits / host : 0.0;
    j["wire_bits_per_cpu_second"] = cpu > 0 ? wire_bits / cpu : 0.0;
  }
  std::cout << j.dump() << "\n";
  return ok ? 0 : 1;
}

const transray::app::RegisterCommand reg{"bench-link", "simulate one OS-/DS-link transfer (JSON)",
                                         &run_bench_link};
}  // namespace
