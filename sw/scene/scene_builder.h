#pragma once
// What the scene generators share (sw/scene/generators.cpp, random_scene.cpp): a scene
// under construction whose every number is rounded to 9 significant digits, so a
// generated file is the same text on every host.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace transray::scene::detail {

// Round to 9 significant digits: the file then carries short numbers, and a libm that
// differs in the last bit of a sin() still writes the same text.
inline double q(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  const double v = std::strtod(buf, nullptr);
  return v == 0 ? 0.0 : v;  // no -0
}
inline dvec3 q(const dvec3& v) { return {q(v.x), q(v.y), q(v.z)}; }

class Builder {
 public:
  explicit Builder(int resolution) { s_.camera.xres = s_.camera.yres = resolution; }
  void camera(dvec3 from, dvec3 at, dvec3 up, double angle, double hither) {
    Camera& c = s_.camera;
    c.from = q(from);
    c.at = q(at);
    c.up = q(up);
    c.angle_deg = angle;
    c.hither = hither;
  }
  void background(dvec3 c) { s_.background = c; }
  void light(dvec3 p) { s_.lights.push_back({q(p), {1, 1, 1}, false}); }
  void light(dvec3 p, dvec3 colour) { s_.lights.push_back({q(p), q(colour), true}); }
  std::uint32_t material(dvec3 colour, double kd, double ks, double shine, double t, double ior) {
    Material m;
    m.colour = colour;
    m.kd = kd;
    m.ks = ks;
    m.shine = shine;
    m.t = t;
    m.ior = ior;
    s_.materials.push_back(m);
    return static_cast<std::uint32_t>(s_.materials.size() - 1);
  }
  void sphere(dvec3 c, double r, std::uint32_t m) { s_.spheres.push_back({q(c), q(r), m}); }
  void cone(dvec3 b, double rb, dvec3 a, double ra, std::uint32_t m) {
    s_.cones.push_back({q(b), q(rb), q(a), q(ra), m});
  }
  // Vertices already rounded (shared between polygons) are passed through unchanged.
  void polygon(std::vector<dvec3> v, std::uint32_t m) {
    for (dvec3& p : v) p = q(p);
    s_.polygons.push_back({std::move(v), {}, m});
  }
  // A polygon with one normal per vertex (NFF "pp").
  void patch(std::vector<dvec3> v, std::vector<dvec3> n, std::uint32_t m) {
    for (dvec3& p : v) p = q(p);
    for (dvec3& p : n) p = q(p);
    s_.polygons.push_back({std::move(v), std::move(n), m});
  }
  // Axis-aligned rectangle in the plane `axis` = `at`, counter-clockwise seen from the
  // side `normal_sign` points to.
  void rect(int axis, double at, double u0, double u1, double v0, double v1, int normal_sign,
            std::uint32_t m) {
    const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
    auto pt = [&](double u, double v) {
      dvec3 p;
      p[axis] = at;
      p[ua] = u;
      p[va] = v;
      return p;
    };
    std::vector<dvec3> v{pt(u0, v0), pt(u1, v0), pt(u1, v1), pt(u0, v1)};
    if (normal_sign < 0) std::reverse(v.begin(), v.end());
    polygon(std::move(v), m);
  }
  // Closed axis-aligned box of six rectangles, faces pointing outwards.
  void box(dvec3 lo, dvec3 hi, std::uint32_t m) {
    for (int a = 0; a < 3; ++a) {
      const int ua = (a + 1) % 3, va = (a + 2) % 3;
      rect(a, lo[a], lo[ua], hi[ua], lo[va], hi[va], -1, m);
      rect(a, hi[a], lo[ua], hi[ua], lo[va], hi[va], +1, m);
    }
  }
  Scene take() { return std::move(s_); }
  Scene& scene() { return s_; }

 private:
  Scene s_;
};

}  // namespace transray::scene::detail
