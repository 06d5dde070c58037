#include "runtime/native_machine.h"

#include <cstring>
#include <deque>
#include <queue>
#include <utility>

#include "runtime/native_coroutine.h"
#include "runtime/processor_memory.h"

namespace transray::runtime {

namespace {

constexpr std::uint64_t us_per_low_tick = 64;

struct NProc;
struct NProcessor;
struct NChannel;

// Rendezvous state of one channel (shared by both ends of a hard channel).
struct Core {
  NProc* waiter = nullptr;  // the process that arrived first
  bool waiter_out = false;
  const void* out_data = nullptr;
  void* in_data = nullptr;
  std::size_t n = 0;
  std::size_t out_total = 0, in_total = 0;  // hard: the waiting call's whole size
  NProc* alter = nullptr;   // a process ALTing with this channel enabled
  NChannel* out_end = nullptr;
  NChannel* in_end = nullptr;
};

struct NChannel final : Channel {
  NChannel(std::string n, ChannelKind k, NProcessor* o, int l) : name_(std::move(n)), kind_(k), owner(o), link(l) {}
  const std::string& name() const override { return name_; }
  ChannelKind kind() const override { return kind_; }
  std::string name_;
  ChannelKind kind_;
  NProcessor* owner;
  int link;             // -1 for soft channels
  Core* core = nullptr;  // soft: own core; hard: set by connect()
  Core own;
};

// Thrown into a blocked process when the machine is destroyed, to unwind its stack.
struct Killed {};

enum class Wait : std::uint8_t { none, in, out, alt, timer };

}  // namespace

class NativeMachine::Impl {
 public:
  explicit Impl(NativeOptions o) : options(o) {}
  NProc* spawn(NProcessor* on, Priority p, std::string name, ProcessBody body, std::size_t workspace_bytes);
  void make_ready(NProc* p);
  void block(NProc* p, Wait w, const NChannel* ch);
  void add_timer(NProc* p, std::uint64_t deadline_us);
  NativeRunResult run();
  std::string describe(const NProc* p) const;

  struct TimerEntry {
    std::uint64_t deadline_us, seq;
    NProc* proc;
    std::uint64_t gen;
    bool operator>(const TimerEntry& o) const {
      return deadline_us != o.deadline_us ? deadline_us > o.deadline_us : seq > o.seq;
    }
  };

  NativeOptions options;
  std::vector<std::unique_ptr<NProcessor>> processors;
  std::vector<std::unique_ptr<Core>> link_cores;
  std::vector<std::unique_ptr<NProc>> procs;
  std::deque<NProc*> ready[2];
  std::priority_queue<TimerEntry, std::vector<TimerEntry>, std::greater<TimerEntry>> timers;
  std::uint64_t timer_seq = 0;
  std::uint64_t clock_us = 0;
  bool destroying = false;
};

namespace {

struct NProcessor final : Processor {
  NProcessor(NativeMachine::Impl* m, std::string n, NativeProcessorConfig c)
      : machine(m),
        name_(std::move(n)),
        config(c),
        memory_(name_, c.on_chip_bytes, c.external_bytes, c.reserved_on_chip_bytes) {
    for (int i = 0; i < link_count; ++i) {
      outs[i] = std::make_unique<NChannel>(name_ + ".link" + std::to_string(i) + ".out", ChannelKind::link_out, this, i);
      ins[i] = std::make_unique<NChannel>(name_ + ".link" + std::to_string(i) + ".in", ChannelKind::link_in, this, i);
    }
  }
  const std::string& name() const override { return name_; }
  using Processor::spawn;
  void spawn(Priority p, std::string name, ProcessBody body, std::size_t workspace_bytes) override {
    machine->spawn(this, p, std::move(name), std::move(body), workspace_bytes);
  }
  Channel& make_channel(std::string name) override {
    channels.push_back(std::make_unique<NChannel>(name_ + "." + name, ChannelKind::soft, this, -1));
    channels.back()->core = &channels.back()->own;
    return *channels.back();
  }
  NChannel& link(int l, bool out) {
    if (l < 0 || l >= link_count)
      throw RuntimeError(name_ + ": link " + std::to_string(l) + " does not exist (a transputer has links 0..3)");
    return out ? *outs[l] : *ins[l];
  }
  Channel& link_out(int l) override { return link(l, true); }
  Channel& link_in(int l) override { return link(l, false); }
  MemoryUsage memory(Memory where) const override { return memory_.usage(where); }
  ProcessorStats stats() const override { return st; }

