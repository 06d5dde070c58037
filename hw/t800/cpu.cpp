// sc_spawn (the link settler's method) needs the dynamic-process API.
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include "t800/cpu.h"

#include <algorithm>
#include <alloca.h>

#include <cstring>
#include <stdexcept>
#include <utility>

#include "sched/schedule_perturbation.h"
#include "trace/trace.h"

namespace transray::hw::t800 {

using namespace sc_core;
using runtime::Priority;
using runtime::RuntimeError;
using rt::Op;

namespace {
constexpr int kHigh = static_cast<int>(Priority::high);
constexpr int kLow = static_cast<int>(Priority::low);
constexpr std::uint64_t ps_per_us = 1'000'000;
constexpr std::uint64_t ps_per_low_tick = 64 * ps_per_us;
sc_time ps(std::uint64_t v) { return sc_time::from_value(v); }
}  // namespace

sc_time QuantumKeeper::compute_local_quantum() {
  if (quantum_ps_ == 0) return SC_ZERO_TIME;
  const std::uint64_t now = sc_time_stamp().value();
  return ps(quantum_ps_ - now % quantum_ps_);
}

// ---- the runtime::Processor face --------------------------------------------------------

class Cpu::Face final : public runtime::Processor {
 public:
  explicit Face(Cpu& c) : c_(c) {}
  const std::string& name() const override { return c_.pname_; }
  using runtime::Processor::spawn;
  void spawn(Priority p, std::string name, runtime::ProcessBody body, std::size_t workspace_bytes) override {
    c_.spawn(p, std::move(name), std::move(body), workspace_bytes, true);
  }
  runtime::Channel& make_channel(std::string name) override { return c_.make_channel(std::move(name)); }
  runtime::Channel& link_out(int l) override { return c_.link(l, true); }
  runtime::Channel& link_in(int l) override { return c_.link(l, false); }
  runtime::MemoryUsage memory(runtime::Memory where) const override { return c_.memory_.usage(where); }
  runtime::ProcessorStats stats() const override { return c_.stats(); }
  std::uint64_t idle_ps() const override { return c_.st_.idle_ps; }  // no running segment in it

