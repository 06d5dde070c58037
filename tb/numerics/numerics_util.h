#pragma once
// Shared helpers of the image-level numerics tests (tb/numerics): scene transforms, a
// checked single-threaded driver of the renderer's own kernel (it sees every
// contribution BEFORE the film's fixed-point conversion, where a NaN would otherwise be
// silently dropped), a "one processor per sub-region" driver for hand-over tests, and
// 8-bit image comparisons.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/database.h"
#include "render/eye_rays.h"
#include "render/film.h"
#include "render/kernel.h"
#include "render/kernel_ops.h"
#include "render/native_renderer.h"
#include "render/settings.h"
#include "scene/nff_reader.h"
#include "scene/scene.h"
#include "common/source_dir.h"

namespace transray::tb::numerics {

// Every effect compiled in: the kernel itself only takes a path when the material asks
// for it (ks > 0, t > 0, a light), so the image equals render_native's (checked by
// every test that uses it).
using AllEffects = render::Effects<true, true, true, true>;

inline scene::Scene load_scene(const std::string& name) {
  return scene::read_nff_file(scenes_dir() + "/" + name);
}

// ---- scene transforms (world space, double) -------------------------------------------

// p -> p + t for every position (primitives, lights, camera from/at).
inline scene::Scene translated(scene::Scene s, const scene::dvec3& t) {
  for (auto& sp : s.spheres) sp.centre += t;
  for (auto& c : s.cones) {
    c.base += t;
    c.apex += t;
  }
  for (auto& p : s.polygons)
    for (auto& v : p.vertices) v += t;
  for (auto& l : s.lights) l.position += t;
  s.camera.from += t;
  s.camera.at += t;
  return s;
}

// p -> k p for every position, k |r| for radii, k hither (about the world origin).
inline scene::Scene scaled(scene::Scene s, double k) {
  for (auto& sp : s.spheres) {
    sp.centre *= k;
    sp.radius *= k;
  }
  for (auto& c : s.cones) {
    c.base *= k;
    c.apex *= k;
    c.base_radius *= k;
    c.apex_radius *= k;
  }
  for (auto& p : s.polygons)
    for (auto& v : p.vertices) v *= k;
  for (auto& l : s.lights) l.position *= k;
  s.camera.from *= k;
  s.camera.at *= k;
  s.camera.hither *= k;
  return s;
}

// ---- finiteness ------------------------------------------------------------------------

template <class R>
inline bool finite3(const rt::Vec3<R>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// What the checking sinks saw that must never happen.
struct Anomalies {
  std::uint64_t nonfinite_contributions = 0;  // NaN/Inf in an (r, g, b) before fixed point
  std::uint64_t negative_contributions = 0;   // < 0 in a channel (also dropped by the film)
  std::uint64_t nonfinite_rays = 0;           // NaN/Inf origin, direction or weight of a ray
  std::uint64_t nonfinite_pixels = 0;         // NaN/Inf in the resolved linear film
  std::uint64_t total() const {
    return nonfinite_contributions + negative_contributions + nonfinite_rays + nonfinite_pixels;
  }
};

template <class R>
inline void check_ray(const render::RayMessage<R>& m, Anomalies& a) {
  if (!finite3(m.origin) || !finite3(m.direction) || !finite3(m.weight)) ++a.nonfinite_rays;
}
template <class R>
inline void check_contribution(const rt::Vec3<R>& c, Anomalies& a) {
  if (!finite3(c)) ++a.nonfinite_contributions;
  else if (c.x < R(0) || c.y < R(0) || c.z < R(0)) ++a.negative_contributions;
}

inline void check_film(const render::Film& f, Anomalies& a) {
  for (double v : f.resolve_linear())
    if (!std::isfinite(v)) ++a.nonfinite_pixels;
}

// ---- checked native driver -------------------------------------------------------------

template <class R>
struct CheckedSink {
  static constexpr bool all_local = true;
  std::vector<render::RayMessage<R>>* stack;
  render::Film* film;
  Anomalies* anomalies;
  bool local(std::int32_t) const { return true; }
  void forward(const render::RayMessage<R>&) {}
  void spawn(const render::RayMessage<R>& m) {
    check_ray(m, *anomalies);
    stack->push_back(m);
  }
  void contribute(std::uint32_t slot, const rt::Vec3<R>& c) {
    check_contribution(c, *anomalies);
    film->add(slot, static_cast<double>(c.x), static_cast<double>(c.y), static_cast<double>(c.z));
  }
};

struct CheckedImage {
  render::Film film{render::FilmLayout{}};
  render::RayStats stats;
  Anomalies anomalies;
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb8() const { return film.resolve_rgb8(); }
};

inline render::RenderSettings small_settings(int w, int h, render::Precision p, int spp = 1,
                                             int depth = 5) {
  render::RenderSettings s;
  s.scene_path = "test.nff";
  s.out_path = "unused.png";
  s.width = w;
  s.height = h;
  s.resolution_given = true;
  s.precision = p;
  s.spp = spp;
  s.spp_given = spp != 1;
  s.depth = depth;
  s.depth_given = true;
  return s;
}

template <class R>
inline CheckedImage render_checked(const scene::Scene& sc, const render::RenderSettings& settings_in,
                                   const render::PreprocessOptions& po = {}) {
  render::RenderSettings settings = settings_in;
  render::resolve(settings, sc);
  CheckedImage out;
  out.film = render::Film(render::film_layout(settings));
  out.width = settings.width;
  out.height = settings.height;
  const render::Database<R> db = render::preprocess<R>(sc, po);
  const render::CameraFrame cam = render::CameraFrame::from_scene(sc.camera, settings.width, settings.height);
  render::KernelParams params;
  params.max_depth = settings.depth;
  accel::Mailbox mb(db.prim_count);
  std::vector<render::RayMessage<R>> stack;
  CheckedSink<R> sink{&stack, &out.film, &out.anomalies};
  const render::FilmLayout& layout = out.film.layout();
  const std::uint32_t samples = layout.corners ? 1u : static_cast<std::uint32_t>(layout.spp);
  for (std::uint32_t slot = 0; slot < layout.slot_count(); ++slot)
    for (std::uint32_t s = 0; s < samples; ++s) {
      render::RayMessage<R> eye = render::eye_ray<R>(cam, layout, slot, s, settings.seed);
      check_ray(eye, out.anomalies);
      render::launch<R, AllEffects>(db, params, eye, sink, out.stats);
      while (!stack.empty()) {
        render::RayMessage<R> m = stack.back();
        stack.pop_back();
        render::process<R, AllEffects>(db, params, m, mb, sink, out.stats);
      }
    }
  render::finalise(out.stats);
  check_film(out.film, out.anomalies);
  return out;
}

inline CheckedImage render_checked(const scene::Scene& sc, const render::RenderSettings& s,
                                   const render::PreprocessOptions& po = {}) {
  return s.precision == render::Precision::single_ ? render_checked<float>(sc, s, po)
                                                    : render_checked<double>(sc, s, po);
}

// The library's own render of the same settings (for "the checked driver is the renderer").
inline render::RenderResult render_library(const scene::Scene& sc, render::RenderSettings s) {
  render::resolve(s, sc);
  return render::render_native(sc, s);
}

inline bool same_film(const render::Film& a, const render::Film& b) {
  return a.layout().slot_count() == b.layout().slot_count() && a.slots() == b.slots();
}

// ---- 8-bit image comparison ------------------------------------------------------------

struct Image8 {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;
  int at(int x, int y, int c) const { return rgb[3 * (static_cast<std::size_t>(y) * w + x) + c]; }
};

inline Image8 image8(const CheckedImage& c) { return {c.width, c.height, c.rgb8()}; }

// Largest channel difference of pixel (x, y) between two images, in 8-bit steps.
inline int pixel_diff(const Image8& a, const Image8& b, int x, int y) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.at(x, y, c) - b.at(x, y, c)));
  return d;
}
inline int neighbour_diff(const Image8& a, int x, int y, int qx, int qy) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.at(x, y, c) - a.at(qx, qy, c)));
  return d;
}

