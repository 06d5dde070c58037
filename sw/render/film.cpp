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
  const int w = layout_.width, h = layout_.height;
  const double n = layout_.samples_per_pixel();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h * 3);
  std::uint32_t idx[4];
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Slot sums are exact integers, so adding them in any order gives the same sum.
      FixedRgb s;
      for (int k = 0, m = layout_.pixel_slots(x, y, idx); k < m; ++k) s += slots_[idx[k]];
      std::uint8_t* o = &out[3 * (static_cast<std::size_t>(y) * w + x)];
      o[0] = to_rgb8(s.r, n);
      o[1] = to_rgb8(s.g, n);
      o[2] = to_rgb8(s.b, n);
    }
  return out;
}

}  // namespace transray::render
