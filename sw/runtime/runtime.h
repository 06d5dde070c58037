#pragma once
// The transputer programming model the firmware is written against (occam-like).
// Two implementations: runtime/native_machine.h (host, cooperative, for the reference
// run) and hw/t800 (the SystemC/TLM-2.0 T800 model).  Nothing here knows SystemC.
//
// Model, in one paragraph.  A Processor runs processes, each at high or low priority.
// A process is a callable taking its Context; everything a process does (communicate,
// read the clock, wait, ALT, charge CPU time, allocate memory, spawn children) goes
// through that Context.  Channels are unbuffered and synchronising (occam rendezvous):
// out() and in() both block until the partner has arrived and the n bytes have been
// transferred.  A soft channel joins two processes of the same processor (the transfer
// is a memory copy, charged to the processor); a hard channel is one direction of one
// of the processor's four links (the transfer is done by that link's DMA engine over
// the link model while the CPU runs other processes).
//
// Rules the implementations enforce (violations throw runtime::RuntimeError):
//  - one process at each end of a channel at a time (a second writer/reader is an error);
//  - on a soft channel the two sides agree on n (occam's protocol discipline; a mismatch
//    is an error); a hard channel carries a byte stream, as a link does: one output may
//    be taken by several inputs and one input may take several outputs' bytes, each call
//    returning when its own n bytes have moved (and counted as one link message of its
//    end when it does);
//  - a soft channel is used only by processes of the processor that made it;
//  - link_out(i) is only written, link_in(i) only read, i in [0, 4), and it is bound.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "rt/op_counts.h"

namespace transray::runtime {

// ---- basic types -----------------------------------------------------------------------

enum class Priority : std::uint8_t { high = 0, low = 1 };
constexpr const char* priority_name(Priority p) { return p == Priority::high ? "high" : "low"; }

// Single-length (32-bit) or double-length (64-bit) floating point: the T800 FPU's two
// precisions; it prices rt::Op fp_* and real loads/stores (1 word vs 2 words).
enum class Precision : std::uint8_t { single_length = 0, double_length = 1 };
template <class R>
constexpr Precision precision_of() {
  static_assert(std::is_same_v<R, float> || std::is_same_v<R, double>, "R is float or double");
  return std::is_same_v<R, float> ? Precision::single_length : Precision::double_length;
}

// Where an allocation lives: the 4 KB on-chip RAM or the worker's external memory.
enum class Memory : std::uint8_t { on_chip = 0, external = 1 };

// A process's workspace (occam's): the five descriptor words below its workspace
// pointer (Iptr, queue link, ALT/channel pointer, timer link, time) and the scalar
// locals it keeps there; arrays and buffers are vector space, allocated separately.
// A processor places each workspace on-chip while it fits, otherwise in external
// memory; a T800 prices the process's local_load/local_store where it was placed.
constexpr std::size_t word_bytes = 4;
constexpr std::size_t descriptor_bytes = 5 * word_bytes;
// For a process that declares none: the descriptor and eleven words of locals.
constexpr std::size_t default_workspace_bytes = 16 * word_bytes;
// On-chip bytes below MemStart, not for workspaces: link and event channel words,
// timer queue heads and the save area of an interrupted low process.  #80000070 is the
// IMS T400's MemStart (its data sheet); the T800's is taken to be the same, unconfirmed,
// so processors take it as a parameter with this default.
constexpr std::uint64_t default_reserved_on_chip_bytes = 0x70;

// Timer values.  Each priority has its own clock (occam TIMER): high-priority ticks are
// 1 us, low-priority ticks 64 us, both counting from 0 at the start of the run.  The
// transputer's clock register is 32 bits and wraps; this model uses 64 bits (no wrap,
// so plain comparisons are correct).  All Ticks passed to a Context are in the clock of
// the calling process's priority.
using Ticks = std::uint64_t;
constexpr Ticks high_ticks_per_second = 1'000'000;  // 1 us
constexpr Ticks low_ticks_per_second = 15'625;      // 64 us
constexpr Ticks ticks_per_second(Priority p) {
  return p == Priority::high ? high_ticks_per_second : low_ticks_per_second;
}
// A duration in the clock of priority p, truncated, but at least one tick (a poll period
// or a pause must make time pass).
inline Ticks ticks_of(double seconds, Priority p) {
  const double t = seconds * static_cast<double>(ticks_per_second(p));
  return t < 1.0 ? 1 : static_cast<Ticks>(t);
}

constexpr int link_count = 4;  // every transputer has exactly four links

// Misuse of the model (bad channel use, bad link index, ALT with no enabled guard, ...).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// allocate() beyond the processor's memory: the message names processor, memory,
// request, bytes in use and capacity.
class OutOfMemory : public RuntimeError {
 public:
  using RuntimeError::RuntimeError;
};

class Context;
class Processor;
using ProcessBody = std::function<void(Context&)>;

// ---- channels ----------------------------------------------------------------------------

enum class ChannelKind : std::uint8_t { soft, link_out, link_in };

// Handle to a channel; owned by the processor that made it (soft) or by the processor's
// link (hard).  Addresses are stable for the processor's lifetime.
class Channel {
 public:
  virtual ~Channel() = default;
  virtual const std::string& name() const = 0;
  virtual ChannelKind kind() const = 0;
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;

