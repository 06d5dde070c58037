// sc_spawn (the per-port relay methods) needs the dynamic-process API.
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include "switch/fabric.h"

#include <algorithm>
#include <deque>
#include <stdexcept>
#include <tuple>

namespace transray::hw::xbar {

static const char* const msg_type = "transray/switch/fabric";

// What a device holds.  Sends go straight to the current path's link end.  Receives are
// served by the pump of whichever link end the port's path currently uses (see pump()),
// so a device waiting for input follows its path across reconfigurations.
struct fabric::port_end : link::link_end_if {
  fabric* f = nullptr;
  int index = -1;
  int sw = -1, port = -1;
  std::string device;
  int link = -1;          // pool link index, -1 while no path
  unsigned end_no = 0;
  int peer = -1;
  unsigned hops = 0;
  std::deque<std::uint8_t> buf;  // bytes a pump delivered, not yet taken
  std::size_t demand = 0;        // bytes the waiting receive() still needs beyond buf
  sc_core::sc_event remapped;
  sc_core::sc_event arrived;     // data_arrived_event()
  sc_core::sc_event got;         // a pump delivered a byte

  link::link_end_if* mapped() const { return link < 0 ? nullptr : &f->links_[link].l->end(end_no); }

  void send(const std::uint8_t* data, std::size_t n) override {
    if (link < 0) {
      ++f->stats_.waits_for_path;
      while (link < 0) sc_core::wait(remapped);
    }
    pool_link& pl = f->links_[link];
    send_job job{data, n, false, {}};
    ++pl.users;
    pl.sends[end_no].push_back(&job);
    pl.send_wake[end_no].notify();
    while (!job.done) sc_core::wait(job.done_ev);
    --pl.users;
  }
  void receive(std::uint8_t* data, std::size_t n) override {
    if (link < 0 && buf.size() < n) ++f->stats_.waits_for_path;
    std::size_t k = 0;
    while (k < n) {
      if (!buf.empty()) {
        data[k++] = buf.front();
        buf.pop_front();
        continue;
      }
      demand = n - k;
      if (link >= 0) f->links_[link].pump_wake[end_no].notify();
      sc_core::wait(got);
    }
    demand = 0;
  }
  std::size_t available() const override {
    const link::link_end_if* e = mapped();
    return buf.size() + (e ? e->available() : 0);
  }
  const sc_core::sc_event& data_arrived_event() const override { return arrived; }
};

fabric::fabric(sc_core::sc_module_name name, std::vector<crossbar*> switches,
               fabric_params params)
    : sc_core::sc_module(name), switches_(std::move(switches)), params_(std::move(params)) {
  const std::string me = this->name();
  if (switches_.empty()) throw std::invalid_argument(me + ": no crossbars");
  for (crossbar* x : switches_) {
    if (!x) throw std::invalid_argument(me + ": null crossbar");
    if (x->params().hop_delay_bits != switches_[0]->params().hop_delay_bits)
      throw std::invalid_argument(me + ": crossbars " + switches_[0]->name() + " and " +
                                  x->name() + " differ in hop_delay_bits; a routed link has "
                                  "one hop delay");
    nodes_.emplace_back(x->ports());
    x->on_change([this] { reroute(); });
  }
  if (params_.pool.empty()) {
    unsigned n = 0;
    for (crossbar* x : switches_) n += static_cast<unsigned>(x->ports()) / 2;
    params_.pool = {n};
  }
  for (std::size_t h = 0; h < params_.pool.size(); ++h) {
    link::link_params lp = params_.link;
    lp.hops = static_cast<unsigned>(h + 1);
    lp.hop_delay_bits = switches_[0]->params().hop_delay_bits;
    for (unsigned i = 0; i < params_.pool[h]; ++i) {
      pool_link& pl = links_.emplace_back();
      pl.hops = lp.hops;
      const std::string nm = "hop" + std::to_string(h + 1) + "_link" + std::to_string(i);
      // A --trace pattern naming this pool link's wires builds it at bit fidelity (the
      // platform's rule for its grid links, link::trace_names_wires).
      link::link_params this_link = lp;
      if (lp.level != link::fidelity::bit && lp.trace &&
          link::trace_names_wires(std::string(this->name()) + "." + nm, lp.proto))
        this_link.level = link::fidelity::bit;
      pl.l = link::make_link(nm, this_link);
    }
  }
  for (std::size_t i = 0; i < links_.size(); ++i)
    for (unsigned e = 0; e < 2; ++e) {
      const std::string tag = std::to_string(i) + "_" + std::to_string(e);
      sc_core::sc_spawn([this, i, e] { pump(static_cast<int>(i), e); },
                        sc_core::sc_gen_unique_name(("pump" + tag).c_str()));
      sc_core::sc_spawn([this, i, e] { sender(static_cast<int>(i), e); },
                        sc_core::sc_gen_unique_name(("sender" + tag).c_str()));
    }
  stats_.pool_in_use_max.assign(params_.pool.size(), 0);
}

fabric::~fabric() = default;

int fabric::switch_index(const crossbar& x) const {
  for (std::size_t i = 0; i < switches_.size(); ++i)
    if (switches_[i] == &x) return static_cast<int>(i);
  throw std::invalid_argument(std::string(name()) + ": crossbar " + x.name() +
                              " is not part of this fabric");
}

link::link_end_if& fabric::attach(crossbar& x, int port, const std::string& device) {
  if (sc_core::sc_is_running())
    throw std::logic_error(std::string(name()) + ": attach() after elaboration");
  const int s = switch_index(x);
  if (port < 0 || port >= x.ports())
    throw std::invalid_argument(std::string(name()) + ": attach " + device + " to " + x.name() +
                                " port " + std::to_string(port) + ": out of range 0.." +
                                std::to_string(x.ports() - 1));
  node& n = nodes_[s][port];
  if (n.attach >= 0 || n.trunk_switch >= 0)
    throw std::invalid_argument(std::string(name()) + ": " + x.name() + " port " +
                                std::to_string(port) + " is already in use");
  auto e = std::make_unique<port_end>();
  e->f = this;
  e->index = static_cast<int>(ends_.size());
  e->sw = s;
  e->port = port;
  e->device = device.empty() ? std::string(x.name()) + ".port" + std::to_string(port) : device;
  n.attach = e->index;
  ends_.push_back(std::move(e));
  const int a = ends_.back()->index;
  sc_core::sc_spawn_options o;
  o.spawn_method();
  sc_core::sc_spawn([this, a] { relay(a); },
                    sc_core::sc_gen_unique_name(("relay" + std::to_string(a)).c_str()), &o);
  reroute();  // a preset may already join it to a peer
  return *ends_.back();
}

void fabric::trunk(crossbar& x, int px, crossbar& y, int py) {
  if (sc_core::sc_is_running())
    throw std::logic_error(std::string(name()) + ": trunk() after elaboration");
  const int sx = switch_index(x), sy = switch_index(y);
  for (auto [s, p, c] : {std::tuple{sx, px, &x}, std::tuple{sy, py, &y}}) {
    if (p < 0 || p >= c->ports())
      throw std::invalid_argument(std::string(name()) + ": trunk " + c->name() + " port " +
                                  std::to_string(p) + ": out of range 0.." +
                                  std::to_string(c->ports() - 1));
    const node& n = nodes_[s][p];
    if (n.attach >= 0 || n.trunk_switch >= 0)
      throw std::invalid_argument(std::string(name()) + ": trunk " + c->name() + " port " +
                                  std::to_string(p) + " is already in use");
  }
  if (sx == sy && px == py)
    throw std::invalid_argument(std::string(name()) + ": trunk from a port to itself");
  nodes_[sx][px].trunk_switch = sy;
  nodes_[sx][px].trunk_port = py;
  nodes_[sy][py].trunk_switch = sx;
  nodes_[sy][py].trunk_port = px;
  reroute();
}

int fabric::attachment(const crossbar& x, int port) const {
  const int s = switch_index(x);
  if (port < 0 || port >= x.ports()) return -1;
  return nodes_[s][port].attach;
}

int fabric::peer(int a, unsigned* hops) const {
  const port_end& e = *ends_.at(a);
  if (hops) *hops = e.link >= 0 ? e.hops : 0;
  return e.link >= 0 ? e.peer : -1;
}

const link::link_if* fabric::path_link(int a) const {
  const port_end& e = *ends_.at(a);
  return e.link >= 0 ? links_[e.link].l.get() : nullptr;
}

const std::string& fabric::device(int a) const { return ends_.at(a)->device; }

// Follow the path leaving attachment a through the switches' current settings.  out_of_
// (built by reroute) gives, per switch and input, the one output it drives (-1: none,
// -2: a fan-out, which is not a point-to-point path), so a walk costs one look-up per hop
// rather than a scan of every output.
int fabric::walk(int a, unsigned& hops) const {
  int s = ends_[a]->sw, in = ends_[a]->port;
  hops = 0;
  std::size_t limit = 0;
  for (const auto& v : nodes_) limit += v.size();
  while (hops <= limit) {
    const int out = out_of_[s][in];
    if (out < 0) return -1;  // nothing, or a fan-out
    ++hops;
    const node& n = nodes_[s][out];
    if (n.attach >= 0) return n.attach;
    if (n.trunk_switch < 0) return -1;  // output leads nowhere
    s = n.trunk_switch;
    in = n.trunk_port;
  }
  return -1;  // a loop
}

void fabric::unmap(int a) {
  port_end& e = *ends_[a];
  if (e.link < 0) return;
  links_[e.link].assigned = false;
  links_[e.link].owner[e.end_no] = -1;
  e.link = -1;
  e.peer = -1;
  if (sc_core::sc_is_running()) e.remapped.notify(sc_core::SC_ZERO_TIME);
}

void fabric::map_pair(int a, int b, unsigned hops) {
  int pick = -1;
  unsigned pooled = 0, in_use = 0;
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const pool_link& p = links_[i];
    if (p.hops != hops) continue;
    ++pooled;
    if (p.assigned || p.users > 0) {
      ++in_use;
      continue;
    }
    if (pick < 0) pick = static_cast<int>(i);
  }
  if (pick < 0) {
    SC_REPORT_ERROR(msg_type, (std::string(name()) + ": no free " + std::to_string(hops) +
                               "-hop link for the path " + ends_[a]->device + " <-> " +
                               ends_[b]->device + " (" + std::to_string(pooled) +
                               " pooled, all in use; raise fabric_params.pool[" +
                               std::to_string(hops - 1) + "])")
                                  .c_str());
    return;
  }
  pool_link& p = links_[pick];
  if (p.l->end(0).available() + p.l->end(1).available() > 0) ++stats_.stale_reuse;
  p.assigned = true;
  p.owner[0] = a;
  p.owner[1] = b;
  stats_.pool_in_use_max[hops - 1] = std::max(stats_.pool_in_use_max[hops - 1], in_use + 1);
  port_end& ea = *ends_[a];
  port_end& eb = *ends_[b];
  ea.link = eb.link = pick;
  ea.end_no = 0;
  eb.end_no = 1;
  ea.peer = b;
  eb.peer = a;
  ea.hops = eb.hops = hops;
  for (unsigned k = 0; k < 2; ++k) {  // bytes a pump took while the end had no owner
    port_end& pe = k == 0 ? ea : eb;
    pe.buf.insert(pe.buf.end(), p.stash[k].begin(), p.stash[k].end());
    p.stash[k].clear();
  }
  ++stats_.paths_established;
  if (sc_core::sc_is_running()) {
    ea.remapped.notify(sc_core::SC_ZERO_TIME);
    eb.remapped.notify(sc_core::SC_ZERO_TIME);
    p.pump_wake[0].notify(sc_core::SC_ZERO_TIME);
    p.pump_wake[1].notify(sc_core::SC_ZERO_TIME);
  }
}

