#pragma once
// A C004-like programmable link crossbar (the seed's Supernode switch has 72 links; the
// size is a parameter).  State: which input drives each output.  Commands arrive as C004
// bytes (commands.h) over the switch's configuration link, a real OS-link built with
// hw/link (end 0 = the controller's side, end 1 = the switch), so the configuration
// latency is that link's own timing for the command bytes, plus `settle` after the last
// byte of each command before the new setting takes effect (and before an enquire reply
// is sent back).
//
// Two ways to drive it (use one, not both):
//  * configure()/connect()/... from C++ (an SC_THREAD): several requesters are arbitrated
//    (FIFO or fixed priority, xbar::arbiter), each request is sent command by command on
//    the configuration link and returns once every command has taken effect;
//  * bind firmware to config_end() and write the bytes yourself (then never call
//    configure(): the configuration link must have a single driver).
// The data path is not here: xbar::fabric joins link ends through one or more crossbars.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"
#include "switch/arbiter.h"
#include "switch/commands.h"

namespace transray::hw::xbar {

struct crossbar_params {
  int ports = 72;  // seed: "programmable switches of up to 72 links" (Supernode); C004: 32
  // Delay a signal suffers passing through: TN19 1.6-2 bit times, datasheet "on average
  // 1.75" (hardware-facts section 4, C).  Applied by xbar::fabric to routed links.
  double hop_delay_bits = 1.75;
  // Internal time from the last byte of a command to the new setting (U: not found; one
  // period of the 5 MHz ClockIn is this model's guess).
  sc_core::sc_time settle = sc_core::sc_time(200, sc_core::SC_NS);
  // The configuration link: an OS-link (TN19: C004 links run at 10 or 20 Mbit/s).
  link::link_params config_link = [] {
    link::link_params p;
    p.proto = link::protocol::os;
    p.level = link::fidelity::message;
    p.rate_bps = 10'000'000;
    return p;
  }();
  arbitration policy = arbitration::fifo;
  int requesters = 1;  // distinct requester ids 0..requesters-1 for configure()
};

struct crossbar_stats {
  std::uint64_t commands = 0;       // applied (enquires included)
  std::uint64_t refused = 0;        // bad bytes that arrived on the configuration link
  std::uint64_t presets = 0;        // zero-time settings (preset())
  std::uint64_t configure_calls = 0;
  sc_core::sc_time total_service;   // sum of (done - granted) over configure() calls
  std::string last_error;
};

class crossbar : public sc_core::sc_module {
 public:
  crossbar(sc_core::sc_module_name name, crossbar_params params = {});
  ~crossbar() override;

  int ports() const { return params_.ports; }
  const crossbar_params& params() const { return params_; }
  // Input driving output `out`, -1 if none.  Throws std::out_of_range on a bad port.
  int driver_of(int out) const;
  // The traced state of output `out` ("<name>.out<N>": driving input or -1).
  const sc_core::sc_signal<int>& output_signal(int out) const;

  // Arbitrated configuration from an SC_THREAD.  `bytes` may hold several commands; it is
  // checked first (std::invalid_argument naming the byte, the command and the valid
  // range, before any simulated time passes).  Returns the enquire replies in order.
  std::vector<std::uint8_t> configure(int requester, const std::vector<std::uint8_t>& bytes);
  void connect(int requester, int in, int out);
  void link_pair(int requester, int a, int b);
  int enquire(int requester, int out);  // input driving out, -1 if unconnected
  void reset(int requester);
  void disconnect_output(int requester, int out);
  void disconnect_pair(int requester, int a, int b);

  // Zero-time setting during elaboration (the boot configuration).  Throws
  // std::invalid_argument on a bad command, std::logic_error once simulation runs.
  void preset(const std::vector<std::uint8_t>& bytes);

  // Controller side of the configuration link, for firmware that drives it directly.
  link::link_end_if& config_end() { return config_link_->end(0); }
  link::link_if& config_link() { return *config_link_; }

  // Called after every change of the switch state (fabric uses this to re-route).
  void on_change(std::function<void()> listener) { listeners_.push_back(std::move(listener)); }
  const sc_core::sc_event& changed_event() const { return changed_; }

  const crossbar_stats& stats() const { return stats_; }
  const arbiter_stats& arbitration_stats() const { return arbiter_.stats(); }

 private:
  void server();  // SC_THREAD on the switch's end of the configuration link
  void apply(const command& c);
  void driver();  // SC_THREAD on the controller's end, serving configure()
  std::vector<std::uint8_t> checked_encode(const command& c) const;
  void refuse(const std::string& why);

  crossbar_params params_;
  std::vector<int> driver_;
  std::vector<std::unique_ptr<sc_core::sc_signal<int>>> out_sig_;  // traced as <name>.outN
  std::unique_ptr<link::link_if> config_link_;
  arbiter arbiter_;
  const std::vector<command>* job_ = nullptr;  // commands of the granted configure()
  std::vector<std::uint8_t> job_replies_;
  sc_core::sc_event job_ev_, job_done_ev_;
  std::uint64_t processed_ = 0;  // commands taken off the configuration link (applied or refused)
  sc_core::sc_event processed_ev_;
  sc_core::sc_event changed_;
  std::vector<std::function<void()>> listeners_;
  crossbar_stats stats_;
};

}  // namespace transray::hw::xbar