 protected:
  Channel() = default;
};

// ---- alternation ---------------------------------------------------------------------------

// One guard of an ALT.  input: ready when a partner is waiting to output on the channel
// (for a hard channel: when the first byte of a message has arrived at the link).
// timeout: ready once timer() >= after.  skip: always ready.  A disabled guard
// (enabled == false, occam's boolean pre-condition) is never selected.
struct Guard {
  enum class Kind : std::uint8_t { input, timeout, skip };
  Kind kind = Kind::skip;
  Channel* channel = nullptr;
  Ticks after = 0;
  bool enabled = true;

  static Guard input(Channel& ch, bool enabled = true) { return {Kind::input, &ch, 0, enabled}; }
  static Guard timeout(Ticks t, bool enabled = true) { return {Kind::timeout, nullptr, t, enabled}; }
  static Guard skip(bool enabled = true) { return {Kind::skip, nullptr, 0, enabled}; }
};

// ---- the process context ---------------------------------------------------------------

// What a running process may do.  Only the process the Context was given to may call it.
class Context {
 public:
  virtual ~Context() = default;

  // Identity.
  virtual const std::string& name() const = 0;  // "<processor>.<process>"
  virtual Priority priority() const = 0;
  virtual Processor& processor() = 0;

  // Communication (rendezvous): both block until the partner arrives and the n bytes
  // have moved (on a hard channel: until this call's n bytes of the stream have moved).
  // `data` must stay valid until the call returns (it does: the caller is blocked).
  // n == 0 is a pure synchronisation on a soft channel; on a hard one it moves nothing
  // and returns at once (a T800 link engine has nothing to send or wait for).
  virtual void out(Channel& ch, const void* data, std::size_t n) = 0;
  virtual void in(Channel& ch, void* data, std::size_t n) = 0;
  template <class T>
  void out(Channel& ch, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "channel messages are plain bytes");
    out(ch, &v, sizeof(T));
  }
  template <class T>
  void in(Channel& ch, T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "channel messages are plain bytes");
    in(ch, &v, sizeof(T));
  }

  // Alternation.  Blocks until at least one enabled guard is ready and returns the
  // index of the selected one.  Fixed priority rule (occam PRI ALT, which is also what
  // the transputer's ALT instructions do): the ready guard with the LOWEST index wins.
  // An input guard only selects; the process must then call in() on that channel, which
  // completes without waiting for the partner.  At least one guard must be enabled.
  virtual std::size_t alt(const Guard* guards, std::size_t n) = 0;
  std::size_t alt(std::initializer_list<Guard> g) { return alt(g.begin(), g.size()); }

  // Timers (clock of this process's priority; see Ticks).
  virtual Ticks timer() = 0;
  virtual void wait_until(Ticks t) = 0;  // returns once timer() >= t (occam AFTER t-1)
  // The processor's local time in picoseconds (for statistics, not for control).
  virtual std::uint64_t now_ps() = 0;
  // This process's CPU time so far, in picoseconds (statistics, not for control; 0 where
  // the runtime keeps none: natively, time is logical).
  virtual std::uint64_t cpu_time_ps() { return 0; }

  // Cost accounting.  charge() prices every op class with the processor's cycle table
  // at this process's current precision and advances the processor's time by that
  // many cycles; charge_cycles() advances it by raw cycles.  Neither yields unless a
  // scheduling point is due (pre-emption, timeslice, quantum); both are cheap.
  virtual void charge(const rt::OpCounts& ops) = 0;
  virtual void charge_cycles(std::uint64_t cycles) = 0;
  // Before touching state another processor reads or writes without a channel (the
  // control bus's memory-mapped registers): bring the simulation up to this process's
  // time, so the access happens at the instant the process makes it.  A processor that
  // runs ahead of the simulation's shared time (the T800's temporal decoupling) would
  // otherwise make it that much early.  No-op where time is logical (the native runtime).
  virtual void synchronise() {}
  virtual void set_precision(Precision p) = 0;  // per process; default single_length
  virtual Precision precision() const = 0;

  // Memory in the modelled processor: real host storage, accounted against the
  // processor's on-chip (4 KB) or external capacity.  Throws OutOfMemory beyond it.
  // Alignment is alignof(std::max_align_t).  deallocate() returns the bytes.
  virtual void* allocate(std::size_t bytes, Memory where = Memory::external) = 0;
  virtual void deallocate(void* p) = 0;

  // Processes and channels on this processor.  workspace_bytes: the new process's
  // workspace (see word_bytes above); where it was placed decides what its locals cost.
  virtual void spawn(Priority p, std::string name, ProcessBody body, std::size_t workspace_bytes) = 0;
  void spawn(Priority p, std::string name, ProcessBody body) {
    spawn(p, std::move(name), std::move(body), default_workspace_bytes);
  }
  virtual Channel& make_channel(std::string name) = 0;
  virtual Channel& link_out(int link) = 0;
  virtual Channel& link_in(int link) = 0;

 protected:
  Context() = default;
};

