#pragma once
// Eye rays of a frame, one per (slot, sample): the same function for every driver, so
// the simulated machine shoots exactly the native renderer's rays.
#include <cstdint>
#include <limits>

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

// The eye ray message (not yet launched: call launch() to count it and enter the grid).
template <class R>
inline RayMessage<R> eye_ray(const CameraFrame& cam, const FilmLayout& layout, std::uint32_t slot,
                             std::uint32_t sample, std::uint64_t seed) {
  double x, y;
  sample_position(layout, slot, sample, seed, x, y);
  const rt::dvec3 d = cam.direction(x, y);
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

}  // namespace transray::render
