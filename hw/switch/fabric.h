#pragma once
// The data path through one or more crossbars.  Devices attach link ends to crossbar
// ports; crossbars may be cascaded by trunks.  Whenever a switch setting changes, the
// fabric walks every attached port's path (its input -> the one output it drives ->
// the device or trunk there -> ...) and, where two devices reach each other both ways
// through h switches, joins them with a real hw/link link built with hops = h and the
// crossbars' hop_delay_bits.  The link then carries the transfer with its own exact
// arithmetic (message), characters (character) or wires (bit): the switch adds its
// per-hop delay to every packet, ack and FCT, and nothing is store-and-forwarded, so all
// three fidelities stay exact through switches.
//
// Links cannot be created once simulation has started, so the fabric builds a pool of
// links per hop count during elaboration (fabric_params::pool) and hands one out per
// established path; a torn-down path returns its link once no transfer is using it.
//
// What a device sees (attach() returns a link_end_if):
//  * send/receive on a port with no established path wait until one exists (a real link
//    would lose the byte and hang waiting for its ack; the model waits, and counts it);
//  * a device waiting in receive() follows its path: a per-link-end pump thread posts the
//    first byte of its receive on whichever link its path uses now, then the rest in one
//    call once that byte is in (the timing is the link's own: the second post happens
//    when the first byte arrives, before the next start bit);
//  * a receive cannot be withdrawn from a link, so after a path change the link end left
//    behind stays ready for one byte; if its next owner had not asked for input, that
//    byte is acked early and buffered for it (stats().early_bytes; it does not happen when
//    the device at the far end is already waiting for input, e.g. polled workers);
//  * a send that has started finishes on the link it started on, even if the path is
//    switched away meanwhile (a real sender would hang; so may this one); likewise a
//    receive whose first byte has arrived is completed from that link, and its bytes go
//    to whoever owns that link end then (switching a path in mid-message is undefined);
//  * bytes left unread on a path when it is torn down stay in that pool link and are
//    seen by the next pair that gets it (counted in stats().stale_reuse).
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"
#include "switch/crossbar.h"

namespace transray::hw::xbar {

struct fabric_params {
  // Protocol, rate, fidelity and protocol timing of the routed links; `hops` and
  // `hop_delay_bits` are overwritten per pool from the path length and the crossbars.
  link::link_params link;
  // pool[h-1] = links built for paths through h switches.  Empty: ports/2 one-hop links
  // per crossbar (every port paired at once), nothing for longer paths.
  std::vector<unsigned> pool;
};

struct fabric_stats {
  std::uint64_t paths_established = 0;
  std::uint64_t paths_removed = 0;
  std::uint64_t waits_for_path = 0;   // send/receive calls that found no path and waited
  std::uint64_t asymmetric_paths = 0; // a<->b reachable both ways but via unequal hop counts
  std::uint64_t stale_reuse = 0;      // pool link reassigned with unread bytes in it
  std::uint64_t early_bytes = 0;      // bytes taken by a receive posted before a path change
  std::vector<unsigned> pool_in_use_max;  // per hop count
};

class fabric : public sc_core::sc_module {
 public:
  // All crossbars of the fabric; they must share hop_delay_bits.
  fabric(sc_core::sc_module_name name, std::vector<crossbar*> switches, fabric_params params = {});
  ~fabric() override;

  // Elaboration only.  The device's link end at port `port` of `x`.  Throws
  // std::invalid_argument if the port is out of range or already used.
  link::link_end_if& attach(crossbar& x, int port, const std::string& device = "");
  // Elaboration only.  A cable between port px of x and port py of y (both directions).
  void trunk(crossbar& x, int px, crossbar& y, int py);

  // The attachment index of (x, port), -1 if none.
  int attachment(const crossbar& x, int port) const;
  // Peer attachment reached by an established path, -1 if none; hops via `hops`.
  int peer(int attachment, unsigned* hops = nullptr) const;
  // The link carrying attachment's current path (nullptr if none), e.g. for its stats.
  const link::link_if* path_link(int attachment) const;
  const std::string& device(int attachment) const;
  const fabric_stats& stats() const { return stats_; }

 private:
  struct port_end;
  struct send_job {
    const std::uint8_t* data;
    std::size_t n;
    bool done;
    sc_core::sc_event done_ev;
  };
  struct pool_link {
    std::unique_ptr<link::link_if> l;
    unsigned hops = 0;
    bool assigned = false;
    int users = 0;                 // sends in progress through it
    int owner[2] = {-1, -1};       // attachment holding each end
    sc_core::sc_event pump_wake[2];
    std::vector<std::uint8_t> stash[2];  // bytes received while the end had no owner
    std::deque<send_job*> sends[2];      // queued device sends, per end
    sc_core::sc_event send_wake[2];
  };
  struct node {
    int attach = -1;                   // attachment index at this (switch, port)
    int trunk_switch = -1, trunk_port = -1;
  };

  int switch_index(const crossbar& x) const;
  void reroute();
  // Follow the path leaving attachment a; returns the attachment reached (-1) and hops.
  int walk(int a, unsigned& hops) const;
  void unmap(int a);
  void map_pair(int a, int b, unsigned hops);
  void relay(int a);  // spawned method: forwards the mapped end's data_arrived_event
  void pump(int link_index, unsigned end);    // spawned thread: receives for the end's owner
  void sender(int link_index, unsigned end);  // spawned thread: sends for the end's users
  void deliver(pool_link& pl, unsigned end, const std::uint8_t* b, std::size_t n);

  std::vector<crossbar*> switches_;
  fabric_params params_;
  std::vector<std::vector<node>> nodes_;  // [switch][port]
  std::vector<std::vector<int>> out_of_;  // [switch][input]: output it drives, -1/-2 (walk)
  std::vector<std::unique_ptr<port_end>> ends_;
  std::deque<pool_link> links_;  // deque: pool_link holds events (not movable)
  fabric_stats stats_;
};

}  // namespace transray::hw::xbar
