#include "platform/host_memory.h"

#include <sys/resource.h>

#include <fstream>
#include <sstream>
#include <string>

namespace transray::hw::platform {

std::uint64_t proportional_set_bytes() {
  std::ifstream in("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("Pss:", 0) != 0) continue;
    std::istringstream fields(line.substr(4));
    std::uint64_t kb = 0;
    return fields >> kb ? kb * 1024 : 0;
  }
  return 0;
}

std::uint64_t peak_resident_bytes() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024;  // kilobytes on Linux
}

}  // namespace transray::hw::platform