// ---- the processor -------------------------------------------------------------------------

struct MemoryUsage {
  std::uint64_t capacity = 0;  // bytes
  std::uint64_t used = 0;
  std::uint64_t peak = 0;
};

// What a processor did.  Native runs tally ops and cycles-as-charged but no time.
struct ProcessorStats {
  rt::OpCounts ops;                         // op counts charged, by class
  std::uint64_t op_cycles[rt::op_count]{};  // cycles charged, by op class (T800 only)
  std::uint64_t overlap_cycles = 0;         // of those, hidden by FPU concurrency (T800)
  std::uint64_t raw_cycles = 0;             // charge_cycles() total
  std::uint64_t comm_cycles = 0;            // in/out/alt instruction and copy cycles
  std::uint64_t switch_cycles = 0;          // context-switch overhead cycles
  std::uint64_t busy_ps = 0;                // CPU running a process (incl. overheads)
  std::uint64_t idle_ps = 0;                // no process ready
  std::uint64_t high_ps = 0;                // CPU running high-priority processes
  std::uint64_t low_ps = 0;                 // CPU running low-priority processes
  std::uint64_t context_switches = 0;       // process changes on the CPU
  std::uint64_t preemptions = 0;            // high pre-empting low
  std::uint64_t timeslices = 0;             // low descheduled at a timeslice end
  std::uint64_t soft_messages = 0, soft_bytes = 0;
  std::uint64_t link_messages_out[link_count]{}, link_bytes_out[link_count]{};
  std::uint64_t link_messages_in[link_count]{}, link_bytes_in[link_count]{};
  std::uint64_t link_busy_out_ps[link_count]{}, link_busy_in_ps[link_count]{};
  std::uint64_t processes_spawned = 0, processes_finished = 0;
  std::uint64_t external_workspaces = 0;    // processes whose workspace did not fit on-chip
  // T800 decoupling error, exposed: a high process readied from outside the CPU (link
  // completion, link data for an ALT) while a low one ran is noticed only at the next
  // sync point or block; these measure how late (bounded by quantum + one charge).
  std::uint64_t late_preemptions = 0, late_preemption_total_ps = 0, late_preemption_max_ps = 0;
};

// A processor as the platform sees it: start processes on it, make channels, reach its
// links, read memory and statistics.  Implementations add their own construction,
// link binding and run control (runtime::NativeMachine; hw::t800::T800).
class Processor {
 public:
  virtual ~Processor() = default;
  virtual const std::string& name() const = 0;
  virtual void spawn(Priority p, std::string name, ProcessBody body, std::size_t workspace_bytes) = 0;
  void spawn(Priority p, std::string name, ProcessBody body) {
    spawn(p, std::move(name), std::move(body), default_workspace_bytes);
  }
  virtual Channel& make_channel(std::string name) = 0;
  virtual Channel& link_out(int link) = 0;
  virtual Channel& link_in(int link) = 0;
  virtual MemoryUsage memory(Memory where) const = 0;
  virtual ProcessorStats stats() const = 0;
  // stats().idle_ps, cheaply: a process may ask it as often as it likes (statistics only;
  // the firmware's span of kernel steps, fw::WorkerStats).  While a process runs, the
  // processor's idle periods so far are all in it.
  virtual std::uint64_t idle_ps() const { return stats().idle_ps; }

 protected:
  Processor() = default;
};

}  // namespace transray::runtime
