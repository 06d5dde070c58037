#pragma once
// What the machine's SVG pictures share (timeline.h, network_map.h): numbers as SVG text
// and one colour scale, white (0, idle) to dark blue (1, busy all the time), so a share
// reads the same in every picture.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>

namespace transray::hw::platform::svg {

inline std::string fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

inline void heat_rgb(double share, std::uint8_t* px) {
  const double f = std::clamp(share, 0.0, 1.0);
  px[0] = static_cast<std::uint8_t>(255 - f * 235 + 0.5);
  px[1] = static_cast<std::uint8_t>(255 - f * 185 + 0.5);
  px[2] = static_cast<std::uint8_t>(255 - f * 95 + 0.5);
}

inline std::string heat_hex(double share) {
  std::uint8_t px[3];
  heat_rgb(share, px);
  char b[16];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", px[0], px[1], px[2]);
  return b;
}

}  // namespace transray::hw::platform::svg
