#pragma once
// One of the T800's four link interfaces: an output DMA engine and an input DMA engine
// that move a message between memory and the link while the CPU runs other processes.
// The CPU starts a transfer with a TLM b_transport (WRITE = out, READ = in; the
// annotated delay is the CPU's local time offset, so the transfer starts at the CPU's
// local time); the engine completes it over link_end_if and calls its client back.
#include <cstddef>
#include <cstdint>
#include <memory>

#include <systemc>
#include <tlm>

#include "link/link_if.h"
#include "t800/utilisation.h"

namespace transray::hw::t800 {

// Carried on the payload: which process the transfer belongs to.
struct LinkJobTag : tlm::tlm_extension<LinkJobTag> {
  void* process = nullptr;
  tlm::tlm_extension_base* clone() const override { auto* t = new LinkJobTag; t->process = process; return t; }
  void copy_from(const tlm::tlm_extension_base& e) override { process = static_cast<const LinkJobTag&>(e).process; }
};

class LinkEngineClient {
 public:
  virtual ~LinkEngineClient() = default;
  // A transfer finished (sc_time_stamp() is the completion time).
  virtual void link_done(int link, bool out, void* process, std::size_t n) = 0;
  // While armed: a byte is waiting at the link input with no in() posted.
  virtual void link_data_arrived(int link) = 0;
};

// The CPU's target socket is a plain tlm_target_socket bound to the engine itself (only
// b_transport is used): tlm_utils::simple_target_socket makes an event and an nb->b
// adapter per socket, some 29 k instructions of elaboration each, 3 076 sockets at 16x16.
class LinkEngine : public sc_core::sc_module, public tlm::tlm_fw_transport_if<> {
 public:
  LinkEngine(sc_core::sc_module_name name, int index, LinkEngineClient& client);
  void bind(link::link_end_if& end);
  bool bound() const { return end_ != nullptr; }

  // For ALT: a byte has arrived and no input is in progress.
  bool input_pending();
  // Arm/disarm the data-arrived call-back (one ALT at a time).
  void arm(bool on);

  struct Counters {
    std::uint64_t messages_out = 0, bytes_out = 0, busy_out_ps = 0;
    std::uint64_t messages_in = 0, bytes_in = 0, busy_in_ps = 0;
  };
  const Counters& counters() const { return counters_; }
  // Bin each transfer's engaged time (its start to its completion, as busy_out_ps and
  // busy_in_ps count it) over simulated time; call before sc_start.  Null unless asked.
  void record_engagement(std::uint64_t bin_ps);
  const BinnedTime* engagement(bool out) const { return (out ? out_bins_ : in_bins_).get(); }

 private:
  struct Job {
    std::uint8_t* data = nullptr;
    std::size_t n = 0;
    void* process = nullptr;
    bool pending = false;
    std::uint64_t t0 = 0;  // when the transfer started
  };
  // Completion of a non-blocking transfer (link_end_if::start_send / start_receive).
  struct Done : link::link_callback {
    LinkEngine* e = nullptr;
    bool out = false;
    void link_complete() override { out ? e->out_finished() : e->in_finished(); }
  };
  void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) override;
  // Not used by the CPU: refused.
  tlm::tlm_sync_enum nb_transport_fw(tlm::tlm_generic_payload& trans, tlm::tlm_phase& phase,
                                     sc_core::sc_time& delay) override;
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi) override;
  unsigned int transport_dbg(tlm::tlm_generic_payload& trans) override;
  // Transfers start at the CPU's local time in a method (start_out/start_in) over the
  // link's non-blocking calls; a link end that has none (bit fidelity, switched ends)
  // gets the blocking call from a thread (out_thread/in_thread), woken only then.
  void start_out();
  void start_in();
  void out_finished();
  void in_finished();
  void out_thread();
  void in_thread();
  void watch();

  // What a transfer touches, together ahead of the socket (1 KiB) and the events.
  int index_;
  bool armed_ = false;
  bool pending_ = false;  // a byte is held at the link with no in() posted
  // A receive completed and bytes of the next message may already have been buffered
  // during it (the watcher ignores arrivals while a receive is posted): ask the link
  // (link_end_if::available(), which may have to forecast) only if an ALT looks.
  bool recheck_ = false;
  bool nonblocking_ = false;  // the bound end has start_send/start_receive
  LinkEngineClient& client_;
  link::link_end_if* end_ = nullptr;
  Job out_job_, in_job_;
  Counters counters_;
  Done out_done_, in_done_;
  std::unique_ptr<BinnedTime> out_bins_, in_bins_;  // record_engagement

 public:
  tlm::tlm_target_socket<> in;  // from the CPU

 private:
  // Start at the CPU's local time.  Named: a generated name costs some 4 k instructions of
  // elaboration more (3 076 engines at 16x16).
  sc_core::sc_event out_ev_{"start_out_ev"}, in_ev_{"start_in_ev"};
  // Hand the job to the blocking thread: made at bind() for an end without non-blocking
  // calls only (every sc_event costs its SystemC name and registration).
  std::unique_ptr<sc_core::sc_event> out_thread_ev_, in_thread_ev_;
};

}  // namespace transray::hw::t800