 private:
  Cpu& c_;
};

// ---- construction -----------------------------------------------------------------------

// One method for the whole machine: once nothing else is left to run at the current
// instant (the link models have all reported it, in whatever delta cycles), every CPU
// with link events takes them, CPUs in construction order.
struct LinkSettler {
  std::vector<Cpu*> cpus;  // with events queued
  sc_event ev;
  static LinkSettler& get() {
    static LinkSettler* s = new LinkSettler;  // never destroyed: its event must not
    return *s;                                // outlive the kernel at exit
  }
  LinkSettler() {
    sc_spawn_options o;
    o.spawn_method();
    o.dont_initialize();
    o.set_sensitivity(&ev);
    sc_spawn([this] { run(); }, "t800_link_settler", &o);
  }
  void run() {
    if (sc_pending_activity_at_current_time()) {
      next_trigger(SC_ZERO_TIME);  // more of this instant to come
      return;
    }
    if (cpus.size() > 1)
      std::sort(cpus.begin(), cpus.end(), [](Cpu* a, Cpu* b) { return a->cpu_index_ < b->cpu_index_; });
    taking_.swap(cpus);
    for (Cpu* c : taking_) c->take_link_events();
    taking_.clear();
  }
  std::vector<Cpu*> taking_;
};

Cpu::Cpu(sc_module_name name, const std::string& processor_name, const Params& p, LinkEngine* const* engines)
    : sc_module(name),
      cycle_ps_(t800::cycle_ps(p)),
      params_(p),
      pname_(processor_name),
      slice_ps_(p.timeslice_ticks * ps_per_us),
      table_{cycle_table(p, runtime::Memory::on_chip), cycle_table(p, runtime::Memory::external)},
      copy_word_cycles_(t800::copy_word_cycles(p)),
      face_(std::make_unique<Face>(*this)),
      memory_(processor_name, p.on_chip_bytes, p.external_bytes, p.reserved_on_chip_bytes) {
  if (sc_get_time_resolution() != sc_time(1, SC_PS))
    throw std::logic_error("t800: the model needs the SystemC time resolution of 1 ps");
  trace::trace_service::instance().add(busy_sig_);
  for (int i = 0; i < runtime::link_count; ++i) {
    engines_[i] = engines ? engines[i] : nullptr;
    link_out_[i] = std::make_unique<LinkChannel>(pname_ + ".link" + std::to_string(i) + ".out",
                                                 runtime::ChannelKind::link_out, this, i);
    link_in_[i] = std::make_unique<LinkChannel>(pname_ + ".link" + std::to_string(i) + ".in",
                                                runtime::ChannelKind::link_in, this, i);
  }
  qk_.set_quantum_ps(p.quantum_ps);
  qk_.reset();
  next_sync_ps_ = qk_.next_sync_ps();
  limit_ps_ = next_sync_ps_;
  SC_HAS_PROCESS(Cpu);
  SC_THREAD(cpu_thread);  // the CPU starts idle
  // Cache colour of the thread's stack: SystemC maps thread stacks of its default 256 KiB
  // back to back, so the hot top of every CPU's stack had the same address bits up to
  // bit 17 (the same set in every cache level) and 768 CPUs evicted each other's at
  // every resume.  One page more moves each next stack's top to another page colour,
  // and cpu_thread starts its frames a few lines lower (NativeCoroutine::colour_offset).
  set_stack_size(kThreadStackBytes);
  static std::uint32_t cpus = 0;
  stack_colour_ = runtime::NativeCoroutine::colour_offset(cpus++);
  cpu_index_ = static_cast<int>(cpus) - 1;
  LinkSettler::get();  // its method is made during elaboration (after set_stack_size,
                       // which applies to the last process made)
}

Cpu::~Cpu() = default;

runtime::Processor& Cpu::processor() { return *face_; }

// ---- scheduling -------------------------------------------------------------------------

std::uint64_t Cpu::next_slice_tick(std::uint64_t t) const { return (t / slice_ps_ + 1) * slice_ps_; }

void Cpu::recompute_limit() {
  while (!timers_.empty()) {
    const TimerEntry& e = timers_.top();
    if (e.gen == e.proc->gen && (e.proc->wait == Wait::timer || e.proc->wait == Wait::alt)) break;
    timers_.pop();  // stale: its process was woken otherwise
  }
  std::uint64_t lim = next_sync_ps_;
  if (!timers_.empty() && timers_.top().deadline_ps < lim) lim = timers_.top().deadline_ps;
  if (current_ && current_->prio == Priority::low && current_->slice_deadline_ps < lim)
    lim = current_->slice_deadline_ps;
  limit_ps_ = lim;
}

void Cpu::make_ready(Process* p) {
  p->wait = Wait::none;
  p->wait_ch = nullptr;
  ++p->gen;
  if (p->queued) return;
  p->queued = true;
  ready_[static_cast<int>(p->prio)].push_back(p);
}

bool Cpu::any_ready() const { return !ready_[kHigh].empty() || interrupted_ || !ready_[kLow].empty(); }

Process* Cpu::pick(bool& resumed) {
  resumed = false;
  Process* p = nullptr;
  if (!ready_[kHigh].empty()) {
    p = ready_[kHigh].pop_front();
  } else if (interrupted_) {
    p = std::exchange(interrupted_, nullptr);
    resumed = true;
    return p;
  } else if (!ready_[kLow].empty()) {
    p = ready_[kLow].pop_front();
  }
  if (p) p->queued = false;
  return p;
}

void Cpu::end_segment(bool to_timeline) {
  if (!current_) return;
  const std::uint64_t seg = local_ps_ - seg_start_ps_;
  st_.busy_ps += seg;
  current_->busy_ps += seg;
  (current_->prio == Priority::high ? st_.high_ps : st_.low_ps) += seg;
  if (timeline_ && to_timeline) timeline_->add(seg_start_ps_, local_ps_, current_->prio);
}

void Cpu::record_utilisation(std::uint64_t bin_ps) { timeline_ = std::make_unique<UtilisationTimeline>(bin_ps); }

UtilisationTimeline Cpu::utilisation() const {
  if (!timeline_) throw std::logic_error(pname_ + ": utilisation not recorded (record_utilisation before sc_start)");
  UtilisationTimeline u = *timeline_;
  if (current_) u.add(seg_start_ps_, local_ps_, current_->prio);  // the running segment so far
  // Work a rewind moved behind the running process, charged (in the busy times) but not
  // yet resumed: where it will run, right after.
  if (rewind_debt_ && interrupted_) u.add(local_ps_, local_ps_ + rewind_debt_, interrupted_->prio);
  return u;
}

void Cpu::start(Process* next, bool resumed, std::uint32_t sw) {
  rewind_floor_ps_ = local_ps_;
  if (resumed && rewind_debt_) {  // the interrupted process had run ahead this far
    if (timeline_) timeline_->add(local_ps_, local_ps_ + rewind_debt_, next->prio);  // that work, done now
    local_ps_ += rewind_debt_;
    rewind_debt_ = 0;
    resumed_with_debt_ = true;
  }
  current_ = next;
  seg_start_ps_ = local_ps_;
  local_ps_ += sw * cycle_ps_;
  st_.switch_cycles += sw;
  ++st_.context_switches;
  if (next->prio == Priority::low && !resumed)
    next->slice_deadline_ps = next_slice_tick(local_ps_) + (params_.slices_before_deschedule - 1) * slice_ps_;
  recompute_limit();
}

// The CPU sees what the engines readied: a high process readied while a low one ran
// should have pre-empted it then; measure how late that is (the decoupling error).
void Cpu::note_fresh() {
  if (fresh_.empty()) return;
  if (current_ && current_->prio == Priority::low) {
    for (const auto& f : fresh_) {
      if (f.first->prio != Priority::high || f.second >= local_ps_) continue;
      const std::uint64_t late = local_ps_ - f.second;
      ++st_.late_preemptions;
      st_.late_preemption_total_ps += late;
      if (late > st_.late_preemption_max_ps) st_.late_preemption_max_ps = late;
    }
  }
  fresh_.clear();
}

// Called by the running process (on its coroutine): hand the CPU to the next process
// (switching straight to its coroutine) or to idle (back to the CPU thread), until this
// one is resumed.
void Cpu::switch_from(Process* self, SwitchKind kind) {
  note_fresh();
  end_segment();
  if (ready_[kHigh].empty() && (interrupted_ || !ready_[kLow].empty())) see_external_events();
  bool resumed = false;
  Process* next = pick(resumed);
  if (next == self) {  // e.g. made ready again before anyone else was
    current_ = self;
    seg_start_ps_ = local_ps_;
    recompute_limit();
    return;
  }
  if (next) {
    const std::uint32_t sw = kind == SwitchKind::preempt ? params_.preempt_cycles
                             : resumed                   ? params_.resume_cycles
                                                         : params_.switch_cycles;
    start(next, resumed, sw);
  } else {
    current_ = nullptr;
  }
  if (self->wait == Wait::finished) return;  // the coroutine ends
  if (runtime::NativeCoroutine::direct_transfer && current_) {
    running_ = current_;
    self->co->transfer(*current_->co);  // straight on to the next process
  } else {
    self->co->suspend();  // back in cpu_thread, which resumes current_ or idles
  }
}

void Cpu::block(Process* self, Wait w, const runtime::Channel* ch) {
  self->wait = w;
  self->wait_ch = ch;
  switch_from(self, SwitchKind::block);
}

void Cpu::finish(Process* self, std::exception_ptr error) {
  if (error && !failure_) {
    failure_ = error;
    sc_stop();
  }
  ++st_.processes_finished;
  memory_.release_workspace(self->workspace_bytes, self->workspace);
  self->wait = Wait::finished;
  switch_from(self, SwitchKind::block);
}

void Cpu::schedule_point() {
  Process* cur = current_;
  if (!cur || cur->prio != Priority::low) return;
  if (!ready_[kHigh].empty()) {
    interrupted_ = cur;
    ++st_.preemptions;
    switch_from(cur, SwitchKind::preempt);
    return;
  }
  if (local_ps_ >= cur->slice_deadline_ps) {
    if (!ready_[kLow].empty()) {
      ++st_.timeslices;
      make_ready(cur);
      switch_from(cur, SwitchKind::timeslice);
      return;
    }
    cur->slice_deadline_ps = next_slice_tick(local_ps_);
  }
}

bool Cpu::fresh_high() const {
  for (const auto& f : fresh_)
    if (f.first->prio == Priority::high && f.first->wait == Wait::none) return true;
  return false;
}

void Cpu::sync() {
  const bool rewind = params_.rewind_preemption && current_ && current_->prio == Priority::low && !rewind_debt_;
  if (!rewind) {
    const std::uint64_t now = now_sc_ps();
    qk_.set(ps(local_ps_ > now ? local_ps_ - now : 0));
    sched::wait(qk_.get_local_time());  // tlm_quantumkeeper::sync(), through hw/sched
    qk_.reset();  // the next sync point
    next_sync_ps_ = qk_.next_sync_ps();
    return;
  }
  // Wait out the offset, but wake for external events: if one readies a high process
  // before the CPU's local time, wind the clock back to that instant (the low work
  // charged beyond it is a debt paid when the low process resumes).
  for (;;) {
    const std::uint64_t now = now_sc_ps();
    if (local_ps_ <= now) break;
    sched::wait(ps(local_ps_ - now), wakeup_ev_);
    const std::uint64_t t = std::max(now_sc_ps(), rewind_floor_ps_);
    if (t < local_ps_ && fresh_high()) {
      end_segment(false);  // the low process did run up to local_ps_: credit it now
      // On the timeline it ran up to t; the rest runs when it resumes (start()).  A cut
      // before the segment's start falls in the debt of its own last resume.
      if (timeline_) {
        if (t >= seg_start_ps_)
          timeline_->add(seg_start_ps_, t, current_->prio);
        else
          timeline_->remove(t, seg_start_ps_, current_->prio);
      }
      rewind_debt_ = local_ps_ - t;
      local_ps_ = t;
      seg_start_ps_ = t;
      break;
    }
  }
  qk_.reset();
  next_sync_ps_ = qk_.next_sync_ps();
}

void Cpu::release_timers() {
  while (!timers_.empty() && timers_.top().deadline_ps <= local_ps_) {
    const TimerEntry e = timers_.top();
    timers_.pop();
    if (e.gen != e.proc->gen || (e.proc->wait != Wait::timer && e.proc->wait != Wait::alt)) continue;
    make_ready(e.proc);
  }
}

void Cpu::slow_path() {
  if (!current_) return;
  // A quantum boundary; or a low process's timeslice end while ahead: whether another low
  // process is ready may hang on a link event SystemC has not delivered yet.
  if (local_ps_ >= next_sync_ps_ ||
      (current_->prio == Priority::low && local_ps_ >= current_->slice_deadline_ps && local_ps_ > now_sc_ps()))
    sync();
  do {
    note_fresh();
    release_timers();
    schedule_point();  // may pre-empt this process; returns when it runs again
  } while (catch_up_after_debt());
  recompute_limit();
}

// Before a low process is chosen: let SystemC catch up with the CPU, so a high process
// readied by a link event before now (while a high process ran, say) is chosen instead,
// as on the real CPU.  Without it the choice waited for the next quantum sync, and a
// rewind there can go back only to the low process's start: with a 1 ms quantum a
// worker answered a display poll 560 us late.  Stops as soon as a high process is ready.
void Cpu::see_external_events() {
  release_timers();
  while (local_ps_ > now_sc_ps() && ready_[kHigh].empty()) sched::wait(ps(local_ps_ - now_sc_ps()), wakeup_ev_);
}

// A quantum sync brought forward to now, through the slow path, so what the wait lets in
// (a link event readying a high process, a timer) is scheduled as at any sync; repeated
// because a low process pre-empted in it resumes with its debt added back, ahead again.
void Cpu::synchronise() {
  while (current_ && local_ps_ > now_sc_ps()) {
    next_sync_ps_ = local_ps_;
    slow_path();
  }
}

// A process resumed with a rewind debt has had the work it charged beyond the rewind
// added back: it is that far ahead again, and its code has not run on since.  If that
// is more than a quantum, wait it out (an external event inside it pre-empts exactly,
// as in any sync) before the code runs on.  Otherwise each rewind would start from the
// last one's debt, and a low process pre-empted more often than its charges took would
// run ever further ahead of SystemC time, with what it does seen that early (a farm
// worker ran 65 ms ahead, its pixels reaching the display 65 ms before they were
// computed).
bool Cpu::catch_up_after_debt() {
  if (!resumed_with_debt_) return false;
  resumed_with_debt_ = false;
  if (local_ps_ <= now_sc_ps() + params_.quantum_ps) return false;
  sync();
  return true;
}

void Cpu::add_timer(Process* p, std::uint64_t deadline_ps) {
  timers_.push({deadline_ps, timer_seq_++, p, p->gen});
  recompute_limit();
}

// The CPU's only SystemC thread: idle until a process is ready, then resume processes
// until none is (each one picks its successor in switch_from).
void Cpu::cpu_thread() {
  void* colour = alloca(stack_colour_);  // never touched: it only moves the frames below
  asm volatile("" : : "r"(colour) : "memory");
  for (;;) {
    idle();
    while (Process* p = current_) {
      running_ = p;
      p->co->resume();  // p and those it hands the CPU to (switch_from), until one ends or none is ready
      Process* r = running_;
      if (r->co->finished()) {
        std::exception_ptr e = r->co->take_error();  // only sc_unwind_exception gets here
        r->co.reset();                               // free the stack
        if (e) std::rethrow_exception(e);
      }
    }
  }
}

void Cpu::start_of_simulation() { busy_traced_ = trace::trace_service::instance().matches(busy_sig_.name()); }

// Idle from local_ps_ on.  What the CPU sees happens at local_ps_ at the earliest, so an
// event between now and local_ps_ is taken at local_ps_, after all others of that span.
// The catch-up to local_ps_ is waited out only when something needs it: a traced busy
// signal (its edge belongs at local_ps_), a timer due by then, or an event that came
// early.  Otherwise the CPU waits for its wake-up from now, as it would after catching
// up: the same processes become ready in the same order at the same instants, for one
// timed SystemC event less per idle period.
void Cpu::idle() {
  const std::uint64_t from = local_ps_;
  const bool timer_due = !timers_.empty() && timers_.top().deadline_ps <= local_ps_;
  if (local_ps_ > now_sc_ps() && (busy_traced_ || timer_due)) sched::wait(ps(local_ps_ - now_sc_ps()));
  if (busy_traced_) busy_sig_.write(false);
  for (;;) {
    if (now_sc_ps() > local_ps_) local_ps_ = now_sc_ps();
    release_timers();
    if (any_ready()) {
      if (local_ps_ <= now_sc_ps()) break;
      sched::wait(ps(local_ps_ - now_sc_ps()));  // came early: seen at local_ps_, with the rest
      continue;
    }
    recompute_limit();  // drops stale timer entries
    if (!timers_.empty())
      sched::wait(ps(timers_.top().deadline_ps - now_sc_ps()), wakeup_ev_);
    else
      wait(wakeup_ev_);
  }
  st_.idle_ps += local_ps_ - from;
  if (busy_traced_) busy_sig_.write(true);
  fresh_.clear();  // seen as soon as they happened (or when the CPU caught up)
  qk_.reset();
  next_sync_ps_ = qk_.next_sync_ps();
  bool resumed = false;
  Process* next = pick(resumed);
  start(next, resumed, resumed ? params_.resume_cycles : params_.switch_cycles);
}

// ---- external events (link engines) --------------------------------------------------

void Cpu::queue_link_event(int key, void* process) {
  if (link_events_.empty()) {
    LinkSettler& s = LinkSettler::get();
    if (s.cpus.empty()) s.ev.notify(SC_ZERO_TIME);
    s.cpus.push_back(this);
  }
  link_events_.push_back({key, process});
}

void Cpu::link_done(int link, bool out, void* process, std::size_t) {
  queue_link_event(link * 3 + (out ? 1 : 0), process);
}

void Cpu::link_data_arrived(int link) { queue_link_event(link * 3 + 2, nullptr); }

void Cpu::take_link_events() {
  // Stable, by key: an insertion sort, since an instant brings one or two events (the
  // library's stable_sort took a temporary buffer from the heap every time).
  for (std::size_t i = 1; i < link_events_.size(); ++i) {
    const LinkEvent e = link_events_[i];
    std::size_t j = i;
    for (; j > 0 && link_events_[j - 1].key > e.key; --j) link_events_[j] = link_events_[j - 1];
    link_events_[j] = e;
  }
  for (const LinkEvent& e : link_events_) {
    const int link = e.key / 3, kind = e.key % 3;
    Process* p = static_cast<Process*>(e.process);
    if (kind < 2) {
      (kind == 1 ? *link_out_[link] : *link_in_[link]).user = nullptr;
    } else {  // an ALT still waiting on the link's guard
      const LinkChannel& lc = *link_in_[link];
      if (!lc.alter || lc.alter->wait != Wait::alt) continue;
      p = lc.alter;
    }
    make_ready(p);
    fresh_.push_back({p, now_sc_ps()});
  }
  link_events_.clear();
  wakeup_ev_.notify();
}

// ---- processes, channels, memory -------------------------------------------------------

Process* Cpu::spawn(Priority p, std::string name, runtime::ProcessBody body, std::size_t workspace_bytes,
                    bool external) {
  const runtime::Memory where = memory_.place_workspace(workspace_bytes, pname_ + "." + name);
  if (where == runtime::Memory::external) ++st_.external_workspaces;
  procs_.push_back(std::make_unique<Process>(*this, next_id_++, p, std::move(name), std::move(body)));
  Process* raw = procs_.back().get();
  raw->workspace_bytes = workspace_bytes;
  raw->workspace = where;
  raw->table = &table(where);
  raw->co = std::make_unique<runtime::NativeCoroutine>(static_cast<std::size_t>(params_.stack_bytes),
                                                       [raw] { raw->thread_main(); });
  ++st_.processes_spawned;
  make_ready(raw);
  if (sc_start_of_simulation_invoked()) {  // also when paused
    if (external) fresh_.push_back({raw, now_sc_ps()});
    wakeup_ev_.notify(SC_ZERO_TIME);
  }
  return raw;
}

SoftChannel& Cpu::make_channel(std::string name) {
  channels_.push_back(std::make_unique<SoftChannel>(pname_ + "." + name, this));
  return *channels_.back();
}

LinkChannel& Cpu::link(int l, bool out) {
  if (l < 0 || l >= runtime::link_count)
    throw RuntimeError(pname_ + ": link " + std::to_string(l) + " does not exist (a transputer has links 0..3)");
  return out ? *link_out_[l] : *link_in_[l];
}

void Cpu::link_io(Process* self, LinkChannel& lc, void* data, std::size_t n, bool out) {
  if (lc.owner != this) throw RuntimeError(self->name() + ": channel '" + lc.name() + "' belongs to another processor");
  if (out && lc.kind() != runtime::ChannelKind::link_out)
    throw RuntimeError(self->name() + ": output to '" + lc.name() + "', an input link channel");
  if (!out && lc.kind() != runtime::ChannelKind::link_in)
    throw RuntimeError(self->name() + ": input from '" + lc.name() + "', an output link channel");
  if (!engines_[lc.link] || !engines_[lc.link]->bound())
    throw RuntimeError(self->name() + ": '" + lc.name() + "': link " + std::to_string(lc.link) + " is not bound");
  advance(params_.link_cycles);
  st_.comm_cycles += params_.link_cycles;
  if (lc.user) throw RuntimeError(self->name() + ": second process on channel '" + lc.name() + "'");
  if (lc.alter && lc.alter != self)
    throw RuntimeError(self->name() + ": input on channel '" + lc.name() + "' while another process ALTs on it");
  tlm::tlm_generic_payload& t = self->trans;
  t.set_command(out ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
  t.set_address(static_cast<std::uint64_t>(lc.link));
  t.set_data_ptr(static_cast<unsigned char*>(data));
  t.set_data_length(static_cast<unsigned>(n));
  t.set_streaming_width(static_cast<unsigned>(n ? n : 1));
  t.set_byte_enable_ptr(nullptr);
  t.set_dmi_allowed(false);
  t.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  const std::uint64_t now = now_sc_ps();
  sc_time delay = ps(local_ps_ > now ? local_ps_ - now : 0);
  link_socket[lc.link]->b_transport(t, delay);
  if (t.is_response_error())
    throw RuntimeError(self->name() + ": link engine refused the transfer on '" + lc.name() +
                       "': " + t.get_response_string());
  lc.user = self;
  block(self, out ? Wait::link_out : Wait::link_in, &lc);
}

runtime::ProcessorStats Cpu::stats() const {
  runtime::ProcessorStats s = st_;
  if (current_) {  // the running segment so far
    const std::uint64_t seg = local_ps_ - seg_start_ps_;
    s.busy_ps += seg;
    (current_->prio == Priority::high ? s.high_ps : s.low_ps) += seg;
  }
  for (int i = 0; i < runtime::link_count; ++i) {
    if (!engines_[i]) continue;
    const LinkEngine::Counters& c = engines_[i]->counters();
    s.link_messages_out[i] = c.messages_out;
    s.link_bytes_out[i] = c.bytes_out;
    s.link_busy_out_ps[i] = c.busy_out_ps;
    s.link_messages_in[i] = c.messages_in;
    s.link_bytes_in[i] = c.bytes_in;
    s.link_busy_in_ps[i] = c.busy_in_ps;
  }
  return s;
}

std::vector<ProcessTime> Cpu::process_times() const {
  std::vector<ProcessTime> r;
  for (const auto& p : procs_) {
    std::uint64_t b = p->busy_ps;
    if (p.get() == current_) b += local_ps_ - seg_start_ps_;
    r.push_back({p->name(), p->prio, b, p->wait == Wait::finished});
  }
  return r;
}

std::vector<std::string> Cpu::unfinished() const {
  std::vector<std::string> r;
  for (const auto& p : procs_) {
    std::string what;
    switch (p->wait) {
      case Wait::finished: continue;
      case Wait::none: what = p.get() == current_ ? "running" : "ready"; break;
      case Wait::soft_in: case Wait::link_in: what = "in on '" + p->wait_ch->name() + "'"; break;
      case Wait::soft_out: case Wait::link_out: what = "out on '" + p->wait_ch->name() + "'"; break;
      case Wait::alt: what = "ALT"; break;
      case Wait::timer: what = "timer"; break;
    }
    r.push_back(p->name() + ": " + what);
  }
  return r;
}

// ---- Process: the Context a firmware process sees ------------------------------------

Process::Process(Cpu& c, std::uint64_t i, Priority p, std::string n, runtime::ProcessBody b)
    : cpu(c), prio(p), id(i), name_(c.pname() + "." + n), body(std::move(b)) {
  auto* tag = new LinkJobTag;
  tag->process = this;
  trans.set_extension(tag);  // owned (and freed) by the payload
}

runtime::Processor& Process::processor() { return cpu.processor(); }

// The coroutine body; cpu_thread resumes it the first time after start() chose it.
void Process::thread_main() {
  std::exception_ptr err;
  try {
    body(*this);
  } catch (const sc_core::sc_unwind_exception&) {
    throw;  // SystemC kill/reset: must propagate
  } catch (...) {
    err = std::current_exception();
  }
  body = nullptr;
  cpu.finish(this, err);
}

std::uint64_t Process::deadline_ps(runtime::Ticks t) const {
  return prio == Priority::high ? t * ps_per_us : t * ps_per_low_tick;
}

namespace {
SoftChannel& soft(Process& self, runtime::Channel& ch) {
  auto& c = static_cast<SoftChannel&>(ch);
  if (c.owner != &self.cpu)
    throw RuntimeError(self.name() + ": channel '" + ch.name() + "' belongs to another processor");
  return c;
}
[[noreturn]] void mismatch(Process& self, runtime::Channel& ch, std::size_t out_n, std::size_t in_n) {
  throw RuntimeError(self.name() + ": channel '" + ch.name() + "' size mismatch: out " + std::to_string(out_n) +
                     " bytes, in " + std::to_string(in_n) + " bytes");
}
}  // namespace

void Process::out(runtime::Channel& ch, const void* data, std::size_t n) {
  cpu.before_communication();
  if (ch.kind() != runtime::ChannelKind::soft) {
    cpu.link_io(this, static_cast<LinkChannel&>(ch), const_cast<void*>(data), n, true);
    return;
  }
  SoftChannel& c = soft(*this, ch);
  const std::uint32_t instr = cpu.params().chan_cycles;
  cpu.st_.comm_cycles += instr;
  cpu.advance(instr);
  if (c.waiter) {
    if (c.waiter_out) throw RuntimeError(name_ + ": second outputter on channel '" + ch.name() + "'");
    if (c.n != n) mismatch(*this, ch, n, c.n);
    if (n) std::memcpy(c.in_data, data, n);
    Process* w = std::exchange(c.waiter, nullptr);
    ++cpu.st_.soft_messages;
    cpu.st_.soft_bytes += n;
    cpu.make_ready(w);
    const std::uint64_t copy = (n + 3) / 4 * copy_word_cycles(cpu.params());
    cpu.st_.comm_cycles += copy;
    cpu.advance(copy);
    cpu.schedule_point();  // w may be high priority
    return;
  }
  c.waiter = this;
  c.waiter_out = true;
  c.out_data = data;
  c.n = n;
  if (c.alter && c.alter->wait == Wait::alt) cpu.make_ready(c.alter);
  cpu.block(this, Wait::soft_out, &ch);
}

void Process::in(runtime::Channel& ch, void* data, std::size_t n) {
  cpu.before_communication();
  if (ch.kind() != runtime::ChannelKind::soft) {
    cpu.link_io(this, static_cast<LinkChannel&>(ch), data, n, false);
    return;
  }
  SoftChannel& c = soft(*this, ch);
  const std::uint32_t instr = cpu.params().chan_cycles;
  cpu.st_.comm_cycles += instr;
  cpu.advance(instr);
  if (c.waiter) {
    if (!c.waiter_out) throw RuntimeError(name_ + ": second inputter on channel '" + ch.name() + "'");
    if (c.n != n) mismatch(*this, ch, c.n, n);
    if (n) std::memcpy(data, c.out_data, n);
    Process* w = std::exchange(c.waiter, nullptr);
    ++cpu.st_.soft_messages;
    cpu.st_.soft_bytes += n;
    cpu.make_ready(w);
    const std::uint64_t copy = (n + 3) / 4 * copy_word_cycles(cpu.params());
    cpu.st_.comm_cycles += copy;
    cpu.advance(copy);
    cpu.schedule_point();
    return;
  }
  if (c.alter && c.alter != this)
    throw RuntimeError(name_ + ": input on channel '" + ch.name() + "' while another process ALTs on it");
  c.waiter = this;
  c.waiter_out = false;
  c.in_data = data;
  c.n = n;
  cpu.block(this, Wait::soft_in, &ch);
}

std::size_t Process::alt(const runtime::Guard* g, std::size_t n) {
  std::size_t enabled = 0;
  for (std::size_t i = 0; i < n; ++i) enabled += g[i].enabled ? 1 : 0;
  if (!enabled) throw RuntimeError(name_ + ": ALT with no enabled guard (would be STOP)");
  const std::uint64_t cost = cpu.params().alt_cycles + enabled * cpu.params().alt_guard_cycles;
  cpu.st_.comm_cycles += cost;
  cpu.advance(cost);
  cpu.before_communication();
  for (;;) {
    bool have_timeout = false;
    std::uint64_t earliest = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!g[i].enabled) continue;
      switch (g[i].kind) {
        case runtime::Guard::Kind::skip: return i;
        case runtime::Guard::Kind::timeout: {
          const std::uint64_t d = deadline_ps(g[i].after);
          if (cpu.local_ps_ >= d) return i;
          if (!have_timeout || d < earliest) earliest = d;
          have_timeout = true;
          break;
        }
        case runtime::Guard::Kind::input: {
          runtime::Channel& ch = *g[i].channel;
          if (ch.kind() == runtime::ChannelKind::soft) {
            SoftChannel& c = soft(*this, ch);
            if (c.waiter && c.waiter_out) return i;
            if (c.waiter) throw RuntimeError(name_ + ": ALT on channel '" + ch.name() + "' while another process inputs from it");
            if (c.alter && c.alter != this) throw RuntimeError(name_ + ": two processes ALT on channel '" + ch.name() + "'");
          } else {
            auto& lc = static_cast<LinkChannel&>(ch);
            if (lc.owner != &cpu || lc.kind() != runtime::ChannelKind::link_in)
              throw RuntimeError(name_ + ": ALT input guard on '" + ch.name() + "', not an input channel of this processor");
            LinkEngine* e = cpu.engines_[lc.link];
            if (!e || !e->bound()) throw RuntimeError(name_ + ": '" + ch.name() + "': link " + std::to_string(lc.link) + " is not bound");
            if (lc.user) throw RuntimeError(name_ + ": ALT on channel '" + ch.name() + "' while another process inputs from it");
            if (lc.alter && lc.alter != this) throw RuntimeError(name_ + ": two processes ALT on channel '" + ch.name() + "'");
            if (e->input_pending()) return i;
          }
          break;
        }
      }
    }
    auto each_input = [&](auto&& f) {
      for (std::size_t i = 0; i < n; ++i)
        if (g[i].enabled && g[i].kind == runtime::Guard::Kind::input) f(*g[i].channel);
    };
    each_input([&](runtime::Channel& ch) {
      if (ch.kind() == runtime::ChannelKind::soft) {
        static_cast<SoftChannel&>(ch).alter = this;
      } else {
        auto& lc = static_cast<LinkChannel&>(ch);
        lc.alter = this;
        cpu.engines_[lc.link]->arm(true);
      }
    });
    wait = Wait::alt;  // before add_timer: an entry of a non-waiting process is stale
    if (have_timeout) cpu.add_timer(this, earliest);
    cpu.block(this, Wait::alt, nullptr);
    each_input([&](runtime::Channel& ch) {
      if (ch.kind() == runtime::ChannelKind::soft) {
        static_cast<SoftChannel&>(ch).alter = nullptr;
      } else {
        auto& lc = static_cast<LinkChannel&>(ch);
        lc.alter = nullptr;
        cpu.engines_[lc.link]->arm(false);
      }
    });
  }
}

