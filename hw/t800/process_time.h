#pragma once
// CPU time of one firmware process on a T800 (T800::process_times()); no SystemC here,
// so what reads these (hw/platform/stall_suspects.h) can be tested without it.
#include <cstdint>
#include <string>

#include "runtime/runtime.h"

namespace transray::hw::t800 {

// CPU time of one firmware process, switches into it included.
struct ProcessTime {
  std::string name;
  runtime::Priority priority;
  std::uint64_t busy_ps;
  bool finished;
};

}  // namespace transray::hw::t800
