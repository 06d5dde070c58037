#pragma once
// Eye rays of a frame, one per (slot, sample): the same function for every driver, so
// the simulated machine shoots exactly the native renderer's rays.
#include <cstdint>
#include <limits>
#include <vector>

#include "render/camera.h"
#include "render/film.h"
#include "render/kernel.h"

namespace transray::render {

// Image position of sample `sample` of slot `slot`:
//  - centres layout: pixel centre (spp == 1) or centre + jitter(pixel, sample, seed);
//  - corners layout: the pixel corner, half a pixel up-left of the centre of the pixel
//    with the same index (corner (W, H) is the bottom-right corner of the image).
inline void sample_position(const FilmLayout& layout, std::uint32_t slot, std::uint32_t sample,
                            std::uint64_t seed, double& x, double& y) {
  const std::uint32_t sw = layout.slot_width();
  const std::uint32_t sx = slot % sw, sy = slot / sw;
  if (layout.corners) {
    x = sx - 0.5;
    y = sy - 0.5;
    return;
  }
  x = sx;
  y = sy;
  if (layout.spp > 1) {
    double dx, dy;
    sample_jitter(slot, sample, seed, dx, dy);
    x += dx;
    y += dy;
  }
}

// The eye ray message along unit direction d (rendering space: from the eye, the origin).
template <class R>
inline RayMessage<R> eye_message(const rt::dvec3& d, std::uint32_t slot) {
  RayMessage<R> m;
  m.origin = rt::Vec3<R>(R(0), R(0), R(0));  // rendering space: the eye is the origin
  m.direction = rt::Vec3<R>(static_cast<R>(d.x), static_cast<R>(d.y), static_cast<R>(d.z));
  m.weight = rt::Vec3<R>(R(1), R(1), R(1));
  m.t_max = std::numeric_limits<R>::infinity();
  m.dda = {};
  m.global_b1 = m.global_b2 = R(0);
  m.global_prim = no_prim;
  m.slot = slot;
  m.kind = RayKind::eye;
  m.depth = 1;
  return m;
}

// The eye ray message (not yet launched: call launch() to count it and enter the grid).
template <class R>
inline RayMessage<R> eye_ray(const CameraFrame& cam, const FilmLayout& layout, std::uint32_t slot,
                             std::uint32_t sample, std::uint64_t seed) {
  double x, y;
  sample_position(layout, slot, sample, seed, x, y);
  return eye_message<R>(cam.direction(x, y), slot);
}

// The eye rays of a frame without jitter (spp 1, or the SPD corners), from per-column
// and per-row tables built once: CameraFrame::direction(x, y) is
// unit(column_term(x) + row_term(y)), the first term depends on x alone and the second
// on y alone, so ray(slot) is bit for bit
// eye_ray(cam, layout, slot, 0, seed) at a fraction of the work (no division of the
// slot index, 6 multiplications and 6 additions fewer).  Jittered layouts must use
// eye_ray (the position then depends on the sample).
class EyeRayTable {
 public:
  EyeRayTable(const CameraFrame& cam, const FilmLayout& layout) : width_(layout.slot_width()) {
    const std::uint32_t sw = layout.slot_width(), sh = layout.slot_height();
    col_.resize(sw);
    row_.resize(sh);
    for (std::uint32_t x = 0; x < sw; ++x) {
      double px, py;
      sample_position(layout, x, 0, 0, px, py);
      col_[x] = cam.column_term(px);
    }
    for (std::uint32_t y = 0; y < sh; ++y) {
      double px, py;
      sample_position(layout, y * sw, 0, 0, px, py);
      row_[y] = cam.row_term(py);
    }
  }
  static bool applies(const FilmLayout& layout) { return layout.corners || layout.spp == 1; }

  // The eye ray of slot (x, y) = y * slot_width + x.
  template <class R>
  RayMessage<R> ray(std::uint32_t x, std::uint32_t y) const {
    return eye_message<R>(CameraFrame::unit(col_[x] + row_[y]), y * width_ + x);
  }

 private:
  std::uint32_t width_;
  std::vector<rt::dvec3> col_, row_;
};

}  // namespace transray::render
