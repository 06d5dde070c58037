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

void control_bus::b_transport(int id, tlm::tlm_generic_payload& gp, sc_core::sc_time& delay) {
  sched::wait(delay);
  delay = sc_core::SC_ZERO_TIME;
  arbiter_.acquire(id);
  ++stats_.transactions;
  if (traced_) master_sig_.write(id);
  const sc_core::sc_time address_phase =
      params_.arbitration + params_.cycle * static_cast<double>(params_.overhead_cycles);
  sched::wait(address_phase);
  const std::uint64_t a = gp.get_address();
  const std::uint64_t w = a / params_.window;
  if (w >= out.size()) {
    ++stats_.address_errors;
    gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    if (traced_) master_sig_.write(-1);
    arbiter_.release();
    return;
  }
  if (traced_) worker_sig_.write(static_cast<int>(w));
  gp.set_address(a - w * params_.window);
  sc_core::sc_time target_delay = sc_core::SC_ZERO_TIME;
  out[static_cast<int>(w)]->b_transport(gp, target_delay);
  gp.set_address(a);
  const sc_core::sc_time rest = transfer_time(gp.get_data_length()) - address_phase + target_delay;
  sched::wait(rest);
  if (traced_) {
    master_sig_.write(-1);
    worker_sig_.write(-1);
  }
  arbiter_.release();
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