  NativeMachine::Impl* machine;
  std::string name_;
  NativeProcessorConfig config;
  std::unique_ptr<NChannel> outs[link_count], ins[link_count];
  std::vector<std::unique_ptr<NChannel>> channels;
  ProcessorMemory memory_;
  ProcessorStats st;
};

struct NProc final : Context {
  NProc(NativeMachine::Impl* m, NProcessor* on, Priority p, std::string n, ProcessBody b)
      : machine(m), proc(on), prio(p), name_(on->name() + "." + n),
        co(m->options.stack_bytes, [this, body = std::move(b)] { body(*this); }) {}

  const std::string& name() const override { return name_; }
  Priority priority() const override { return prio; }
  Processor& processor() override { return *proc; }

  Core& core_of(Channel& ch, bool out) {
    auto& c = static_cast<NChannel&>(ch);
    if (c.owner != proc)
      throw RuntimeError(name_ + ": channel '" + c.name() + "' belongs to another processor");
    if (c.kind() == ChannelKind::link_out && !out)
      throw RuntimeError(name_ + ": input from '" + c.name() + "', an output link channel");
    if (c.kind() == ChannelKind::link_in && out)
      throw RuntimeError(name_ + ": output to '" + c.name() + "', an input link channel");
    if (!c.core) throw RuntimeError(name_ + ": '" + c.name() + "' is not connected to another processor");
    return *c.core;
  }
  static void count_out(Core& c, std::size_t n) {
    ProcessorStats& so = c.out_end->owner->st;
    ++so.link_messages_out[c.out_end->link];
    so.link_bytes_out[c.out_end->link] += n;
  }
  static void count_in(Core& c, std::size_t n) {
    ProcessorStats& si = c.in_end->owner->st;
    ++si.link_messages_in[c.in_end->link];
    si.link_bytes_in[c.in_end->link] += n;
  }
  void mismatch(Channel& ch, std::size_t out_n, std::size_t in_n) {
    throw RuntimeError(name_ + ": channel '" + ch.name() + "' size mismatch: out " + std::to_string(out_n) +
                       " bytes, in " + std::to_string(in_n) + " bytes");
  }

  void out(Channel& ch, const void* data, std::size_t n) override {
    Core& c = core_of(ch, true);
    if (c.out_end) return stream_out(c, ch, static_cast<const std::uint8_t*>(data), n);
    if (c.waiter) {
      if (c.waiter_out) throw RuntimeError(name_ + ": second outputter on channel '" + ch.name() + "'");
      if (c.n != n) mismatch(ch, n, c.n);
      if (n) std::memcpy(c.in_data, data, n);
      NProc* w = std::exchange(c.waiter, nullptr);
      ++proc->st.soft_messages;
      proc->st.soft_bytes += n;
      machine->make_ready(w);
      return;
    }
    wait_to_output(c, ch, data, n);
  }

  void in(Channel& ch, void* data, std::size_t n) override {
    Core& c = core_of(ch, false);
    if (c.out_end) return stream_in(c, ch, static_cast<std::uint8_t*>(data), n);
    if (c.waiter) {
      if (!c.waiter_out) throw RuntimeError(name_ + ": second inputter on channel '" + ch.name() + "'");
      if (c.n != n) mismatch(ch, c.n, n);
      if (n) std::memcpy(data, c.out_data, n);
      NProc* w = std::exchange(c.waiter, nullptr);
      ++proc->st.soft_messages;
      proc->st.soft_bytes += n;
      machine->make_ready(w);
      return;
    }
    wait_to_input(c, ch, data, n);
  }

  // The first to arrive waits for its partner (c.n: the bytes it still has to move).
  void wait_to_output(Core& c, Channel& ch, const void* data, std::size_t n) {
    c.waiter = this;
    c.waiter_out = true;
    c.out_data = data;
    c.n = n;
    if (c.alter && c.alter->wait == Wait::alt) machine->make_ready(c.alter);
    machine->block(this, Wait::out, &static_cast<NChannel&>(ch));
  }
  void wait_to_input(Core& c, Channel& ch, void* data, std::size_t n) {
    if (c.alter && c.alter != this)
      throw RuntimeError(name_ + ": input on channel '" + ch.name() + "' while another process ALTs on it");
    c.waiter = this;
    c.waiter_out = false;
    c.in_data = data;
    c.n = n;
    machine->block(this, Wait::in, &static_cast<NChannel&>(ch));
  }

