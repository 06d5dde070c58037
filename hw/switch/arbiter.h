#pragma once
// Arbitration of a shared resource (the crossbar's configuration link, the control bus)
// among numbered requesters.  The seed: "each reconfiguration step involves an
// arbitration between the different requests" and it becomes the bottleneck when
// reconfiguring per ray, so every request's queueing delay is counted.
//
// Determinism: a grant is decided one delta cycle after the resource becomes free (or
// after the first request reaches an idle arbiter), so every request issued at the same
// simulated time in the same delta is seen together and ordered by the policy, never by
// SystemC's process order.
#include <cstdint>
#include <string>
#include <vector>

#include <systemc>

namespace transray::hw::xbar {

enum class arbitration {
  fifo,            // earliest request first; simultaneous requests by ascending requester id
  fixed_priority,  // lowest requester id first, whatever the arrival order
};

// "fifo" / "fixed_priority"; throws std::invalid_argument naming the accepted values.
arbitration parse_arbitration(const std::string& s);
const char* to_string(arbitration a);

struct arbiter_stats {
  std::uint64_t requests = 0;   // grants requested
  std::uint64_t queued = 0;     // requests that waited (grant time > request time)
  sc_core::sc_time total_wait;  // sum over requests of (grant time - request time)
  sc_core::sc_time max_wait;
  std::size_t max_pending = 0;  // most requests waiting at one decision
  sc_core::sc_time busy;        // total time the resource was held
};

class arbiter : public sc_core::sc_module {
 public:
  arbiter(sc_core::sc_module_name name, arbitration policy, int requesters);

  // Blocks the calling SC_THREAD until `requester` holds the resource.
  void acquire(int requester);
  // Frees the resource; the next grant is decided one delta later.
  void release();

  arbitration policy() const { return policy_; }
  int requesters() const { return requesters_; }
  int owner() const { return owner_; }  // -1 when free
  const arbiter_stats& stats() const { return stats_; }

 private:
  struct request {
    int requester;
    sc_core::sc_time when;
    std::uint64_t seq;
  };
  void decide();

  arbitration policy_;
  int requesters_;
  int owner_ = -1;
  bool decision_pending_ = false;
  std::uint64_t seq_ = 0;
  std::uint64_t granted_seq_ = 0;
  sc_core::sc_time held_since_;
  std::vector<request> pending_;
  sc_core::sc_event decide_ev_;
  sc_core::sc_event grant_ev_;
  arbiter_stats stats_;
};

}  // namespace transray::hw::xbar
