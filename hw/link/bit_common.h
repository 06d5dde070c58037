#pragma once
// Pieces shared by the two bit-fidelity links: the end ports (call serialisation) and
// the waiting of send()/receive() calls.
#include <cstdint>
#include <unordered_map>

#include <systemc>

#include "link/engine_common.h"
#include "link/link_if.h"

namespace transray::hw::link {

// Callers of one call on one end are served in call order.
struct call_queue {
  std::uint64_t next = 0, serving = 0;
  sc_core::sc_event turn;
};
struct call_ticket {
  explicit call_ticket(call_queue& q) : q_(q) {
    const auto mine = q_.next++;
    while (q_.serving != mine) sc_core::wait(q_.turn);
  }
  ~call_ticket() {
    ++q_.serving;
    q_.turn.notify(sc_core::SC_ZERO_TIME);
  }
  call_queue& q_;
};

// A blocked send()/receive(): done is set (and ev notified immediately, so the caller
// runs in the same delta) by the process that completes it.
struct bit_waiter {
  sc_core::sc_event ev;
  bool done = false;
};

// Same-instant inputs (calls made by threads woken at this instant) reach the wire
// decision if it is taken this many delta cycles after the decision instant; see
// docs/links.md, "ties".
constexpr int decision_deltas = 2;

// A link end of a bit-fidelity link L (L provides do_send, do_receive, available_at,
// arrived_event_at).
template <class L>
class bit_end_port : public link_end_if {
 public:
  bit_end_port(L& l, unsigned e) : l_(l), e_(e) {}
  void send(const std::uint8_t* data, std::size_t n) override {
    call_ticket t(send_q_);
    l_.do_send(e_, data, n);
  }
  void receive(std::uint8_t* data, std::size_t n) override {
    call_ticket t(recv_q_);
    l_.do_receive(e_, data, n);
  }
  std::size_t available() const override { return l_.available_at(e_); }
  const sc_core::sc_event& data_arrived_event() const override { return l_.arrived_event_at(e_); }

 private:
  L& l_;
  unsigned e_;
  call_queue send_q_, recv_q_;
};

}  // namespace transray::hw::link
