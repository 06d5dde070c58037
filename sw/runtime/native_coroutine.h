#pragma once
// A stackful coroutine for the native runtime's cooperative scheduler: each firmware
// process gets its own stack and runs until it blocks.  The stack has a guard page below
// it, so an overflow faults instead of corrupting; stacks are carved from shared arenas
// and reused after their coroutine is destroyed (only touched pages cost memory).
// On x86-64 the switch is a few instructions (callee-saved registers, MXCSR and the x87
// control word) with no system call; swapcontext's signal-mask syscalls made each switch
// cost microseconds in sandboxed containers.  Elsewhere it falls back to ucontext.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <utility>
#if !defined(__x86_64__)
#include <ucontext.h>
#endif

namespace transray::runtime {

class NativeCoroutine {
 public:
  NativeCoroutine(std::size_t stack_bytes, std::function<void()> body);
  ~NativeCoroutine();
  NativeCoroutine(const NativeCoroutine&) = delete;
  NativeCoroutine& operator=(const NativeCoroutine&) = delete;

  // From the scheduler: run the coroutine until it suspends or finishes.
  void resume();
  // From inside the coroutine: back to whoever resumed it.
  void suspend();
  // From inside the coroutine: straight on to `next` (suspended or not started, of the
  // same resumer), which suspends back to whoever resumed this one.  One stack switch
  // instead of suspend() and the resumer's resume(next).  Only where direct_transfer.
  void transfer(NativeCoroutine& next);
#if defined(__x86_64__)
  static constexpr bool direct_transfer = true;
#else
  static constexpr bool direct_transfer = false;
#endif

  bool finished() const { return finished_; }
  bool started() const { return started_; }
  // The exception that ended the body, if any (taken: returns it once).
  std::exception_ptr take_error() { return std::exchange(error_, nullptr); }

  // Where the k-th stack starts below its page-aligned top: 0..63 cache lines, spread
  // by a hash of k.  Stacks are page aligned (and SystemC's thread stacks 256 KiB
  // apart), so without it the hot top of every stack maps to the same cache sets and a
  // machine of thousands of processes evicts them from each other on every switch.
  static std::size_t colour_offset(std::uint32_t k) { return ((k * 2654435761u) >> 26) * 64; }

 private:
  static void entry();
  void run_body();
  static void* take_stack(std::size_t bytes);  // guard page + usable, from the pool
  static void give_stack(void* stack, std::size_t bytes);

#if defined(__x86_64__)
  void* sp_ = nullptr;         // the coroutine's saved stack pointer
  void* caller_sp_ = nullptr;  // the resumer's saved stack pointer
#else
  static void trampoline(unsigned lo, unsigned hi);
  ucontext_t self_{};
  ucontext_t caller_{};
#endif
  void* map_ = nullptr;
  std::size_t map_bytes_ = 0;
  std::function<void()> body_;
  bool finished_ = false;
  bool started_ = false;
  std::exception_ptr error_;
};

}  // namespace transray::runtime