// An EDGE pixel: some 8-neighbour differs by more than `step` 8-bit steps in a channel
// (a silhouette, a shadow boundary, a reflected silhouette, the floor's horizon).  A
// sub-pixel shift of such an edge may change the pixel arbitrarily.
inline bool is_edge(const Image8& a, int x, int y, int step) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int qx = x + dx, qy = y + dy;
      if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= a.w || qy >= a.h) continue;
      if (neighbour_diff(a, x, y, qx, qy) > step) return true;
    }
  return false;
}

inline int count_edges(const Image8& a, int step) {
  int n = 0;
  for (int y = 0; y < a.h; ++y)
    for (int x = 0; x < a.w; ++x) n += is_edge(a, x, y, step);
  return n;
}

// How far pixel (x, y) of `b` lies outside the reference `a`'s range over the pixel's
// 3x3 neighbourhood (largest channel excess, 8-bit steps; 0 inside).  A sub-pixel shift
// of an edge (silhouette, shadow, checker square, a reflection) gives a pixel the colour
// of one side of the edge, which the neighbourhood contains; an outlier (acne, a leak,
// a NaN turned black) is a value found nowhere around it.
inline int outside_neighbourhood(const Image8& a, const Image8& b, int x, int y) {
  int excess = 0;
  for (int c = 0; c < 3; ++c) {
    int lo = 255, hi = 0;
    for (int qy = std::max(0, y - 1); qy <= std::min(a.h - 1, y + 1); ++qy)
      for (int qx = std::max(0, x - 1); qx <= std::min(a.w - 1, x + 1); ++qx) {
        lo = std::min(lo, a.at(qx, qy, c));
        hi = std::max(hi, a.at(qx, qy, c));
      }
    const int v = b.at(x, y, c);
    excess = std::max(excess, std::max(lo - v, v - hi));
  }
  return excess;
}

