#include "runtime/native_coroutine.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>
#include <stdexcept>
#include <string>
#include <utility>

#if defined(__x86_64__)
// void transray_runtime_switch(void** save_sp, void* load_sp): push the callee-saved
// state on the current stack, save rsp, load the other stack, pop its state, return
// into it.  Frame (from the saved sp up): x87 CW, MXCSR, r15, r14, r13, r12, rbx, rbp, rip.
extern "C" void transray_runtime_switch(void** save_sp, void* load_sp);
asm(R"(
  .text
  .globl transray_runtime_switch
  .type transray_runtime_switch, @function
transray_runtime_switch:
  pushq %rbp
  pushq %rbx
  pushq %r12
  pushq %r13
  pushq %r14
  pushq %r15
  subq $16, %rsp
  stmxcsr 8(%rsp)
  fnstcw (%rsp)
  movq %rsp, (%rdi)
  movq %rsi, %rsp
  fldcw (%rsp)
  ldmxcsr 8(%rsp)
  addq $16, %rsp
  popq %r15
  popq %r14
  popq %r13
  popq %r12
  popq %rbx
  popq %rbp
  ret
  .size transray_runtime_switch, .-transray_runtime_switch
  .section .note.GNU-stack,"",@progbits
  .text
)");
#endif

namespace transray::runtime {

namespace {
thread_local NativeCoroutine* starting = nullptr;  // handed to entry() on first switch

std::size_t page_bytes() {
  static const std::size_t p = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return p;
}

// Stacks come from arenas of kArena stacks of one size (one mapping, a guard page below
// each stack) and go back to a free list of their size when a coroutine ends, for the
// next one: a machine of 768 transputers makes some 7 000 coroutines, and a mapping plus
// a guard change for each was a system call pair per process at set-up (and an unmap at
// the end).  Only touched pages cost memory (MAP_NORESERVE), so a reused stack keeps
// what its previous coroutine touched and a fresh one costs the pages it uses.
constexpr std::size_t kArena = 32;
struct StackPool {
  std::mutex m;
  std::map<std::size_t, std::vector<void*>> free;  // by mapping size (guard + usable)
};
StackPool& pool() {
  static StackPool* p = new StackPool;  // never destroyed: coroutines may outlive statics
  return *p;
}
}  // namespace

void* NativeCoroutine::take_stack(std::size_t bytes) {
  StackPool& p = pool();
  std::lock_guard<std::mutex> lock(p.m);
  std::vector<void*>& f = p.free[bytes];
  if (f.empty()) {
    void* a = mmap(nullptr, bytes * kArena, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE,
                   -1, 0);
    if (a == MAP_FAILED)
      throw std::runtime_error("native runtime: cannot map " + std::to_string(kArena) + " process stacks of " +
                               std::to_string(bytes) + " bytes");
    for (std::size_t i = kArena; i-- > 0;) {
      char* s = static_cast<char*>(a) + i * bytes;
      if (mprotect(s, page_bytes(), PROT_NONE) != 0)
        throw std::runtime_error("native runtime: cannot protect a process stack's guard page");
      f.push_back(s);
    }
  }
  void* s = f.back();
  f.pop_back();
  return s;
}

void NativeCoroutine::give_stack(void* stack, std::size_t bytes) {
  StackPool& p = pool();
  std::lock_guard<std::mutex> lock(p.m);
  p.free[bytes].push_back(stack);
}

NativeCoroutine::NativeCoroutine(std::size_t stack_bytes, std::function<void()> body)
    : body_(std::move(body)) {
  const std::size_t page = page_bytes();
  const std::size_t usable = (stack_bytes + page - 1) / page * page;
  map_bytes_ = usable + page;  // + guard page at the low end (stacks grow down)
  map_ = take_stack(map_bytes_);
  char* top = static_cast<char*>(map_) + map_bytes_;
#if defined(__x86_64__)
  // Initial frame for transray_runtime_switch: default x87 CW and MXCSR, zero
  // registers, return address entry().  sp % 16 == 0 so that entry() starts with
  // rsp % 16 == 8, as after a call.
  // Below a cache colour offset (colour_offset; at most a quarter of the stack).
  static std::atomic<std::uint32_t> made{0};
  const std::size_t colour =
      std::min(colour_offset(made.fetch_add(1, std::memory_order_relaxed)), usable / 4 / 64 * 64);
  auto* frame = reinterpret_cast<std::uint64_t*>(top - colour - 96);
  std::memset(frame, 0, 96);
  frame[0] = 0x037F;  // x87 control word (low 16 bits)
  frame[1] = 0x1F80;  // MXCSR (low 32 bits)
  frame[8] = reinterpret_cast<std::uint64_t>(&NativeCoroutine::entry);
  sp_ = frame;
#else
  if (getcontext(&self_) != 0) throw std::runtime_error("native runtime: getcontext failed");
  self_.uc_stack.ss_sp = static_cast<char*>(map_) + page;
  self_.uc_stack.ss_size = usable;
  self_.uc_link = nullptr;
  const auto p = reinterpret_cast<std::uintptr_t>(this);
  makecontext(&self_, reinterpret_cast<void (*)()>(&NativeCoroutine::trampoline), 2,
              static_cast<unsigned>(p & 0xffffffffu), static_cast<unsigned>(p >> 32));
  (void)top;
#endif
}

NativeCoroutine::~NativeCoroutine() {
  if (map_) give_stack(map_, map_bytes_);
}

void NativeCoroutine::entry() { starting->run_body(); }

#if !defined(__x86_64__)
void NativeCoroutine::trampoline(unsigned lo, unsigned hi) {
  const auto p = (static_cast<std::uintptr_t>(hi) << 32) | lo;
  reinterpret_cast<NativeCoroutine*>(p)->run_body();
}
#endif

void NativeCoroutine::run_body() {
  try {
    body_();
  } catch (...) {
    error_ = std::current_exception();
  }
  body_ = nullptr;  // release captures while we still have a stack to run on
  finished_ = true;
#if defined(__x86_64__)
  void* dead = nullptr;
  transray_runtime_switch(&dead, caller_sp_);  // never comes back
#else
  setcontext(&caller_);
#endif
}

void NativeCoroutine::resume() {
  if (finished_) return;
  started_ = true;
#if defined(__x86_64__)
  starting = this;
  transray_runtime_switch(&caller_sp_, sp_);
#else
  swapcontext(&caller_, &self_);
#endif
}

void NativeCoroutine::transfer(NativeCoroutine& next) {
#if defined(__x86_64__)
  next.caller_sp_ = caller_sp_;
  next.started_ = true;
  starting = &next;
  transray_runtime_switch(&sp_, next.sp_);
#else
  (void)next;
  throw std::logic_error("NativeCoroutine::transfer: not on this architecture (direct_transfer)");
#endif
}

void NativeCoroutine::suspend() {
#if defined(__x86_64__)
  transray_runtime_switch(&sp_, caller_sp_);
#else
  swapcontext(&self_, &caller_);
#endif
}

}  // namespace transray::runtime
