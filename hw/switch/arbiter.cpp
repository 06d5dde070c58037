#include "switch/arbiter.h"

#include <algorithm>
#include <stdexcept>

namespace transray::hw::xbar {

arbitration parse_arbitration(const std::string& s) {
  if (s == "fifo") return arbitration::fifo;
  if (s == "fixed_priority") return arbitration::fixed_priority;
  throw std::invalid_argument("arbitration: expected 'fifo' or 'fixed_priority', got '" + s + "'");
}

const char* to_string(arbitration a) {
  return a == arbitration::fifo ? "fifo" : "fixed_priority";
}

arbiter::arbiter(sc_core::sc_module_name name, arbitration policy, int requesters)
    : sc_core::sc_module(name), policy_(policy), requesters_(requesters) {
  if (requesters < 1)
    throw std::invalid_argument(std::string(this->name()) + ": requesters must be >= 1");
  SC_HAS_PROCESS(arbiter);
  SC_METHOD(decide);
  sensitive << decide_ev_;
  dont_initialize();
}

void arbiter::acquire(int requester) {
  if (requester < 0 || requester >= requesters_)
    throw std::out_of_range(std::string(name()) + ": requester " + std::to_string(requester) +
                            " outside 0.." + std::to_string(requesters_ - 1));
  const std::uint64_t me = ++seq_;
  pending_.push_back({requester, sc_core::sc_time_stamp(), me});
  ++stats_.requests;
  if (owner_ < 0 && !decision_pending_) {
    decision_pending_ = true;
    decide_ev_.notify(sc_core::SC_ZERO_TIME);
  }
  while (granted_seq_ != me) sc_core::wait(grant_ev_);
}

void arbiter::release() {
  if (owner_ >= 0) stats_.busy += sc_core::sc_time_stamp() - held_since_;
  owner_ = -1;
  if (!pending_.empty() && !decision_pending_) {
    decision_pending_ = true;
    decide_ev_.notify(sc_core::SC_ZERO_TIME);
  }
}

void arbiter::decide() {
  decision_pending_ = false;
  if (owner_ >= 0 || pending_.empty()) return;
  stats_.max_pending = std::max(stats_.max_pending, pending_.size());
  auto better = [this](const request& a, const request& b) {
    if (policy_ == arbitration::fixed_priority) {
      if (a.requester != b.requester) return a.requester < b.requester;
      return a.seq < b.seq;  // the same requester's own requests stay in order
    }
    if (a.when != b.when) return a.when < b.when;
    if (a.requester != b.requester) return a.requester < b.requester;
    return a.seq < b.seq;
  };
  auto it = std::min_element(pending_.begin(), pending_.end(), better);
  const request r = *it;
  pending_.erase(it);
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  const sc_core::sc_time waited = now - r.when;
  if (waited > sc_core::SC_ZERO_TIME) ++stats_.queued;
  stats_.total_wait += waited;
  stats_.max_wait = std::max(stats_.max_wait, waited);
  owner_ = r.requester;
  held_since_ = now;
  granted_seq_ = r.seq;
  grant_ev_.notify();  // immediate: the winner resumes in this evaluation phase
}

}  // namespace transray::hw::xbar