  // A hard channel carries a byte stream, as a link does: an output's bytes may go to
  // several inputs and an input may take the bytes of several outputs (each returns when
  // all of its own bytes have moved).  The waiter's c.n is what it still has to move.
  // Each call is counted as one link message of its end when it completes.
  void stream_out(Core& c, Channel& ch, const std::uint8_t* data, std::size_t n) {
    if (c.waiter && c.waiter_out) throw RuntimeError(name_ + ": second outputter on channel '" + ch.name() + "'");
    if (n == 0) return count_out(c, 0);  // nothing to move: done at once, as on a T800 link
    const std::size_t total = n;
    if (c.waiter) {  // an input is waiting for c.n more bytes
      const std::size_t k = n < c.n ? n : c.n;
      if (k) std::memcpy(c.in_data, data, k);
      data += k;
      n -= k;
      c.in_data = static_cast<std::uint8_t*>(c.in_data) + k;
      c.n -= k;
      if (c.n == 0) {
        count_in(c, std::exchange(c.in_total, 0));
        machine->make_ready(std::exchange(c.waiter, nullptr));
      }
      if (n == 0) return count_out(c, total);
    }
    c.out_total = total;
    wait_to_output(c, ch, data, n);
  }

  void stream_in(Core& c, Channel& ch, std::uint8_t* data, std::size_t n) {
    if (c.waiter && !c.waiter_out) throw RuntimeError(name_ + ": second inputter on channel '" + ch.name() + "'");
    if (n == 0) return count_in(c, 0);
    const std::size_t total = n;
    if (c.waiter) {  // an output is waiting with c.n bytes left
      const std::size_t k = n < c.n ? n : c.n;
      if (k) std::memcpy(data, c.out_data, k);
      data += k;
      n -= k;
      c.out_data = static_cast<const std::uint8_t*>(c.out_data) + k;
      c.n -= k;
      if (c.n == 0) {
        count_out(c, std::exchange(c.out_total, 0));
        machine->make_ready(std::exchange(c.waiter, nullptr));
      }
      if (n == 0) return count_in(c, total);
    }
    c.in_total = total;
    wait_to_input(c, ch, data, n);
  }

  std::uint64_t deadline_us(Ticks t) const { return prio == Priority::high ? t : t * us_per_low_tick; }

