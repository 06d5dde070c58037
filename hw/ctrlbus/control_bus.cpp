#include "ctrlbus/control_bus.h"

#include <stdexcept>
#include <string>

#include "sched/schedule_perturbation.h"
#include "trace/trace.h"

namespace transray::hw::ctrlbus {

static const bus_params& checked(const bus_params& p, const char* name) {
  const std::string n = name;
  if (p.cycle <= sc_core::SC_ZERO_TIME) throw std::invalid_argument(n + ": cycle must be > 0");
  if (p.width_bits == 0) throw std::invalid_argument(n + ": width_bits must be > 0");
  if (p.window < 4 * reg_count) throw std::invalid_argument(n + ": window too small");
  if (p.masters < 1) throw std::invalid_argument(n + ": masters must be >= 1");
  if (p.arbitration < sc_core::SC_ZERO_TIME) throw std::invalid_argument(n + ": arbitration must be >= 0");
  return p;
}

control_bus::control_bus(sc_core::sc_module_name name, bus_params params)
    : sc_core::sc_module(name),
      in("in"),
      out("out"),
      params_(checked(params, this->name())),
      arbiter_("arbiter", params_.policy, params_.masters) {
  in.register_b_transport(this, &control_bus::b_transport);
  in.register_transport_dbg(this, &control_bus::transport_dbg);
  SC_METHOD(apply_waves);
  sensitive << wave_ev_;
  dont_initialize();
  if (params_.waveforms) {
    trace::trace_service::instance().add(master_sig_);
    trace::trace_service::instance().add(worker_sig_);
  }
}

void control_bus::start_of_simulation() {
  const trace::trace_service& ts = trace::trace_service::instance();
  traced_ = ts.matches(master_sig_.name()) || ts.matches(worker_sig_.name());
}

void control_bus::before_end_of_elaboration() {
  if (static_cast<int>(in.size()) > params_.masters)
    throw std::invalid_argument(std::string(name()) + ": " + std::to_string(in.size()) +
                                " masters bound but params.masters = " +
                                std::to_string(params_.masters));
}

sc_core::sc_time control_bus::transfer_time(unsigned bytes) const {
  const unsigned data_cycles = (8 * bytes + params_.width_bits - 1) / params_.width_bits;
  return params_.arbitration +
         params_.cycle * static_cast<double>(params_.overhead_cycles + data_cycles);
}

sc_core::sc_time control_bus::address_phase() const {
  return params_.arbitration + params_.cycle * static_cast<double>(params_.overhead_cycles);
}

sc_core::sc_time control_bus::address_target(tlm::tlm_generic_payload& gp, int& worker) {
  const std::uint64_t a = gp.get_address();
  const std::uint64_t w = a / params_.window;
  if (w >= out.size()) {
    ++stats_.address_errors;
    gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    worker = -1;
    return sc_core::SC_ZERO_TIME;
  }
  worker = static_cast<int>(w);
  gp.set_address(a - w * params_.window);
  sc_core::sc_time target_delay = sc_core::SC_ZERO_TIME;
  out[worker]->b_transport(gp, target_delay);
  gp.set_address(a);
  return transfer_time(gp.get_data_length()) - address_phase() + target_delay;
}

void control_bus::b_transport(int id, tlm::tlm_generic_payload& gp, sc_core::sc_time& delay) {
  sched::wait(delay);
  delay = sc_core::SC_ZERO_TIME;
  arbiter_.acquire(id);
  ++stats_.transactions;
  if (traced_) master_sig_.write(id);
  sched::wait(address_phase());
  int worker;
  const sc_core::sc_time rest = address_target(gp, worker);
  if (worker < 0) {
    if (traced_) master_sig_.write(-1);
    arbiter_.release();
    return;
  }
  if (traced_) worker_sig_.write(worker);  // a signal's new value shows from the next delta either way
  sched::wait(rest);
  if (traced_) {
    master_sig_.write(-1);
    worker_sig_.write(-1);
  }
  arbiter_.release();
}

void control_bus::begin_timed(sc_core::sc_time start) {
  if (params_.masters != 1)
    throw std::logic_error(std::string(name()) + ": a timed transaction needs a bus with one master");
  ++stats_.transactions;
  schedule_wave({start, 0, kKeep});
}

sc_core::sc_time control_bus::timed_access(tlm::tlm_generic_payload& gp) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  int worker;
  const sc_core::sc_time rest = address_target(gp, worker);
  if (worker < 0) {
    schedule_wave({now, -1, kKeep});
  } else {
    schedule_wave({now, kKeep, worker});
    schedule_wave({now + rest, -1, -1});
  }
  return rest;
}

// The timed path's waveform changes, applied in order at their times by apply_waves (a
// method woken at the earliest pending one).  A master's transactions come one after
// another, so the changes arrive in time order.
void control_bus::schedule_wave(const wave_change& c) {
  if (!traced_) return;
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (c.at < now || (!waves_.empty() && c.at < waves_.back().at))
    throw std::logic_error(std::string(name()) + ": a timed transaction's waveform change out of time order");
  waves_.push_back(c);
  if (wave_next_ == waves_.size() - 1) wave_ev_.notify(c.at - now);
}

void control_bus::apply_waves() {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  while (wave_next_ < waves_.size() && waves_[wave_next_].at <= now) {
    const wave_change& c = waves_[wave_next_++];
    if (c.master != kKeep) master_sig_.write(c.master);
    if (c.worker != kKeep) worker_sig_.write(c.worker);
  }
  if (wave_next_ == waves_.size()) {
    waves_.clear();
    wave_next_ = 0;
  } else {
    wave_ev_.notify(waves_[wave_next_].at - now);
  }
}

unsigned control_bus::transport_dbg(int, tlm::tlm_generic_payload& gp) {
  const std::uint64_t a = gp.get_address();
  const std::uint64_t w = a / params_.window;
  if (w >= out.size()) {
    gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return 0;
  }
  gp.set_address(a - w * params_.window);
  const unsigned n = out[static_cast<int>(w)]->transport_dbg(gp);
  gp.set_address(a);
  return n;
}

}  // namespace transray::hw::ctrlbus
