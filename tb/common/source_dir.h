#pragma once
// Where the checkout is, so tests find scenes/ and ../shared/scenes/spd whatever the
// working directory.  CTest sets TRANSRAY_SOURCE_DIR; a bare run falls back to ".".
#include <cstdlib>
#include <string>

namespace transray::tb {
inline std::string source_dir() {
  const char* d = std::getenv("TRANSRAY_SOURCE_DIR");
  return d ? d : ".";
}
inline std::string spd_dir() { return source_dir() + "/../shared/scenes/spd"; }
inline std::string scenes_dir() { return source_dir() + "/scenes"; }
}  // namespace transray::tb
