// sc_spawn (the watcher method, made at bind time) needs the dynamic-process API.
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include "t800/link_engine.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "sched/schedule_perturbation.h"

namespace transray::hw::t800 {

using namespace sc_core;

LinkEngine::LinkEngine(sc_module_name name, int index, LinkEngineClient& client)
    : sc_module(name), index_(index), client_(client), in("in") {
  in.bind(*this);
  out_done_.e = in_done_.e = this;
  out_done_.out = true;
  SC_HAS_PROCESS(LinkEngine);
  SC_METHOD(start_out);
  sensitive << out_ev_;
  dont_initialize();
  SC_METHOD(start_in);
  sensitive << in_ev_;
  dont_initialize();
}

// The watcher is a method sensitive to the link's data_arrived_event, made once the end is
// known (an unbound link has none: nothing can arrive).
void LinkEngine::bind(link::link_end_if& end) {
  end_ = &end;
  nonblocking_ = end.nonblocking();
  sc_spawn_options o;
  o.spawn_method();
  o.dont_initialize();
  o.set_sensitivity(&end.data_arrived_event());
  sc_spawn([this] { watch(); }, sc_gen_unique_name("watch"), &o);
  if (!nonblocking_) {  // DMA threads only for ends that need blocking calls
    out_thread_ev_ = std::make_unique<sc_event>();
    in_thread_ev_ = std::make_unique<sc_event>();
    sc_spawn([this] { out_thread(); }, sc_gen_unique_name("out_thread"));
    sc_spawn([this] { in_thread(); }, sc_gen_unique_name("in_thread"));
  }
}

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
  sched::notify(nonblocking_ ? (out ? out_ev_ : in_ev_) : (out ? *out_thread_ev_ : *in_thread_ev_), delay);
  trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

void LinkEngine::record_engagement(std::uint64_t bin_ps) {
  out_bins_ = std::make_unique<BinnedTime>(bin_ps);
  in_bins_ = std::make_unique<BinnedTime>(bin_ps);
}

tlm::tlm_sync_enum LinkEngine::nb_transport_fw(tlm::tlm_generic_payload& trans, tlm::tlm_phase&, sc_time&) {
  trans.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
  return tlm::TLM_COMPLETED;
}
bool LinkEngine::get_direct_mem_ptr(tlm::tlm_generic_payload&, tlm::tlm_dmi&) { return false; }
unsigned int LinkEngine::transport_dbg(tlm::tlm_generic_payload&) { return 0; }

void LinkEngine::start_out() {
  out_job_.t0 = sc_time_stamp().value();
  if (out_job_.n == 0) return out_finished();
  if (!end_->start_send(out_job_.data, out_job_.n, out_done_))
    throw std::logic_error(std::string(name()) + ": the link end refused a non-blocking send "
                           "(another caller is using it)");
}

void LinkEngine::start_in() {
  in_job_.t0 = sc_time_stamp().value();
  if (in_job_.n == 0) return in_finished();
  if (!end_->start_receive(in_job_.data, in_job_.n, in_done_))
    throw std::logic_error(std::string(name()) + ": the link end refused a non-blocking receive "
                           "(another caller is using it)");
}

namespace {
// TRANSRAY_LINK_JOURNAL=FILE: one line per finished transfer (completion ps, engine,
// out/in, start ps, bytes), to compare the link traffic of two runs.  Off by default.
std::FILE* journal() {
  static std::FILE* f = [] {
    const char* path = std::getenv("TRANSRAY_LINK_JOURNAL");
    return path && *path ? std::fopen(path, "w") : nullptr;
  }();
  return f;
}
void log_transfer(const char* who, bool out, std::uint64_t t0, std::size_t n) {
  if (std::FILE* f = journal())
    std::fprintf(f, "%llu %s %s %llu %zu\n", (unsigned long long)sc_time_stamp().value(), who,
                 out ? "out" : "in", (unsigned long long)t0, n);
}
}  // namespace

void LinkEngine::out_finished() {
  log_transfer(name(), true, out_job_.t0, out_job_.n);
  counters_.busy_out_ps += sc_time_stamp().value() - out_job_.t0;
  if (out_bins_) out_bins_->add(out_job_.t0, sc_time_stamp().value());
  ++counters_.messages_out;
  counters_.bytes_out += out_job_.n;
  out_job_.pending = false;
  client_.link_done(index_, true, out_job_.process, out_job_.n);
}

void LinkEngine::in_finished() {
  log_transfer(name(), false, in_job_.t0, in_job_.n);
  counters_.busy_in_ps += sc_time_stamp().value() - in_job_.t0;
  if (in_bins_) in_bins_->add(in_job_.t0, sc_time_stamp().value());
  ++counters_.messages_in;
  counters_.bytes_in += in_job_.n;
  in_job_.pending = false;
  pending_ = false;
  recheck_ = true;  // bytes of the next message may already be buffered
  client_.link_done(index_, false, in_job_.process, in_job_.n);
}

void LinkEngine::out_thread() {
  for (;;) {
    wait(*out_thread_ev_);
    if (!nonblocking_) out_job_.t0 = sc_time_stamp().value();  // else start_out set it
    if (out_job_.n) end_->send(out_job_.data, out_job_.n);
    out_finished();
  }
}

void LinkEngine::in_thread() {
  for (;;) {
    wait(*in_thread_ev_);
    if (!nonblocking_) in_job_.t0 = sc_time_stamp().value();
    if (in_job_.n) end_->receive(in_job_.data, in_job_.n);
    in_finished();
  }
}

void LinkEngine::watch() {
  if (in_job_.pending) return;  // a receive is posted and will take it
  pending_ = true;
  if (std::FILE* f = journal())
    std::fprintf(f, "%llu %s arrived %d\n", (unsigned long long)sc_time_stamp().value(), name(),
                 armed_ ? 1 : 0);
  if (armed_) {
    armed_ = false;
    client_.link_data_arrived(index_);
  }
}

}  // namespace transray::hw::t800
