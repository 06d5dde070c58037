#include "platform/elaborate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "ctrlbus/bus_master.h"
#include "ctrlbus/control_bus.h"
#include "ctrlbus/register_payload.h"
#include "ctrlbus/worker_target.h"
#include "firmware/wiring.h"
#include "platform/frame_store_port.h"
#include "trace/trace.h"

namespace transray::hw::platform {

namespace {

// Worker side of the control bus: its register target, accessed from the worker's CPU.
class HwRegisters : public fw::ControlRegisters {
 public:
  explicit HwRegisters(ctrlbus::worker_target* t) : t_(t) {}
  void publish_load(runtime::Context& ctx, std::uint32_t v) override {
    ctx.charge_cycles(4);  // a store to the register
    ctx.synchronise();
    t_->publish_load(v);
  }
  bool take_command(runtime::Context& ctx, std::uint32_t& word) override {
    ctx.charge_cycles(4);
    ctx.synchronise();
    ctrlbus::command c;
    if (!t_->try_take_command(c)) return false;
    word = c.encode();
    return true;
  }

 private:
  ctrlbus::worker_target* t_;
};

// Master side: one transaction per access on the control bus, timed by the bus
// (ctrlbus::control_bus, begin_timed / timed_access): the master CPU waits for it, so
// its phases are charged to the master's CPU (the address phase, then, once SystemC is
// there and the register has been accessed, the data phase), and the bus needs no
// SystemC thread of its own.  The master is the bus's only initiator, so arbitration
// never acts.
class HwBus : public fw::ControlBus {
 public:
  HwBus(ctrlbus::control_bus* bus, int workers, std::uint64_t cycle_ps)
      : bus_(bus), workers_(workers), cycle_ps_(cycle_ps),
        address_cycles_(cycles_of(bus->address_phase())) {}
  int workers() const override { return workers_; }
  std::uint32_t read_load(runtime::Context& ctx, int w) override {
    return access(ctx, w, tlm::TLM_READ_COMMAND, ctrlbus::reg_load, 0);
  }
  void write_command(runtime::Context& ctx, int w, std::uint32_t word) override {
    access(ctx, w, tlm::TLM_WRITE_COMMAND, ctrlbus::reg_command, word);
  }

