#pragma once
// Native implementation of runtime.h: a whole machine of processors run on the host by
// one cooperative scheduler (one host thread, a coroutine per process).  Used to run
// firmware as the reference and to test it without SystemC.
//
// Semantics: rendezvous, ALT (lowest ready index wins) and spawn as in runtime.h.
// Time is logical: computation takes no time (charges are tallied, not slept); the
// clock (1 us resolution) only moves when no process anywhere is ready, jumping to the
// earliest timer deadline.  Scheduling is deterministic: ready high-priority processes
// run before low-priority ones, each queue FIFO, a process runs until it blocks.  A
// process that spins on timer() without waiting never lets time move (don't).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/runtime.h"

namespace transray::runtime {

struct NativeProcessorConfig {
  std::uint64_t on_chip_bytes = 4096;            // T800 on-chip RAM
  std::uint64_t external_bytes = 4u << 20;       // external memory
  std::uint64_t reserved_on_chip_bytes = default_reserved_on_chip_bytes;  // below MemStart
};

struct NativeOptions {
  std::size_t stack_bytes = 1u << 20;  // per process (lazily committed, guard page)
  // run() stops instead of moving the clock past this (0: never), so firmware that never
  // ends but keeps polling (a livelock in logical time) stops with what is still blocked.
  Ticks time_limit_us = 0;
};

struct NativeRunResult {
  bool finished = false;              // every process has ended
  bool timed_out = false;             // stopped at NativeOptions::time_limit_us
  std::vector<std::string> blocked;   // processes still waiting: "name: what on what"
  Ticks high_ticks = 0;               // logical clock at the end (us)
};

class NativeMachine {
 public:
  explicit NativeMachine(NativeOptions options = {});
  ~NativeMachine();  // unwinds processes still blocked (their destructors run)
  NativeMachine(const NativeMachine&) = delete;
  NativeMachine& operator=(const NativeMachine&) = delete;

  Processor& add_processor(std::string name, NativeProcessorConfig config = {});
  // Wire link `link_a` of `a` to link `link_b` of `b` (both directions): a.link_out(la)
  // talks to b.link_in(lb) and b.link_out(lb) to a.link_in(la).  Each link once.
  void connect(Processor& a, int link_a, Processor& b, int link_b);
  // Undoes connect() of a's link `link_a` (both directions, and the peer's end), so both
  // ends may be connected anew: a switch (the firmware's native LBU crossbar).  Refused
  // while a process waits on either direction.  connect() may also be called while the
  // machine runs.
  void disconnect(Processor& a, int link_a);

  // Runs until no process can proceed (all ended, or the rest blocked with no timer
  // pending) or the time limit.  A process's uncaught exception stops the run and is
  // rethrown here.
  // May be called again after spawning more processes.
  NativeRunResult run();

  Ticks high_ticks() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace transray::runtime
