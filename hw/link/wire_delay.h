#pragma once
// A wire through `hops` C004-like switches (and cable): the far end sees every value the
// near end drives, prop_ps later.  Used by the bit fidelity when prop_ps > 0.
#include <cstdint>
#include <deque>

#include <systemc>

namespace transray::hw::link {

template <class T>
class wire_delay : public sc_core::sc_module {
 public:
  wire_delay(const sc_core::sc_module_name& nm, const sc_core::sc_signal<T>& in,
             sc_core::sc_signal<T>& out, std::uint64_t prop_ps)
      : sc_core::sc_module(nm), in_(in), out_(out), prop_(sc_core::sc_time::from_value(prop_ps)) {
    SC_HAS_PROCESS(wire_delay);
    SC_METHOD(take);
    sensitive << in_.value_changed_event();
    dont_initialize();
    SC_METHOD(give);
    sensitive << due_;
    dont_initialize();
  }

 private:
  void take() {
    q_.push_back({sc_core::sc_time_stamp() + prop_, in_.read()});
    if (q_.size() == 1) due_.notify(prop_);
  }
  void give() {
    out_.write(q_.front().v);
    q_.pop_front();
    if (!q_.empty()) due_.notify(q_.front().t - sc_core::sc_time_stamp());
  }
  struct item {
    sc_core::sc_time t;
    T v;
  };
  const sc_core::sc_signal<T>& in_;
  sc_core::sc_signal<T>& out_;
  sc_core::sc_time prop_;
  std::deque<item> q_;
  sc_core::sc_event due_;
};

}  // namespace transray::hw::link
