#pragma once
// A modelled processor's two memories, the 4 KB on-chip RAM and the external memory:
// their capacities and use, the rule that places process workspaces, and the firmware's
// allocations (real host storage, accounted against the capacity).  Both runtimes (the
// native one and the T800 model) keep one per processor, so the two account memory the
// same way and refuse the same programs.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "runtime/runtime.h"

namespace transray::runtime {

class ProcessorMemory {
 public:
  // `owner` names the processor in errors.  The reserved bytes below MemStart are in use
  // from the start (at most the whole on-chip RAM; none without it).
  ProcessorMemory(std::string owner, std::uint64_t on_chip_bytes, std::uint64_t external_bytes,
                  std::uint64_t reserved_bytes);
  ~ProcessorMemory();  // returns to the host what the firmware did not deallocate
  ProcessorMemory(const ProcessorMemory&) = delete;
  ProcessorMemory& operator=(const ProcessorMemory&) = delete;

  const MemoryUsage& usage(Memory where) const { return usage_[static_cast<int>(where)]; }

  // On-chip if the bytes fit beside what is there, else external.  Throws OutOfMemory
  // naming the process when external memory has no room either.  First fit by bytes, in
  // spawn order (fragmentation is not modelled: occam workspaces are laid out once).
  Memory place_workspace(std::size_t bytes, const std::string& process);
  void release_workspace(std::size_t bytes, Memory where);

  // Context::allocate / deallocate (runtime.h).
  void* allocate(std::size_t bytes, Memory where);
  void deallocate(void* p);

 private:
  void take(MemoryUsage& u, std::size_t bytes);

  std::string owner_;
  MemoryUsage usage_[2];
  std::map<void*, std::pair<std::size_t, Memory>> allocations_;
};

}  // namespace transray::runtime
