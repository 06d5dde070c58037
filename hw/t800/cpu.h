#pragma once
// The T800 CPU: scheduler, cost model, timers, soft channels, memory accounting and
// the initiator side of the four link engines.  Internal to hw/t800 (use t800.h).
//
// Execution model.  The CPU is one SC_THREAD (cpu_thread); every firmware process is a
// user-level coroutine (runtime::NativeCoroutine, own stack) that the CPU thread
// resumes.  Exactly one process runs at a time; when it blocks, is pre-empted or
// timesliced it picks its successor (current_) and switches straight to its coroutine
// (NativeCoroutine::transfer), or back to the CPU thread when none is ready: a switch
// between processes of one T800 is one stack swap, with no SystemC event.  The CPU's time (local_ps_) runs ahead of SystemC time:
// charging only adds to it.  The running process calls sc_core::wait() itself (from its
// coroutine stack, on behalf of the CPU thread) when local time passes the next
// quantum boundary; with nothing ready the CPU thread waits for external events and
// timers.  Scheduling decisions happen at those points and whenever the running
// process itself makes another ready, reaches a timer deadline or a timeslice end
// (those are local, exact).
#include <cstdint>
#include <exception>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "runtime/native_coroutine.h"
#include "runtime/processor_memory.h"
#include "runtime/runtime.h"
#include "t800/link_engine.h"
#include "t800/t800.h"
#include "t800/t800_params.h"

namespace transray::hw::t800 {

class Cpu;
class Process;

// Quantum keeper with a per-instance quantum; sync points on multiples of it.
class QuantumKeeper : public tlm_utils::tlm_quantumkeeper {
 public:
  void set_quantum_ps(std::uint64_t q) { quantum_ps_ = q; }
  std::uint64_t next_sync_ps() const { return m_next_sync_point.value(); }

 protected:
  sc_core::sc_time compute_local_quantum() override;

 private:
  std::uint64_t quantum_ps_ = 0;
};

enum class Wait : std::uint8_t { none, soft_in, soft_out, link_in, link_out, alt, timer, finished };

class SoftChannel final : public runtime::Channel {
 public:
  SoftChannel(std::string n, Cpu* o) : name_(std::move(n)), owner(o) {}
  const std::string& name() const override { return name_; }
  runtime::ChannelKind kind() const override { return runtime::ChannelKind::soft; }
  std::string name_;
  Cpu* owner;
  Process* waiter = nullptr;
  bool waiter_out = false;
  const void* out_data = nullptr;
  void* in_data = nullptr;
  std::size_t n = 0;
  Process* alter = nullptr;
};

class LinkChannel final : public runtime::Channel {
 public:
  LinkChannel(std::string n, runtime::ChannelKind k, Cpu* o, int l) : name_(std::move(n)), kind_(k), owner(o), link(l) {}
  const std::string& name() const override { return name_; }
  runtime::ChannelKind kind() const override { return kind_; }
  std::string name_;
  runtime::ChannelKind kind_;
  Cpu* owner;
  int link;
  Process* user = nullptr;   // process with a transfer in progress
  Process* alter = nullptr;  // process ALTing on it (link_in only)
};

class Process final : public runtime::Context {
 public:
  Process(Cpu& cpu, std::uint64_t id, runtime::Priority p, std::string name, runtime::ProcessBody body);

  const std::string& name() const override { return name_; }
  runtime::Priority priority() const override { return prio; }
  runtime::Processor& processor() override;
  void out(runtime::Channel& ch, const void* data, std::size_t n) override;
  void in(runtime::Channel& ch, void* data, std::size_t n) override;
  std::size_t alt(const runtime::Guard* guards, std::size_t n) override;
  runtime::Ticks timer() override;
  void wait_until(runtime::Ticks t) override;
  std::uint64_t now_ps() override;
  std::uint64_t cpu_time_ps() override;
  void charge(const rt::OpCounts& ops) override;
  void charge_cycles(std::uint64_t cycles) override;
  void synchronise() override;
  void set_precision(runtime::Precision p) override { precision_ = p; }
  runtime::Precision precision() const override { return precision_; }
  void* allocate(std::size_t bytes, runtime::Memory where) override;
  void deallocate(void* p) override;
  using runtime::Context::spawn;
  void spawn(runtime::Priority p, std::string name, runtime::ProcessBody body, std::size_t workspace_bytes) override;
  runtime::Channel& make_channel(std::string name) override;
  runtime::Channel& link_out(int link) override;
  runtime::Channel& link_in(int link) override;

  void thread_main();
  std::uint64_t deadline_ps(runtime::Ticks t) const;