  std::size_t alt(const Guard* g, std::size_t n) override {
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) any |= g[i].enabled;
    if (!any) throw RuntimeError(name_ + ": ALT with no enabled guard (would be STOP)");
    for (;;) {
      bool have_timeout = false;
      std::uint64_t earliest = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!g[i].enabled) continue;
        switch (g[i].kind) {
          case Guard::Kind::skip: return i;
          case Guard::Kind::timeout: {
            const std::uint64_t d = deadline_us(g[i].after);
            if (machine->clock_us >= d) return i;
            if (!have_timeout || d < earliest) earliest = d;
            have_timeout = true;
            break;
          }
          case Guard::Kind::input: {
            Core& c = core_of(*g[i].channel, false);
            if (c.waiter && c.waiter_out) return i;
            if (c.waiter) throw RuntimeError(name_ + ": ALT on channel '" + g[i].channel->name() + "' while another process inputs from it");
            if (c.alter && c.alter != this) throw RuntimeError(name_ + ": two processes ALT on channel '" + g[i].channel->name() + "'");
            break;
          }
        }
      }
      for (std::size_t i = 0; i < n; ++i)
        if (g[i].enabled && g[i].kind == Guard::Kind::input) core_of(*g[i].channel, false).alter = this;
      if (have_timeout) machine->add_timer(this, earliest);
      try {
        machine->block(this, Wait::alt, nullptr);
      } catch (...) {
        for (std::size_t i = 0; i < n; ++i)
          if (g[i].enabled && g[i].kind == Guard::Kind::input) static_cast<NChannel*>(g[i].channel)->core->alter = nullptr;
        throw;
      }
      for (std::size_t i = 0; i < n; ++i)
        if (g[i].enabled && g[i].kind == Guard::Kind::input) core_of(*g[i].channel, false).alter = nullptr;
    }
  }

  Ticks timer() override { return prio == Priority::high ? machine->clock_us : machine->clock_us / us_per_low_tick; }
  void wait_until(Ticks t) override {
    const std::uint64_t d = deadline_us(t);
    if (machine->clock_us >= d) return;
    machine->add_timer(this, d);
    machine->block(this, Wait::timer, nullptr);
  }
  std::uint64_t now_ps() override { return machine->clock_us * 1'000'000; }

  void charge(const rt::OpCounts& ops) override { proc->st.ops += ops; }
  void charge_cycles(std::uint64_t cycles) override { proc->st.raw_cycles += cycles; }
  void set_precision(Precision p) override { precision_ = p; }
  Precision precision() const override { return precision_; }

  void* allocate(std::size_t bytes, Memory where) override { return proc->memory_.allocate(bytes, where); }
  void deallocate(void* p) override { proc->memory_.deallocate(p); }

  using Context::spawn;
  void spawn(Priority p, std::string name, ProcessBody body, std::size_t workspace_bytes) override {
    machine->spawn(proc, p, std::move(name), std::move(body), workspace_bytes);
  }
  Channel& make_channel(std::string name) override { return proc->make_channel(std::move(name)); }
  Channel& link_out(int l) override { return proc->link_out(l); }
  Channel& link_in(int l) override { return proc->link_in(l); }

  NativeMachine::Impl* machine;
  NProcessor* proc;
  Priority prio;
  std::string name_;
  NativeCoroutine co;
  Precision precision_ = Precision::single_length;
  Wait wait = Wait::none;
  bool queued = false;
  const NChannel* wait_ch = nullptr;
  std::uint64_t wait_gen = 0;
  bool killed = false;
  std::pair<std::size_t, Memory> workspace{0, Memory::external};  // bytes, where placed
};

}  // namespace

NProc* NativeMachine::Impl::spawn(NProcessor* on, Priority p, std::string name, ProcessBody body,
                                  std::size_t workspace_bytes) {
  const Memory where = on->memory_.place_workspace(workspace_bytes, on->name() + "." + name);
  if (where == Memory::external) ++on->st.external_workspaces;
  procs.push_back(std::make_unique<NProc>(this, on, p, std::move(name), std::move(body)));
  ++on->st.processes_spawned;
  NProc* np = procs.back().get();
  np->workspace = {workspace_bytes, where};
  make_ready(np);
  return np;
}

void NativeMachine::Impl::make_ready(NProc* p) {
  p->wait = Wait::none;
  p->wait_ch = nullptr;
  ++p->wait_gen;  // any timer entry of the old wait is stale now
  if (p->queued) return;
  p->queued = true;
  ready[static_cast<int>(p->prio)].push_back(p);
}

void NativeMachine::Impl::block(NProc* p, Wait w, const NChannel* ch) {
  if (p->killed) throw Killed{};
  p->wait = w;
  p->wait_ch = ch;
  p->co.suspend();
  if (p->killed) throw Killed{};
}

void NativeMachine::Impl::add_timer(NProc* p, std::uint64_t deadline_us) {
  timers.push({deadline_us, timer_seq++, p, p->wait_gen});
}

std::string NativeMachine::Impl::describe(const NProc* p) const {
  switch (p->wait) {
    case Wait::in: return p->name() + ": in on '" + p->wait_ch->name() + "'";
    case Wait::out: return p->name() + ": out on '" + p->wait_ch->name() + "'";
    case Wait::alt: return p->name() + ": ALT";
    case Wait::timer: return p->name() + ": timer";
    case Wait::none: break;
  }
  return p->name() + ": ready";
}