// One per pool link end: performs the sends of whichever devices use the end, in call
// order, so each link end has a single calling thread (the link drives its busy
// signals from the caller).  Hand-over and completion are immediate notifications: the
// device's send starts and returns at the same simulated time as a direct call would.
void fabric::sender(int li, unsigned e) {
  pool_link& pl = links_[li];
  for (;;) {
    while (pl.sends[e].empty()) sc_core::wait(pl.send_wake[e]);
    send_job* j = pl.sends[e].front();
    pl.l->end(e).send(j->data, j->n);
    pl.sends[e].pop_front();
    j->done = true;
    j->done_ev.notify();
  }
}

// One per pool link end: while the port that owns the end has a receive waiting, post
// receives on the link and hand the bytes to whoever owns the end when they arrive.
// The first byte of a device's receive is posted alone: a waiting device may have its
// path switched away before anything comes, and a receive cannot be withdrawn from a
// link, so only one byte may be left posted on the old end (delivered to its next owner,
// counted as early_bytes if that one had not asked).  Once the first byte is in, the
// message is under way and the rest of the receive is posted in one call (one kernel
// event at message level).  The timing is the link's own either way: the second post
// happens when the first byte arrives, before the next byte's start bit.
void fabric::pump(int li, unsigned e) {
  pool_link& pl = links_[li];
  std::vector<std::uint8_t> bytes;
  for (;;) {
    while (pl.owner[e] < 0 || ends_[pl.owner[e]]->demand == 0) sc_core::wait(pl.pump_wake[e]);
    std::size_t n = 1;
    for (int part = 0; part < 2 && n > 0; ++part) {
      bytes.resize(n);
      pl.l->end(e).receive(bytes.data(), n);
      deliver(pl, e, bytes.data(), n);
      const int o = pl.owner[e];
      n = (part == 0 && o >= 0) ? ends_[o]->demand : 0;
    }
  }
}