  // What the scheduler touches on every switch first, in two cache lines; the rest after.
  Cpu& cpu;
  const CycleTable* table = nullptr;  // the CPU's prices for where the workspace is
  std::unique_ptr<runtime::NativeCoroutine> co;  // released when the process finishes
  runtime::Priority prio;
  Wait wait = Wait::none;
  bool queued = false;
  runtime::Precision precision_ = runtime::Precision::single_length;
  const runtime::Channel* wait_ch = nullptr;
  std::uint64_t gen = 0;  // bumped whenever the process becomes ready (stale timers)
  Process* ready_next = nullptr;        // intrusive ready-queue link
  std::uint64_t slice_deadline_ps = 0;  // kept across a pre-emption
  std::uint64_t busy_ps = 0;            // CPU time of this process (incl. switches into it)
  tlm::tlm_generic_payload trans;       // for link transfers
  std::uint64_t id;
  std::size_t workspace_bytes = 0;
  runtime::Memory workspace = runtime::Memory::on_chip;
  std::string name_;
  runtime::ProcessBody body;
};

// FIFO of ready processes, linked through Process::ready_next (no allocation).
struct ReadyQueue {
  Process* head = nullptr;
  Process* tail = nullptr;
  bool empty() const { return head == nullptr; }
  void push_back(Process* p) {
    p->ready_next = nullptr;
    (tail ? tail->ready_next : head) = p;
    tail = p;
  }
  Process* pop_front() {
    Process* p = head;
    head = p->ready_next;
    if (!head) tail = nullptr;
    p->ready_next = nullptr;
    return p;
  }
};

class Cpu : public sc_core::sc_module, public LinkEngineClient {
  // What every charge and switch touches, first and together (two cache lines; spread
  // through the object they were half a dozen, cold on every visit to a CPU of a large
  // machine).
 public:
  std::uint64_t local_ps_ = 0;
 private:
  std::uint64_t limit_ps_ = 0;
  std::uint64_t next_sync_ps_ = 0;
  std::uint64_t cycle_ps_;
  Process* current_ = nullptr;      // nullptr: idle (the CPU thread waits)
  Process* running_ = nullptr;      // whose coroutine the host thread is on (cpu_thread)
  Process* interrupted_ = nullptr;  // low process pre-empted by high priority
  ReadyQueue ready_[2];
  std::uint64_t seg_start_ps_ = 0;  // start of the current run segment
  // Low work already charged beyond the instant the clock was wound back to; added
  // when the interrupted process resumes.
  std::uint64_t rewind_debt_ = 0;
  // The earliest instant a rewind may go back to: where the current process took the
  // CPU (for one resumed with a debt, before the debt), so a rewind never lands inside
  // another process's run.
  std::uint64_t rewind_floor_ps_ = 0;
  bool resumed_with_debt_ = false;  // set by start(); the resumed process waits it out
  bool catch_up_after_debt();

 public:
  tlm_utils::simple_initiator_socket<Cpu> link_socket[runtime::link_count];

  Cpu(sc_core::sc_module_name name, const std::string& processor_name, const Params& p,
      LinkEngine* const* engines);
  ~Cpu() override;

  runtime::Processor& processor();
  runtime::ProcessorStats stats() const;
  std::uint64_t local_time_ps() const { return local_ps_; }
  std::exception_ptr failure() const { return failure_; }
  std::vector<std::string> unfinished() const;
  std::vector<ProcessTime> process_times() const;
  // "<cpu>.busy" in a VCD (hw/trace): true while a process runs, false while the CPU
  // waits.  Exact: both edges fall where the CPU's local time equals SystemC time (it
  // catches up before it idles, and wakes at SystemC time); written only when traced.
  const sc_core::sc_signal<bool>& busy_signal() const { return busy_sig_; }
  // Bin the CPU's busy time by priority over simulated time (utilisation.h); call before
  // sc_start.  Nothing is recorded unless asked.
  void record_utilisation(std::uint64_t bin_ps);
  // The bins so far, the running segment included; throws std::logic_error if not recorded.
  UtilisationTimeline utilisation() const;

