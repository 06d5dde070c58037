#pragma once
// What a worker's answer to a display poll carries (docs/machine.md "Display"): the
// request is the most slots wanted (u32); the reply is a count (u32) and that many
// values, SlotValues or PixelValues (display.reply).
#include <cstddef>
#include <cstdint>

#include "render/film.h"

namespace transray::fw {

// A finished slot as its owner keeps it, and as the display receives it when the reply
// carries sums: its number and its fixed-point sum, 32 bytes.
struct SlotValue {
  std::uint32_t slot = 0;
  std::uint32_t pad = 0;
  render::FixedRgb rgb;
};

// What a worker's reply to a display poll carries (display.reply).
enum class DisplayReply : std::uint8_t {
  // Every finished slot as a SlotValue; the display sums a pixel's slots and resolves it.
  sums,
  // Every finished slot that is a whole pixel (centre sampling, any spp), resolved by its
  // owner (render::to_rgb8, the host's rule) and sent as a PixelValue: the seed's three
  // colour bytes a pixel, plus its number.  SPD corner slots are shared by four pixels and
  // frames of more than 2^24 pixels do not fit the number, so those frames use sums.
  pixels,
};
inline const char* to_string(DisplayReply r) { return r == DisplayReply::pixels ? "pixels" : "sums"; }

// A resolved pixel on the display link: its number in 24 bits (little-endian), then red,
// green and blue.  Bytes, so that it has no padding: 6 on the wire.
struct PixelValue {
  std::uint8_t b[6] = {};
  static constexpr std::uint32_t max_pixels = 1u << 24;
  static PixelValue of(std::uint32_t pixel, std::uint8_t r, std::uint8_t g, std::uint8_t bl) {
    PixelValue v;
    v.b[0] = static_cast<std::uint8_t>(pixel);
    v.b[1] = static_cast<std::uint8_t>(pixel >> 8);
    v.b[2] = static_cast<std::uint8_t>(pixel >> 16);
    v.b[3] = r;
    v.b[4] = g;
    v.b[5] = bl;
    return v;
  }
  std::uint32_t pixel() const {
    return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
           static_cast<std::uint32_t>(b[2]) << 16;
  }
  const std::uint8_t* rgb() const { return b + 3; }
};
static_assert(sizeof(PixelValue) == 6, "6 bytes on the wire");

// The reply a frame of layout `l` really uses when `asked` is configured (see pixels).
inline DisplayReply reply_for(DisplayReply asked, const render::FilmLayout& l) {
  if (asked == DisplayReply::pixels && (l.corners || l.slot_count() > PixelValue::max_pixels)) return DisplayReply::sums;
  return asked;
}
// Bytes on the display link per finished slot in that reply.
inline std::size_t reply_value_bytes(DisplayReply r) {
  return r == DisplayReply::pixels ? sizeof(PixelValue) : sizeof(SlotValue);
}

}  // namespace transray::fw
