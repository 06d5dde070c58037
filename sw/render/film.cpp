#include "render/film.h"

#include <algorithm>

namespace transray::render {

std::vector<double> Film::resolve_linear() const {
  const int w = layout_.width, h = layout_.height;
  std::vector<double> out(static_cast<std::size_t>(w) * h * 3);
  auto put = [&](std::size_t px, const FixedRgb& s, double n) {
    // Sums are exact integers; one division each, done the same way by every driver.
    out[3 * px + 0] = static_cast<double>(s.r) / (fixed_one * n);
    out[3 * px + 1] = static_cast<double>(s.g) / (fixed_one * n);
    out[3 * px + 2] = static_cast<double>(s.b) / (fixed_one * n);
  };
  if (!layout_.corners) {
    for (std::size_t i = 0; i < static_cast<std::size_t>(w) * h; ++i) put(i, slots_[i], layout_.spp);
  } else {
    const std::size_t sw = layout_.slot_width();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        FixedRgb s = slots_[y * sw + x];
        s += slots_[y * sw + x + 1];
        s += slots_[(y + 1) * sw + x];
        s += slots_[(y + 1) * sw + x + 1];
        put(static_cast<std::size_t>(y) * w + x, s, 4);
      }
  }
  return out;
}

std::vector<std::uint8_t> Film::resolve_rgb8() const {
  const std::vector<double> lin = resolve_linear();
  std::vector<std::uint8_t> out(lin.size());
  for (std::size_t i = 0; i < lin.size(); ++i) {
    const double v = std::clamp(lin[i], 0.0, 1.0);
    out[i] = static_cast<std::uint8_t>(std::lround(v * 255.0));
  }
  return out;
}

}  // namespace transray::render
