#include "t800/link_engine.h"

namespace transray::hw::t800 {

using namespace sc_core;

LinkEngine::LinkEngine(sc_module_name name, int index, LinkEngineClient& client)
    : sc_module(name), in("in"), index_(index), client_(client) {
  in.register_b_transport(this, &LinkEngine::b_transport);
  SC_HAS_PROCESS(LinkEngine);
  SC_THREAD(out_thread);
  SC_THREAD(in_thread);
  SC_THREAD(watch_thread);
}

void LinkEngine::bind(link::link_end_if& end) { end_ = &end; }

// Tracked from data_arrived_event rather than asking available() on every ALT: the
// link model may have to forecast to answer it.
// Lazily: bytes are only ever taken by an in(), which clears both flags, and a byte that
// arrives after the receive completed sets pending_ through the watcher; so asking at
// the first ALT gives what asking at the completion would have.
bool LinkEngine::input_pending() {
  if (!end_ || in_job_.pending) return false;
  if (recheck_) {
    recheck_ = false;
    if (!pending_) pending_ = end_->available() > 0;
  }
  return pending_;
}

void LinkEngine::arm(bool on) { armed_ = on; }

// Never waits: records the job and wakes the engine at the CPU's local time.
void LinkEngine::b_transport(tlm::tlm_generic_payload& trans, sc_time& delay) {
  if (!end_) {
    trans.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);  // link not bound
    return;
  }
  const bool out = trans.is_write();
  Job& j = out ? out_job_ : in_job_;
  if (j.pending) {
    trans.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);  // engine busy
    return;
  }
  LinkJobTag* tag = nullptr;
  trans.get_extension(tag);
  j.data = trans.get_data_ptr();
  j.n = trans.get_data_length();
  j.process = tag ? tag->process : nullptr;
  j.pending = true;
  if (!out) pending_ = recheck_ = false;  // the receive takes what has arrived
  (out ? out_ev_ : in_ev_).notify(delay);
  trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

void LinkEngine::out_thread() {
  for (;;) {
    wait(out_ev_);
    const sc_time t0 = sc_time_stamp();
    if (out_job_.n) end_->send(out_job_.data, out_job_.n);
    counters_.busy_out_ps += (sc_time_stamp() - t0).value();
    ++counters_.messages_out;
    counters_.bytes_out += out_job_.n;
    out_job_.pending = false;
    client_.link_done(index_, true, out_job_.process, out_job_.n);
  }
}

void LinkEngine::in_thread() {
  for (;;) {
    wait(in_ev_);
    const sc_time t0 = sc_time_stamp();
    if (in_job_.n) end_->receive(in_job_.data, in_job_.n);
    counters_.busy_in_ps += (sc_time_stamp() - t0).value();
    ++counters_.messages_in;
    counters_.bytes_in += in_job_.n;
    in_job_.pending = false;
    pending_ = false;
    recheck_ = true;  // bytes of the next message may already be buffered
    client_.link_done(index_, false, in_job_.process, in_job_.n);
  }
}

void LinkEngine::watch_thread() {
  // Never bound: nothing arrives.  Park rather than return: the kernel's removal of a
  // terminated thread scans the process list (quadratic over thousands of engines).
  if (!end_)
    for (;;) sc_core::wait(never_);
  for (;;) {
    wait(end_->data_arrived_event());
    if (in_job_.pending) continue;  // a receive is posted and will take it
    pending_ = true;
    if (armed_) {
      armed_ = false;
      client_.link_data_arrived(index_);
    }
  }
}

}  // namespace transray::hw::t800