void fabric::deliver(pool_link& pl, unsigned e, const std::uint8_t* b, std::size_t n) {
  const int o = pl.owner[e];
  if (o < 0) {
    pl.stash[e].insert(pl.stash[e].end(), b, b + n);
    stats_.early_bytes += n;
    return;
  }
  port_end& pe = *ends_[o];
  pe.buf.insert(pe.buf.end(), b, b + n);
  const std::size_t wanted = std::min(n, pe.demand);
  pe.demand -= wanted;
  if (wanted > 0) pe.got.notify();
  if (wanted < n) {
    stats_.early_bytes += n - wanted;
    pe.arrived.notify(sc_core::SC_ZERO_TIME);
  }
}

void fabric::reroute() {
  out_of_.resize(switches_.size());
  for (std::size_t s = 0; s < switches_.size(); ++s) {
    const crossbar& x = *switches_[s];
    out_of_[s].assign(static_cast<std::size_t>(x.ports()), -1);
    for (int o = 0; o < x.ports(); ++o) {
      const int in = x.driver_of(o);
      if (in < 0) continue;
      int& slot = out_of_[s][static_cast<std::size_t>(in)];
      slot = slot == -1 ? o : -2;
    }
  }
  const int n = static_cast<int>(ends_.size());
  std::vector<int> to(n, -1);
  std::vector<unsigned> hops(n, 0);
  for (int a = 0; a < n; ++a) to[a] = walk(a, hops[a]);
  const auto joined = [&](int a, int b) {
    return b >= 0 && b != a && to[b] == a && hops[a] == hops[b];
  };
  for (int a = 0; a < n; ++a) {
    port_end& e = *ends_[a];
    if (e.link < 0) continue;
    if (to[a] == e.peer && joined(a, e.peer) && hops[a] == e.hops) continue;
    const int b = e.peer;
    unmap(a);
    unmap(b);
    ++stats_.paths_removed;
  }
  for (int a = 0; a < n; ++a) {
    const int b = to[a];
    if (ends_[a]->link >= 0 || b < a) continue;  // each pair once, from its lower end
    if (b >= 0 && b != a && to[b] == a && hops[a] != hops[b]) {
      ++stats_.asymmetric_paths;
      SC_REPORT_WARNING(msg_type, (std::string(name()) + ": " + ends_[a]->device + " <-> " +
                                   ends_[b]->device + " routed through unequal hop counts; "
                                   "not joined").c_str());
      continue;
    }
    if (joined(a, b) && ends_[b]->link < 0) map_pair(a, b, hops[a]);
  }
}

// A device waiting in an ALT sees data that arrives on whichever link its path uses.
void fabric::relay(int a) {
  port_end& e = *ends_[a];
  link::link_end_if* m = e.mapped();
  if (m && m->available() > 0) e.arrived.notify(sc_core::SC_ZERO_TIME);
  if (m)
    sc_core::next_trigger(m->data_arrived_event() | e.remapped);
  else
    sc_core::next_trigger(e.remapped);
}

}  // namespace transray::hw::xbar
