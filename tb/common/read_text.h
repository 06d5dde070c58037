#pragma once
// A whole text file (a VCD the test wrote, say) as one string; empty if it cannot be read.
#include <cstdio>
#include <string>

namespace transray::tb {
inline std::string read_text(const std::string& path) {
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
  }
  return text;
}
}  // namespace transray::tb
