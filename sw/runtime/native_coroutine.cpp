#include "runtime/native_coroutine.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

namespace transray::runtime {

NativeCoroutine::NativeCoroutine(std::size_t stack_bytes, std::function<void()> body)
    : body_(std::move(body)) {
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  const std::size_t usable = (stack_bytes + page - 1) / page * page;
  map_bytes_ = usable + page;  // + guard page at the low end (stacks grow down)
  map_ = mmap(nullptr, map_bytes_, PROT_READ | PROT_WRITE,
              MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    throw std::runtime_error("native runtime: cannot map a " + std::to_string(map_bytes_) +
                             "-byte process stack");
  }
  mprotect(map_, page, PROT_NONE);
  if (getcontext(&self_) != 0) throw std::runtime_error("native runtime: getcontext failed");
  self_.uc_stack.ss_sp = static_cast<char*>(map_) + page;
  self_.uc_stack.ss_size = usable;
  self_.uc_link = nullptr;  // the body never returns through uc_link (see run_body)
  const auto p = reinterpret_cast<std::uintptr_t>(this);
  makecontext(&self_, reinterpret_cast<void (*)()>(&NativeCoroutine::trampoline), 2,
              static_cast<unsigned>(p & 0xffffffffu), static_cast<unsigned>(p >> 32));
}

NativeCoroutine::~NativeCoroutine() {
  if (map_) munmap(map_, map_bytes_);
}

void NativeCoroutine::trampoline(unsigned lo, unsigned hi) {
  const auto p = (static_cast<std::uintptr_t>(hi) << 32) | lo;
  reinterpret_cast<NativeCoroutine*>(p)->run_body();
}

void NativeCoroutine::run_body() {
  try {
    body_();
  } catch (...) {
    error_ = std::current_exception();
  }
  body_ = nullptr;  // release captures while we still have a stack to run on
  finished_ = true;
  setcontext(&caller_);
}

void NativeCoroutine::resume() {
  if (finished_) return;
  started_ = true;
  swapcontext(&caller_, &self_);
}

void NativeCoroutine::suspend() { swapcontext(&self_, &caller_); }

}  // namespace transray::runtime
