#include "runtime/processor_memory.h"

#include <cstdlib>

namespace transray::runtime {

ProcessorMemory::ProcessorMemory(std::string owner, std::uint64_t on_chip_bytes, std::uint64_t external_bytes,
                                 std::uint64_t reserved_bytes)
    : owner_(std::move(owner)) {
  MemoryUsage& on_chip = usage_[static_cast<int>(Memory::on_chip)];
  on_chip.capacity = on_chip_bytes;
  on_chip.used = on_chip.peak = on_chip_bytes < reserved_bytes ? on_chip_bytes : reserved_bytes;
  usage_[static_cast<int>(Memory::external)].capacity = external_bytes;
}

ProcessorMemory::~ProcessorMemory() {
  for (auto& a : allocations_) std::free(a.first);
}

void ProcessorMemory::take(MemoryUsage& u, std::size_t bytes) {
  u.used += bytes;
  if (u.used > u.peak) u.peak = u.used;
}

Memory ProcessorMemory::place_workspace(std::size_t bytes, const std::string& process) {
  for (Memory where : {Memory::on_chip, Memory::external}) {
    MemoryUsage& u = usage_[static_cast<int>(where)];
    if (bytes > u.capacity - u.used) continue;
    take(u, bytes);
    return where;
  }
  const MemoryUsage& on = usage(Memory::on_chip);
  const MemoryUsage& ex = usage(Memory::external);
  throw OutOfMemory(process + ": no room for a workspace of " + std::to_string(bytes) + " bytes: on-chip " +
                    std::to_string(on.used) + " of " + std::to_string(on.capacity) + " and external " +
                    std::to_string(ex.used) + " of " + std::to_string(ex.capacity) + " bytes in use");
}

void ProcessorMemory::release_workspace(std::size_t bytes, Memory where) {
  usage_[static_cast<int>(where)].used -= bytes;
}

void* ProcessorMemory::allocate(std::size_t bytes, Memory where) {
  MemoryUsage& u = usage_[static_cast<int>(where)];
  if (bytes > u.capacity - u.used)
    throw OutOfMemory(owner_ + ": " + (where == Memory::on_chip ? "on-chip" : "external") +
                      " memory exhausted: asked for " + std::to_string(bytes) + " bytes with " +
                      std::to_string(u.used) + " of " + std::to_string(u.capacity) + " in use");
  void* p = std::malloc(bytes ? bytes : 1);
  if (!p) throw OutOfMemory(owner_ + ": host out of memory");
  take(u, bytes);
  allocations_[p] = {bytes, where};
  return p;
}

void ProcessorMemory::deallocate(void* p) {
  if (!p) return;
  auto it = allocations_.find(p);
  if (it == allocations_.end())
    throw RuntimeError(owner_ + ": deallocate of a pointer this processor did not allocate");
  usage_[static_cast<int>(it->second.second)].used -= it->second.first;
  std::free(p);
  allocations_.erase(it);
}

}  // namespace transray::runtime