  // --- used by Process --------------------------------------------------------------
  // Advance the CPU's time by `cycles` (the whole fast path of charge()).
  void advance(std::uint64_t cycles) {
    local_ps_ += cycles * cycle_ps_;
    if (local_ps_ >= limit_ps_) slow_path();
  }
  void slow_path();
  // Process::synchronise: wait out the CPU's lead over SystemC time (a scheduling point).
  void synchronise();
  // Params::sync_on_communication: synchronise() before a channel operation, an ALT or
  // a timer wait; true if it waited.
  bool before_communication() {
    if (!params_.sync_on_communication || local_ps_ <= now_sc_ps()) return false;
    synchronise();
    return true;
  }
  void see_external_events();
  void schedule_point();
  void make_ready(Process* p);
  void block(Process* self, Wait w, const runtime::Channel* ch);
  void finish(Process* self, std::exception_ptr error);
  void add_timer(Process* p, std::uint64_t deadline_ps);
  Process* spawn(runtime::Priority p, std::string name, runtime::ProcessBody body, std::size_t workspace_bytes,
                 bool external = false);
  SoftChannel& make_channel(std::string name);
  LinkChannel& link(int l, bool out);
  void link_io(Process* self, LinkChannel& lc, void* data, std::size_t n, bool out);
  runtime::ProcessorMemory& memory() { return memory_; }
  std::uint64_t now_sc_ps() const { return sc_core::sc_time_stamp().value(); }

  const std::string& pname() const { return pname_; }
  const CycleTable& table(runtime::Memory workspace = runtime::Memory::on_chip) const {
    return table_[static_cast<int>(workspace)];
  }
  const Params& params() const { return params_; }
  Process* current() const { return current_; }
  // The running process's segment so far (its CPU time not yet in its busy_ps).
  std::uint64_t running_segment_ps() const { return local_ps_ - seg_start_ps_; }

  runtime::ProcessorStats st_;
  LinkEngine* engines_[runtime::link_count];

 private:
  class Face;
  struct TimerEntry {
    std::uint64_t deadline_ps, seq;
    Process* proc;
    std::uint64_t gen;
    bool operator>(const TimerEntry& o) const {
      return deadline_ps != o.deadline_ps ? deadline_ps > o.deadline_ps : seq > o.seq;
    }
  };
  enum class SwitchKind : std::uint8_t { block, preempt, timeslice };

  void link_done(int link, bool out, void* process, std::size_t n) override;
  void link_data_arrived(int link) override;

  void cpu_thread();
  void idle();
  void sync();
  void release_timers();
  bool any_ready() const;
  Process* pick(bool& resumed);
  void switch_from(Process* self, SwitchKind kind);
  void start(Process* next, bool resumed, std::uint32_t switch_cycles);
  void end_segment(bool to_timeline = true);
  void recompute_limit();
  std::uint64_t next_slice_tick(std::uint64_t t) const;

  Params params_;
  std::string pname_;
  std::uint64_t slice_ps_;
  CycleTable table_[2];  // [workspace memory]
  std::uint32_t copy_word_cycles_;
  QuantumKeeper qk_;

  std::unique_ptr<Face> face_;
  std::vector<std::unique_ptr<Process>> procs_;
  std::vector<std::unique_ptr<SoftChannel>> channels_;
  std::unique_ptr<LinkChannel> link_out_[runtime::link_count], link_in_[runtime::link_count];
  sc_core::sc_event wakeup_ev_;     // external readiness while idle
  // Link completions and data-arrived calls wait until nothing else is left to run at
  // their instant and are then taken in link order (LinkSettler, cpu.cpp): the link
  // models of the three fidelities report one instant's events in different orders and
  // delta cycles, and the schedule (which process the CPU readies first) must not depend
  // on that.  key = link * 3 + (0 in done, 1 out done, 2 data arrived).
  struct LinkEvent {
    int key;
    void* process;
  };
  std::vector<LinkEvent> link_events_;
  int cpu_index_ = 0;  // construction order: the settler's order of CPUs
  void queue_link_event(int key, void* process);
  void take_link_events();
  friend struct LinkSettler;
  sc_core::sc_signal<bool> busy_sig_{"busy"};
  bool busy_traced_ = false;        // decided at start_of_simulation (hw/trace)
  void start_of_simulation() override;
  std::priority_queue<TimerEntry, std::vector<TimerEntry>, std::greater<TimerEntry>> timers_;
  std::uint64_t timer_seq_ = 0;
  // Processes readied by a link engine since the CPU last looked, with the time.
  std::vector<std::pair<Process*, std::uint64_t>> fresh_;
  void note_fresh();
  bool fresh_high() const;
  static constexpr std::size_t kThreadStackBytes = 0x41000;  // SystemC's default + a page
  std::size_t stack_colour_ = 0;    // bytes cpu_thread leaves unused at its stack's top
  std::uint64_t next_id_ = 0;

  runtime::ProcessorMemory memory_;
  std::exception_ptr failure_;
  std::unique_ptr<UtilisationTimeline> timeline_;  // null unless record_utilisation()
};

}  // namespace transray::hw::t800
