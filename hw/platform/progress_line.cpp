#include "platform/progress_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace transray::hw::platform {

std::string clock_text(double seconds) {
  const auto s = static_cast<std::uint64_t>(seconds > 0 && std::isfinite(seconds) ? seconds : 0);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%llu:%02llu:%02llu", static_cast<unsigned long long>(s / 3600),
                  static_cast<unsigned long long>(s / 60 % 60), static_cast<unsigned long long>(s % 60));
  else
    std::snprintf(buf, sizeof buf, "%llu:%02llu", static_cast<unsigned long long>(s / 60),
                  static_cast<unsigned long long>(s % 60));
  return buf;
}

std::string progress_line(std::uint64_t finished, std::uint64_t pixels, double simulated_seconds, double host_seconds) {
  constexpr int width = 30;
  const int filled = pixels ? static_cast<int>(width * std::min(finished, pixels) / pixels) : width;
  char head[160];
  std::snprintf(head, sizeof head, "[%s%s] %9.3f ms simulated, %llu/%llu pixels, host %s",
                std::string(static_cast<std::size_t>(filled), '#').c_str(),
                std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), simulated_seconds * 1e3,
                static_cast<unsigned long long>(finished), static_cast<unsigned long long>(pixels),
                clock_text(host_seconds).c_str());
  std::string line = head;
  if (finished < pixels && finished * 100 >= pixels && host_seconds >= 2.0)  // so finished > 0
    line += ", about " + clock_text(host_seconds * static_cast<double>(pixels - finished) / static_cast<double>(finished)) + " left";
  return line;
}

}  // namespace transray::hw::platform