 private:
  std::uint64_t cycles_of(const sc_core::sc_time& t) const {
    return (static_cast<std::uint64_t>(t.value()) + cycle_ps_ - 1) / cycle_ps_;
  }
  std::uint32_t access(runtime::Context& ctx, int w, tlm::tlm_command cmd, std::uint32_t reg, std::uint32_t value) {
    bus_->begin_timed(sc_core::sc_time::from_value(ctx.now_ps()));
    ctx.charge_cycles(address_cycles_);
    ctx.synchronise();
    // One payload for every access (the master's accesses are sequential): constructing
    // one allocates its extension array, and a 16x16 frame makes some 190 000 accesses.
    tlm::tlm_generic_payload& gp = gp_;
    ctrlbus::set_register_access(gp, cmd, static_cast<std::uint64_t>(w) * bus_->params().window + reg, value);
    const sc_core::sc_time rest = bus_->timed_access(gp);
    if (gp.get_response_status() != tlm::TLM_OK_RESPONSE)
      throw runtime::RuntimeError("control bus: worker " + std::to_string(w) + " refused " +
                                  gp.get_response_string());
    ctx.charge_cycles(cycles_of(bus_->address_phase() + rest) - address_cycles_);
    return value;
  }
  ctrlbus::control_bus* bus_;
  int workers_;
  std::uint64_t cycle_ps_, address_cycles_;
  tlm::tlm_generic_payload gp_;
};

link::link_params link_params_of(const Config& c) {
  link::link_params p;
  p.proto = c.link.protocol == LinkProtocol::ds ? link::protocol::ds : link::protocol::os;
  p.level = c.link.fidelity == Fidelity::bit ? link::fidelity::bit
            : c.link.fidelity == Fidelity::character ? link::fidelity::character
                                                     : link::fidelity::message;
  p.rate_bps = static_cast<std::uint64_t>(std::llround(c.link.rate));
  p.os_ack_delay_bits = c.link.os_ack_delay_bits;
  p.os_gap_bits = c.link.os_gap_bits;
  p.cable_delay_ps = static_cast<std::uint64_t>(std::llround(c.link.cable_delay_seconds * 1e12));
  p.ds_rx_buffer_fcts = static_cast<unsigned>(c.link.ds_rx_buffer_fcts);
  p.hop_delay_bits = c.crossbar.hop_delay_bits;
  return p;
}

t800::Params t800_params_of(const Config& c) {
  t800::Params p;
  p.clock_mhz = static_cast<std::uint32_t>(std::llround(c.t800.clock_hz / 1e6));
  p.cycle_ps = static_cast<std::uint64_t>(std::llround(1e12 / c.t800.clock_hz));
  p.quantum_ps = static_cast<std::uint64_t>(std::llround(c.quantum * 1e12));
  if (p.quantum_ps == 0) p.quantum_ps = 1;
  p.wait_states = static_cast<std::uint32_t>(c.t800.wait_states);
  p.on_chip_bytes = c.t800.onchip_bytes;
  p.reserved_on_chip_bytes = c.t800.reserved_onchip_bytes;
  p.rewind_preemption = c.t800.rewind_preemption;
  p.sync_on_communication = c.t800.sync_on_communication;
  p.external_bytes = c.t800.external_memory_bytes;
  p.single_length = c.t800.cycles_single;
  p.double_length = c.t800.cycles_double;
  p.fpu_overlap = c.t800.fpu_overlap;
  p.switch_cycles = c.t800.switch_cycles;
  p.preempt_cycles = c.t800.preempt_cycles;
  p.resume_cycles = c.t800.resume_cycles;
  p.chan_cycles = c.t800.chan_cycles;
  p.copy_word_cycles = c.t800.copy_word_cycles;
  p.link_cycles = c.t800.link_cycles;
  p.alt_cycles = c.t800.alt_cycles;
  p.alt_guard_cycles = c.t800.alt_guard_cycles;
  p.timer_cycles = c.t800.timer_cycles;
  p.timer_wait_cycles = c.t800.timer_wait_cycles;
  return p;
}

}  // namespace

Elaborated elaborate(const Config& config, const render::FilmLayout& layout) {
  Elaborated b;
  fw::Deployment& d = b.deployment;
  fw::MachineParams& mp = b.params;
  const fw::Strategy strategy = config.strategy == Strategy::farm ? fw::Strategy::farm : fw::Strategy::distributed;
  const int rows = config.grid.rows, cols = config.grid.cols, nodes = rows * cols;
  const t800::Params tp = t800_params_of(config);
  const link::link_params lp = link_params_of(config);
  // Which switches the workers have links to: the same rule for the wiring below, the
  // switches built and the firmware loaded (fw::deploy reads mp.attach).
  const fw::Attachments attach = attachments(config);
  const auto ports = fw::node_ports(rows, cols, config.routers_per_worker, attach);
  b.node.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    for (std::size_t t = 0; t < ports.size(); ++t) {
      const std::string nm = "n" + std::to_string(n / cols) + "_" + std::to_string(n % cols) +
                             (t == 0 ? "_w" : ports[t].role == fw::Role::column_router ? "_ry" : "_rx");
      b.node[static_cast<std::size_t>(n)].push_back(new t800::T800(nm.c_str(), tp));
    }
  const bool torus = config.topology == Topology::torus;
  for (const fw::GridLink& g : fw::grid_links(rows, cols, torus, config.routers_per_worker, attach)) {
    const std::string nm = "link_" + std::to_string(g.node_a) + "_" + std::to_string(g.t_a) + "_" +
                           std::to_string(g.link_a) + "_" + std::to_string(g.node_b) + "_" +
                           std::to_string(g.t_b) + "_" + std::to_string(g.link_b);
    link::link_params this_link = lp;
    // A --trace pattern that names this link's wires builds it at bit fidelity, the only
    // one with wires; the others keep the machine's (link::trace_names_wires).
    if (lp.level != link::fidelity::bit && link::trace_names_wires(nm, lp.proto)) this_link.level = link::fidelity::bit;
    b.links.push_back(link::make_link(nm, this_link));
    b.link_names.push_back(nm);
    b.link_ends.push_back(g);
    b.node[static_cast<std::size_t>(g.node_a)][static_cast<std::size_t>(g.t_a)]->bind_link(g.link_a, b.links.back()->end(0));
    b.node[static_cast<std::size_t>(g.node_b)][static_cast<std::size_t>(g.t_b)]->bind_link(g.link_b, b.links.back()->end(1));
  }
  b.master = new t800::T800("master", tp);
  // The control bus with its master-side initiator and a target on every worker.  The
  // master firmware's accesses are timed by the bus (HwBus; docs/machine.md "Control
  // bus"), a 32-bit bus with one word per ctrlbus.word_seconds after the grant's
  // ctrlbus.arbitration_seconds: an access costs both.
  ctrlbus::bus_params cbp;
  cbp.cycle = sc_core::sc_time(config.ctrlbus.word_seconds, sc_core::SC_SEC);
  cbp.width_bits = 32;
  cbp.overhead_cycles = 0;
  cbp.arbitration = sc_core::sc_time(config.ctrlbus.arbitration_seconds, sc_core::SC_SEC);
  auto* cbus = new ctrlbus::control_bus("ctrlbus", cbp);
  b.ctrlbus = cbus;
  auto* cmaster = new ctrlbus::bus_master("ctrlbus_master");
  cmaster->out.bind(cbus->in);
  std::vector<ctrlbus::worker_target*> targets;
  for (int w = 0; w < nodes; ++w) {
    targets.push_back(new ctrlbus::worker_target(("ctl" + std::to_string(w)).c_str(), static_cast<std::uint32_t>(w)));
    cbus->out.bind(targets.back()->in);
  }
  auto* bus = new HwBus(cbus, nodes, t800::cycle_ps(tp));

  if (attach.display_switch) {
    display::display_switch_params dp;
    dp.display_links = config.display.links;
    dp.xbar.ports = std::min(config.display.switch_ports, xbar::max_ports);  // validated: workers + links <= 255
    dp.link = lp;
    dp.xbar.hop_delay_bits = config.crossbar.hop_delay_bits;
    // The switch's configuration link is an OS-link (C004: 10 or 20 Mbit/s).
    if (lp.proto == link::protocol::os) dp.xbar.config_link = lp;
    b.dswitch = new display::display_switch("display_switch", nodes, dp);
    b.display = new t800::T800("display", tp);
    for (int k = 0; k < config.display.links; ++k) b.display->bind_link(k, b.dswitch->display_end(k));
    b.display->bind_link(2, b.dswitch->crossbar().config_end());
    const int dl = fw::link_of(ports[0], fw::Port::display_switch);
    b.worker_display_link = dl;
    for (int w = 0; w < nodes; ++w) b.node[static_cast<std::size_t>(w)][0]->bind_link(dl, b.dswitch->worker_end(w));
    d.display = &b.display->processor();
    d.display_config_link = 2;
    for (int k = 0; k < config.display.links; ++k) {  // display link k is on switch port k
      d.display_data_links.push_back(k);
      d.display_ports.push_back(k);
    }
    for (int w = 0; w < nodes; ++w) d.worker_display_port.push_back(display::display_switch::worker_port(config.display.links, w));
    // The display's frame store: hw/display's frame buffer behind a TLM write port.
    b.fb = new display::frame_buffer("display_frame", layout.width, layout.height);
    auto* port = new frame_store_port("display_frame_port");
    port->out.bind(b.fb->in);
    d.frame_store = port;
  }
  // The LBU crossbar: worker w's LBU link (wiring.h) on port w, the master's link 0 on
  // the configuration input; the master joins pairs of workers through it.
  if (attach.lbu_switch) {
    xbar::crossbar_params xp;
    xp.ports = std::min(config.crossbar.ports, xbar::max_ports);  // validated: workers <= 255
    xp.hop_delay_bits = config.crossbar.hop_delay_bits;
    xp.settle = sc_core::sc_time(config.crossbar.config_seconds, sc_core::SC_SEC);
    if (lp.proto == link::protocol::os) xp.config_link = lp;  // C004: an OS-link
    b.lbu_xbar = new xbar::crossbar("lbu_xbar", xp);
    xbar::fabric_params fp;
    fp.link = lp;
    fp.pool = {static_cast<unsigned>(nodes / 2)};  // disjoint pairs: at most nodes / 2 paths
    b.lbu_fabric = new xbar::fabric("lbu_fabric", {b.lbu_xbar}, fp);
    const int ll = fw::link_of(ports[0], fw::Port::lbu_switch);
    b.worker_lbu_link = ll;
    for (int w = 0; w < nodes; ++w) {
      b.node[static_cast<std::size_t>(w)][0]->bind_link(
          ll, b.lbu_fabric->attach(*b.lbu_xbar, w, "w" + std::to_string(w) + ".lbu"));
      d.worker_lbu_port.push_back(w);
    }
    b.master->bind_link(0, b.lbu_xbar->config_end());
    d.lbu_config_link = 0;
  }
  d.node.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    for (auto* t : b.node[static_cast<std::size_t>(n)]) d.node[static_cast<std::size_t>(n)].push_back(&t->processor());
  d.master = &b.master->processor();
  d.bus = bus;
  for (auto* t : targets) d.registers.push_back(new HwRegisters(t));
  mp.rows = rows;
  mp.cols = cols;
  mp.torus = torus;
  mp.routers = config.routers_per_worker;
  mp.attach = attach;
  mp.buffers_per_class = config.router.buffers_per_class;
  mp.eye_threshold = config.worker.eye_threshold;
  mp.worker_poll_seconds = config.worker.poll_seconds;
  mp.master_poll_seconds = strategy == fw::Strategy::farm ? config.worker.poll_seconds * 4 : config.lbu.poll_seconds;
  mp.chunk_slots = static_cast<std::uint32_t>(config.farm.chunk_pixels);
  mp.display_poll_seconds = config.display.poll_seconds;
  mp.display_reply = config.display.reply;
  mp.display_max_per_poll = static_cast<std::uint32_t>(config.display.max_per_poll);
  mp.lbu_disparity = config.lbu.disparity;
  mp.lbu_min_load = static_cast<std::uint32_t>(config.lbu.min_load);
  mp.lbu_max_transfer_rays = static_cast<std::uint32_t>(config.lbu.max_transfer_rays);
  mp.lbu_cache_bytes = config.lbu.cache_bytes;
  mp.lbu_settle_seconds = config.crossbar.config_seconds;
  mp.lbu_pairing = config.lbu.pairing;
  mp.switched_request = config.switched.request;
  mp.switched_both_ways = config.switched.both_ways;
  return b;
}

}  // namespace transray::hw::platform