runtime::Ticks Process::timer() {
  cpu.advance(cpu.params().timer_cycles);
  return prio == Priority::high ? cpu.local_ps_ / ps_per_us : cpu.local_ps_ / ps_per_low_tick;
}

void Process::wait_until(runtime::Ticks t) {
  const std::uint64_t d = deadline_ps(t);
  if (cpu.local_ps_ >= d) {
    cpu.advance(cpu.params().timer_cycles);
    return;
  }
  cpu.advance(cpu.params().timer_wait_cycles);
  if (cpu.local_ps_ >= d) return;
  if (cpu.before_communication() && cpu.local_ps_ >= d) return;
  wait = Wait::timer;  // before add_timer: an entry of a non-waiting process is stale
  cpu.add_timer(this, d);
  cpu.block(this, Wait::timer, nullptr);
}

std::uint64_t Process::now_ps() { return cpu.local_ps_; }
// Its segments so far and, running, the one in progress.
std::uint64_t Process::cpu_time_ps() { return busy_ps + (cpu.current() == this ? cpu.running_segment_ps() : 0); }

// The hottest path of a simulated render: one pass, scalar (GCC's vectorised 64-bit
// multiplies are slower here than 11 imuls).
__attribute__((optimize("no-tree-vectorize"))) void Process::charge(const rt::OpCounts& ops) {
  const CycleRow& r = (*table)[precision_];
  runtime::ProcessorStats& s = cpu.st_;
  std::uint64_t total = 0, fpu = 0;
#pragma GCC unroll 16
  for (std::size_t i = 0; i < rt::op_count; ++i) {
    const std::uint64_t n = ops.n[i];
    const std::uint64_t c = n * r[i];
    s.ops.n[i] += n;
    s.op_cycles[i] += c;
    total += c;
    if (on_fpu(i)) fpu += c;
  }
  const std::uint64_t hidden = hidden_cycles(*table, total - fpu, fpu);
  s.overlap_cycles += hidden;
  cpu.advance(total - hidden);
}

void Process::charge_cycles(std::uint64_t cycles) {
  cpu.st_.raw_cycles += cycles;
  cpu.advance(cycles);
}

void Process::synchronise() { cpu.synchronise(); }

void* Process::allocate(std::size_t bytes, runtime::Memory where) { return cpu.memory().allocate(bytes, where); }
void Process::deallocate(void* p) { cpu.memory().deallocate(p); }

void Process::spawn(Priority p, std::string name, runtime::ProcessBody b, std::size_t workspace_bytes) {
  cpu.spawn(p, std::move(name), std::move(b), workspace_bytes);
  if (p == Priority::high && prio == Priority::low) cpu.schedule_point();
}

runtime::Channel& Process::make_channel(std::string name) { return cpu.make_channel(std::move(name)); }
runtime::Channel& Process::link_out(int l) { return cpu.link(l, true); }
runtime::Channel& Process::link_in(int l) { return cpu.link(l, false); }

}  // namespace transray::hw::t800