// Tolerances of a comparison (8-bit steps).
struct Tolerance {
  int pixel = 1;     // a pixel DIFFERS if a channel differs by more than this
  int edge = 6;      // a reference pixel is an EDGE pixel if an 8-neighbour differs by more
  int outlier = 8;   // on an edge, a differing value may lie this far outside the
                     // reference's 3x3 range (sub-pixel detail, e.g. a sphereflake at
                     // 64x64, makes many pixels local extremes)
};

struct Comparison {
  int differing = 0;   // pixels differing by more than tol.pixel
  int speckles = 0;    // ... where the reference is smooth, or the value is an outlier
  int off_edge = 0;    // ... of which the reference is smooth (the rest: outliers on edges)
  int max_diff = 0;    // largest channel difference anywhere
  int max_outside = 0; // largest excess over the reference's 3x3 range of a differing pixel
  int edges = 0;       // edge pixels of the reference
};

// Compares `b` against the reference `a`.  A SPECKLE is a differing pixel where the
// reference is smooth (not an edge pixel), or whose value lies more than tol.outlier
// outside the reference's 3x3 range.
inline Comparison compare(const Image8& a, const Image8& b, const Tolerance& tol = {}) {
  Comparison r;
  r.edges = count_edges(a, tol.edge);
  for (int y = 0; y < a.h; ++y)
    for (int x = 0; x < a.w; ++x) {
      const int d = pixel_diff(a, b, x, y);
      r.max_diff = std::max(r.max_diff, d);
      if (d <= tol.pixel) continue;
      ++r.differing;
      const int out = outside_neighbourhood(a, b, x, y);
      r.max_outside = std::max(r.max_outside, out);
      const bool smooth = !is_edge(a, x, y, tol.edge);
      if (smooth || out > tol.outlier) ++r.speckles;
      if (smooth) ++r.off_edge;
    }
  return r;
}

}  // namespace transray::tb::numerics
