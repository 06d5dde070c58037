#pragma once
// Exact (conservative) shape/cell overlap tests, for build_grid's CellFilter: a large
// triangle or sphere then lands only in the cells it really crosses instead of every
// cell of its bounding box.  Each returns false only when the shape certainly misses
// the box grown by `margin` on every side.  build_grid hands the filter the cell already
// grown by the grid's pad, so margin 0 is right there; the tests are computed in double
// with a relative slack that covers their own rounding.
#include <algorithm>
#include <cmath>
#include <limits>

#include "rt/bounds.h"
#include "rt/shapes.h"

namespace transray::accel {

// Separating-axis test (Akenine-Moeller 2001): the box's 3 axes, the triangle's normal,
// and the 9 edge x axis cross products.  Degenerate triangles are never rejected by an
// axis that vanishes.
template <class R>
inline bool triangle_overlaps_box(const rt::Triangle<R>& tri, const rt::Bounds3<R>& box, double margin = 0) {
  double c[3], h[3], v[3][3];
  for (int a = 0; a < 3; ++a) {
    const double lo = box.lo[a], hi = box.hi[a];
    c[a] = 0.5 * (lo + hi);
    h[a] = 0.5 * (hi - lo) + margin;
    v[0][a] = double(tri.p0[a]) - c[a];
    v[1][a] = double(tri.p1[a]) - c[a];
    v[2][a] = double(tri.p2[a]) - c[a];
  }
  constexpr double slack = 8 * std::numeric_limits<double>::epsilon();
  double vmax = 0;
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 3; ++a) vmax = std::max(vmax, std::fabs(v[k][a]));
  // Box axes.
  for (int a = 0; a < 3; ++a) {
    const double mn = std::min({v[0][a], v[1][a], v[2][a]}), mx = std::max({v[0][a], v[1][a], v[2][a]});
    if (mn > h[a] || mx < -h[a]) return false;
  }
  // One axis: projections of the vertices against the box's projected radius.
  auto separated = [&](const double ax[3]) {
    const double p0 = ax[0] * v[0][0] + ax[1] * v[0][1] + ax[2] * v[0][2];
    const double p1 = ax[0] * v[1][0] + ax[1] * v[1][1] + ax[2] * v[1][2];
    const double p2 = ax[0] * v[2][0] + ax[1] * v[2][1] + ax[2] * v[2][2];
    const double l1 = std::fabs(ax[0]) + std::fabs(ax[1]) + std::fabs(ax[2]);
    const double r = h[0] * std::fabs(ax[0]) + h[1] * std::fabs(ax[1]) + h[2] * std::fabs(ax[2]) +
                     slack * l1 * (vmax + h[0] + h[1] + h[2]);
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  double e[3][3];
  for (int a = 0; a < 3; ++a) {
    e[0][a] = v[1][a] - v[0][a];
    e[1][a] = v[2][a] - v[1][a];
    e[2][a] = v[0][a] - v[2][a];
  }
  const double n[3] = {e[0][1] * e[1][2] - e[0][2] * e[1][1], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                       e[0][0] * e[1][1] - e[0][1] * e[1][0]};
  if (separated(n)) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      // e_i x unit_j
      double ax[3] = {0, 0, 0};
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      ax[j1] = e[i][j2];
      ax[j2] = -e[i][j1];
      if (separated(ax)) return false;
    }
  return true;
}

// Distance from the centre to the box, against the radius grown by the margin.
template <class R>
inline bool sphere_overlaps_box(const rt::Sphere<R>& s, const rt::Bounds3<R>& box, double margin = 0) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double x = s.centre[a], lo = double(box.lo[a]) - margin, hi = double(box.hi[a]) + margin;
    const double d = x < lo ? lo - x : (x > hi ? x - hi : 0.0);
    d2 += d * d;
  }
  const double r = double(s.radius) * (1 + 8 * std::numeric_limits<double>::epsilon());
  return d2 <= r * r;
}

// A sphere's surface against the box: sphere_overlaps_box, and false also when the box
// lies entirely inside the ball (its farthest corner nearer the centre than the radius,
// with the same relative slack the other way).  A hit lies on the surface, so a cell deep
// inside a sphere never holds one: the renderer leaves the sphere out of such cells
// (render/database.cpp), and a ray walking inside the sphere finds it again in the cells
// its surface crosses.
template <class R>
inline bool sphere_surface_overlaps_box(const rt::Sphere<R>& s, const rt::Bounds3<R>& box, double margin = 0) {
  if (!sphere_overlaps_box(s, box, margin)) return false;
  double f2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double x = s.centre[a], lo = double(box.lo[a]) - margin, hi = double(box.hi[a]) + margin;
    const double f = std::max(std::fabs(x - lo), std::fabs(hi - x));
    f2 += f * f;
  }
  const double r = double(s.radius) * (1 - 8 * std::numeric_limits<double>::epsilon());
  return !(f2 < r * r);
}

}  // namespace transray::accel
