#pragma once
// The NFF pinhole camera in rendering space (the eye is the origin: the scene is
// translated by -from before anything else, so float precision is finest near the eye).
//
// Conventions (docs/renderer.md):
//  - image coordinates (x, y) are in pixel units with (0, 0) the CENTRE of the top-left
//    pixel and (W-1, H-1) the centre of the bottom-right one; +x is image right, +y image
//    DOWN in these coordinates (rows are stored top first), while in the scene +x image
//    maps to `right` and "up the image" to `up`: right = normalise(forward x up), a
//    right-handed frame, so looking down -z with up +y puts +x on the right.
//  - `angle` is the angle between the centre rays of the first and last pixel columns
//    (and rows: pixels are square).  For a non-square image it spans the larger
//    dimension.
//  - `up` need not be unit or orthogonal to the view direction; it is orthogonalised.
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "rt/vec.h"
#include "scene/scene.h"

namespace transray::render {

struct CameraFrame {
  rt::dvec3 forward, right, up;  // orthonormal, rendering space
  double pitch = 0;              // tan of the angle between neighbouring pixel centres (at the centre)
  double cx = 0, cy = 0;         // image coordinates of the optical axis

  // Build from the NFF view and the image size actually rendered.
  static CameraFrame from_scene(const scene::Camera& cam, int width, int height) {
    CameraFrame f;
    const rt::dvec3 view = cam.at - cam.from;
    const double vlen = glm::length(view);
    if (!(vlen > 0) || !std::isfinite(vlen)) throw std::invalid_argument("camera: from and at coincide");
    f.forward = view / vlen;
    rt::dvec3 r = glm::cross(f.forward, cam.up);
    const double rlen = glm::length(r);
    if (!(rlen > 1e-12 * glm::length(cam.up)) || !std::isfinite(rlen))
      throw std::invalid_argument("camera: up is parallel to the view direction");
    f.right = r / rlen;
    f.up = glm::cross(f.right, f.forward);
    const int n = width > height ? width : height;
    const double half_span = n > 1 ? 0.5 * (n - 1) : 0.5;
    f.pitch = std::tan(0.5 * cam.angle_deg * (M_PI / 180.0)) / half_span;
    f.cx = 0.5 * (width - 1);
    f.cy = 0.5 * (height - 1);
    return f;
  }

  // Unit direction of the ray through image point (x, y), in double.
  rt::dvec3 direction(double x, double y) const { return unit(column_term(x) + row_term(y)); }
  // The two halves of direction(): one depends on x alone, the other on y alone (eye_rays.h
  // tabulates them; the sum is evaluated in this order either way, so the bits agree).
  rt::dvec3 column_term(double x) const { return forward + ((x - cx) * pitch) * right; }
  rt::dvec3 row_term(double y) const { return ((cy - y) * pitch) * up; }
  static rt::dvec3 unit(const rt::dvec3& d) { return d / glm::length(d); }
};

// Jitter of sample `sample` of pixel `pixel`: a counter-based hash of (pixel, sample,
// seed) only, so a sample's position never depends on which thread or processor, or in
// which order, it was taken.  Returns offsets in [-0.5, 0.5).
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
inline void sample_jitter(std::uint64_t pixel, std::uint32_t sample, std::uint64_t seed,
                          double& dx, double& dy) {
  const std::uint64_t h = mix64(mix64(seed) ^ mix64((pixel << 20) ^ sample ^ (pixel >> 44)));
  dx = static_cast<double>(h >> 40) * 0x1p-24 - 0.5;
  dy = static_cast<double>((h >> 16) & 0xffffff) * 0x1p-24 - 0.5;
}

}  // namespace transray::render