NativeRunResult NativeMachine::Impl::run() {
  bool timed_out = false;
  for (;;) {
    NProc* p = nullptr;
    for (auto& q : ready) {
      if (!q.empty()) {
        p = q.front();
        q.pop_front();
        break;
      }
    }
    if (!p) {
      // Nothing ready: move the clock to the earliest live timer deadline.
      bool woke = false;
      while (!timers.empty()) {
        TimerEntry e = timers.top();
        if (e.gen != e.proc->wait_gen || (e.proc->wait != Wait::timer && e.proc->wait != Wait::alt)) {
          timers.pop();
          continue;
        }
        if (woke && e.deadline_us > clock_us) break;
        if (options.time_limit_us && e.deadline_us > options.time_limit_us) {
          timed_out = !woke;  // with processes woken now, they run first; then it stops here
          break;
        }
        timers.pop();
        if (e.deadline_us > clock_us) clock_us = e.deadline_us;
        make_ready(e.proc);
        woke = true;
      }
      if (!woke) break;
      continue;
    }
    p->queued = false;
    p->co.resume();
    if (p->co.finished()) {
      ++p->proc->st.processes_finished;
      p->proc->memory_.release_workspace(p->workspace.first, p->workspace.second);
      if (auto e = p->co.take_error()) {
        try {
          std::rethrow_exception(e);
        } catch (const Killed&) {
        }
      }
    }
  }
  NativeRunResult r;
  r.high_ticks = clock_us;
  r.timed_out = timed_out;
  r.finished = true;
  for (auto& p : procs) {
    if (!p->co.finished()) {
      r.finished = false;
      r.blocked.push_back(describe(p.get()));
    }
  }
  return r;
}

NativeMachine::NativeMachine(NativeOptions options) : impl_(std::make_unique<Impl>(options)) {}

NativeMachine::~NativeMachine() {
  // Unwind every blocked process so the objects on its stack are destroyed.
  impl_->destroying = true;
  for (auto& p : impl_->procs) {
    for (int tries = 0; tries < 16 && p->co.started() && !p->co.finished(); ++tries) {
      p->killed = true;
      p->co.resume();
      p->co.take_error();
    }
  }
  impl_->procs.clear();
}

Processor& NativeMachine::add_processor(std::string name, NativeProcessorConfig config) {
  for (auto& p : impl_->processors)
    if (p->name() == name) throw RuntimeError("native machine: processor '" + name + "' added twice");
  impl_->processors.push_back(std::make_unique<NProcessor>(impl_.get(), std::move(name), config));
  return *impl_->processors.back();
}

void NativeMachine::connect(Processor& a, int link_a, Processor& b, int link_b) {
  auto* pa = dynamic_cast<NProcessor*>(&a);
  auto* pb = dynamic_cast<NProcessor*>(&b);
  if (!pa || !pb || pa->machine != impl_.get() || pb->machine != impl_.get())
    throw RuntimeError("native machine: connect() of a processor from another machine");
  NChannel& ao = pa->link(link_a, true);
  NChannel& ai = pa->link(link_a, false);
  NChannel& bo = pb->link(link_b, true);
  NChannel& bi = pb->link(link_b, false);
  if (&ao == &bo) throw RuntimeError("native machine: link " + std::to_string(link_a) + " of " + a.name() + " connected to itself");
  if (ao.core || bo.core)
    throw RuntimeError("native machine: link " + std::to_string(ao.core ? link_a : link_b) + " of " +
                       (ao.core ? a.name() : b.name()) + " is already connected");
  auto mk = [&](NChannel& o, NChannel& i) {
    impl_->link_cores.push_back(std::make_unique<Core>());
    Core* c = impl_->link_cores.back().get();
    c->out_end = &o;
    c->in_end = &i;
    o.core = i.core = c;
  };
  mk(ao, bi);
  mk(bo, ai);
}

void NativeMachine::disconnect(Processor& a, int link_a) {
  auto* pa = dynamic_cast<NProcessor*>(&a);
  if (!pa || pa->machine != impl_.get()) throw RuntimeError("native machine: disconnect() of a processor from another machine");
  NChannel& ao = pa->link(link_a, true);
  NChannel& ai = pa->link(link_a, false);
  if (!ao.core || !ai.core)
    throw RuntimeError("native machine: link " + std::to_string(link_a) + " of " + a.name() + " is not connected");
  Core* cores[2] = {ao.core, ai.core};
  for (Core* c : cores)
    if (c->waiter || c->alter)
      throw RuntimeError("native machine: link " + std::to_string(link_a) + " of " + a.name() +
                         " disconnected while a process waits on it");
  for (Core* c : cores) c->out_end->core = c->in_end->core = nullptr;
}

NativeRunResult NativeMachine::run() { return impl_->run(); }

Ticks NativeMachine::high_ticks() const { return impl_->clock_us; }

}  // namespace transray::runtime
