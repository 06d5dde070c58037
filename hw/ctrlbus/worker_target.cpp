#include "ctrlbus/worker_target.h"

#include <cstring>

namespace transray::hw::ctrlbus {

const char* to_string(opcode op) {
  switch (op) {
    case opcode::nop: return "nop";
    case opcode::send_database: return "send_database";
    case opcode::receive_database: return "receive_database";
    case opcode::send_work: return "send_work";
    case opcode::receive_work: return "receive_work";
    case opcode::release_link: return "release_link";
  }
  return "unknown";
}

worker_target::worker_target(sc_core::sc_module_name name, std::uint32_t worker_id,
                             worker_target_params params)
    : sc_core::sc_module(name), in("in"), id_(worker_id), params_(params) {
  in.register_b_transport(this, &worker_target::b_transport);
  in.register_transport_dbg(this, &worker_target::transport_dbg);
}

void worker_target::publish_load(std::uint32_t load) {
  const std::uint64_t now = sc_core::sc_delta_count();
  if (load_phase_ != now) load_before_ = load_;
  load_ = load;
  load_phase_ = now;
}

std::uint32_t worker_target::published_load() const {
  return load_phase_ < sc_core::sc_delta_count() ? load_ : load_before_;
}

std::size_t worker_target::occupied() const {
  return fifo_.size() + (taken_phase_ == sc_core::sc_delta_count() ? taken_in_phase_ : 0);
}

bool worker_target::try_take_command(command& out) {
  const std::uint64_t now = sc_core::sc_delta_count();
  if (fifo_.empty() || fifo_.front().phase >= now) return false;
  out = fifo_.front().c;
  fifo_.pop_front();
  if (taken_phase_ != now) taken_in_phase_ = 0;
  taken_phase_ = now;
  ++taken_in_phase_;
  return true;
}

command worker_target::take_command() {
  command c;
  while (!try_take_command(c)) sc_core::wait(arrived_);  // notified a phase after the write
  return c;
}

void worker_target::b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay) {
  gp.set_response_status(access(gp, false));
  delay += params_.access_time;
}

unsigned worker_target::transport_dbg(tlm::tlm_generic_payload& gp) {
  return access(gp, true) == tlm::TLM_OK_RESPONSE ? gp.get_data_length() : 0;
}

// Address errors for holes in the map, burst errors for anything but one aligned 32-bit
// word, byte-enable errors for masked access, command errors for writing a read-only
// register or reading COMMAND, generic errors for an unknown opcode or a full FIFO.
tlm::tlm_response_status worker_target::access(tlm::tlm_generic_payload& gp, bool debug) {
  const auto status = [&](tlm::tlm_response_status s) {
    if (s != tlm::TLM_OK_RESPONSE && !debug) ++stats_.errors;
    return s;
  };
  const std::uint64_t a = gp.get_address();
  if (a % 4 != 0 || a >= reg_count * 4) return status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
  if (gp.get_data_length() != 4 || gp.get_streaming_width() < 4 || !gp.get_data_ptr())
    return status(tlm::TLM_BURST_ERROR_RESPONSE);
  if (gp.get_byte_enable_ptr()) return status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
  std::uint32_t value = 0;
  if (gp.is_read()) {
    switch (a) {
      case reg_load: value = published_load(); break;
      case reg_status: value = static_cast<std::uint32_t>(occupied()); break;
      case reg_id: value = id_; break;
      default: return status(tlm::TLM_COMMAND_ERROR_RESPONSE);  // COMMAND is write-only
    }
    std::memcpy(gp.get_data_ptr(), &value, 4);
    if (!debug) ++stats_.reads;
    return tlm::TLM_OK_RESPONSE;
  }
  if (!gp.is_write()) return status(tlm::TLM_COMMAND_ERROR_RESPONSE);
  if (a != reg_command) return status(tlm::TLM_COMMAND_ERROR_RESPONSE);  // read-only register
  std::memcpy(&value, gp.get_data_ptr(), 4);
  const command c = command::decode(value);
  if (static_cast<std::uint8_t>(c.op) >= opcode_limit) return status(tlm::TLM_GENERIC_ERROR_RESPONSE);
  if (occupied() >= params_.command_depth) return status(tlm::TLM_GENERIC_ERROR_RESPONSE);
  if (debug) return tlm::TLM_OK_RESPONSE;  // debug writes are checked, not queued
  fifo_.push_back({c, sc_core::sc_delta_count()});
  ++stats_.writes;
  ++stats_.commands;
  arrived_.notify(sc_core::SC_ZERO_TIME);
  return tlm::TLM_OK_RESPONSE;
}

}  // namespace transray::hw::ctrlbus
