#pragma once
// Where contributions land.  A SAMPLE SLOT is one accumulator; every ray carries the
// slot of the eye sample it descends from, and every contribution (slot, rgb) is added
// there in FIXED POINT, so the sum is the same whatever order contributions arrive in
// (threads, processors, links): the simulated machine reproduces the native image bit
// for bit.  Pixels are resolved from slots once, at the end.
//
// Layouts:
//  - centres: one slot per pixel; all spp samples of a pixel add into it; pixel =
//    slot / spp.
//  - corners (SPD procedure): (W+1) x (H+1) slots, one eye ray per pixel corner; pixel =
//    mean of its four corner slots.
#include <cmath>
#include <cstdint>
#include <vector>

namespace transray::render {

// The fixed conversion rule of a contribution: round-to-nearest of c * 2^32 (channel
// values of a single contribution are far below 2^31).  Non-finite or negative input
// contributes 0, so a bad value can never poison the reduction.
constexpr double fixed_one = 4294967296.0;  // 2^32
inline std::int64_t to_fixed(double c) {
  if (!(c > 0)) return 0;  // also NaN
  if (c > 1e6) c = 1e6;    // keeps any sum of < 2^13 such values inside int64
  // Exactly llround(c * 2^32): the product is below 2^52, where adding 0.5 is exact, and
  // the sum is positive, where truncation is floor (one conversion, no libm call).
  return static_cast<std::int64_t>(c * fixed_one + 0.5);
}

struct FixedRgb {
  std::int64_t r = 0, g = 0, b = 0;
  FixedRgb& operator+=(const FixedRgb& o) {
    r += o.r;
    g += o.g;
    b += o.b;
    return *this;
  }
  friend bool operator==(const FixedRgb& a, const FixedRgb& b) {
    return a.r == b.r && a.g == b.g && a.b == b.b;
  }
};

inline FixedRgb to_fixed_rgb(double r, double g, double b) {
  return {to_fixed(r), to_fixed(g), to_fixed(b)};
}

// The 8-bit value of one channel of a pixel whose `n` samples sum to `sum` (fixed
// point): round(clamp(sum / n, 0, 1) * 255).  The one rule every driver uses (the host's
// resolve_rgb8 and the display transputer's frame store), so their images are equal.
inline std::uint8_t to_rgb8(std::int64_t sum, double n) {
  double v = static_cast<double>(sum) / (fixed_one * n);
  v = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
  return static_cast<std::uint8_t>(std::lround(v * 255.0));
}

struct FilmLayout {
  int width = 0, height = 0;
  int spp = 1;
  bool corners = false;

  std::uint32_t slot_width() const { return static_cast<std::uint32_t>(width + (corners ? 1 : 0)); }
  std::uint32_t slot_height() const { return static_cast<std::uint32_t>(height + (corners ? 1 : 0)); }
  std::uint32_t slot_count() const { return slot_width() * slot_height(); }
  // Eye rays in the whole frame.
  std::uint64_t eye_ray_count() const {
    return static_cast<std::uint64_t>(slot_count()) * static_cast<std::uint64_t>(corners ? 1 : spp);
  }
  // Samples summed into one pixel: spp slots' worth (centres) or four corner slots.
  double samples_per_pixel() const { return corners ? 4.0 : static_cast<double>(spp); }
  // The slots pixel (x, y) is made of (1 for centres, 4 for corners), in `out`.
  int pixel_slots(int x, int y, std::uint32_t out[4]) const {
    if (!corners) {
      out[0] = static_cast<std::uint32_t>(y) * slot_width() + static_cast<std::uint32_t>(x);
      return 1;
    }
    const std::uint32_t sw = slot_width(), i = static_cast<std::uint32_t>(y) * sw + static_cast<std::uint32_t>(x);
    out[0] = i;
    out[1] = i + 1;
    out[2] = i + sw;
    out[3] = i + sw + 1;
    return 4;
  }
};

class Film {
 public:
  explicit Film(const FilmLayout& layout) : layout_(layout), slots_(layout.slot_count()) {}

  const FilmLayout& layout() const { return layout_; }
  void add(std::uint32_t slot, const FixedRgb& c) { slots_[slot] += c; }
  void add(std::uint32_t slot, double r, double g, double b) { add(slot, to_fixed_rgb(r, g, b)); }
  const FixedRgb& slot(std::uint32_t i) const { return slots_[i]; }
  std::vector<FixedRgb>& slots() { return slots_; }
  const std::vector<FixedRgb>& slots() const { return slots_; }

  // Linear pixel value (before clamping) of channel sums divided by their sample count.
  // 8-bit output: round(clamp(v, 0, 1) * 255), rows top first, RGB interleaved.
  std::vector<std::uint8_t> resolve_rgb8() const;
  // The same values as doubles in [0, inf), for tests that compare against analytic
  // shading (3 per pixel).
  std::vector<double> resolve_linear() const;

 private:
  FilmLayout layout_;
  std::vector<FixedRgb> slots_;
};

}  // namespace transray::render
