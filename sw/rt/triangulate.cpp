// Ear clipping in double precision, in the plane that the polygon's Newell normal
// dominates.  Triangles are made of the polygon's own vertices (no new points), so two
// triangles share an edge exactly when they share its two vertex indices, and a
// neighbouring polygon that uses the same vertices meets them without a crack.
#include "rt/triangulate.h"

#include <cmath>

namespace transray::rt {
namespace {

struct P2 {
  double x, y;
};

// Twice the signed area of (a, b, c); > 0 counter-clockwise.
double orient(const P2& a, const P2& b, const P2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

bool same(const P2& a, const P2& b) { return a.x == b.x && a.y == b.y; }

// p inside or on the boundary of the counter-clockwise triangle (a, b, c).
bool in_closed_triangle(const P2& a, const P2& b, const P2& c, const P2& p) {
  return orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0;
}

}  // namespace

std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(const std::vector<dvec3>& vertices) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const std::size_t n = vertices.size();
  if (n < 3) return out;

  // Newell normal: robust for concave and slightly non-planar polygons.
  dvec3 nn(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const dvec3& a = vertices[i];
    const dvec3& b = vertices[(i + 1) % n];
    nn.x += (a.y - b.y) * (a.z + b.z);
    nn.y += (a.z - b.z) * (a.x + b.x);
    nn.z += (a.x - b.x) * (a.y + b.y);
  }
  const double ax = std::fabs(nn.x), ay = std::fabs(nn.y), az = std::fabs(nn.z);
  if (!(ax > 0 || ay > 0 || az > 0)) return out;  // zero area (or non-finite input)
  int k = 2;
  if (ax >= ay && ax >= az) k = 0;
  else if (ay >= az) k = 1;
  // (k+1, k+2) is the right-handed plane of axis k: the polygon is counter-clockwise
  // there iff nn[k] > 0; otherwise swap so the clipping always sees it CCW.
  int u = (k + 1) % 3, w = (k + 2) % 3;
  if (nn[k] < 0) std::swap(u, w);
  std::vector<P2> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = {vertices[i][u], vertices[i][w]};

  // Remaining polygon, without consecutive repeats (zero-length edges).
  std::vector<std::uint32_t> idx;
  idx.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!idx.empty() && same(p[idx.back()], p[i])) continue;
    idx.push_back(static_cast<std::uint32_t>(i));
  }
  while (idx.size() > 1 && same(p[idx.front()], p[idx.back()])) idx.pop_back();

  while (idx.size() > 3) {
    const std::size_t m = idx.size();
    bool clipped = false;
    for (std::size_t c = 0; c < m && !clipped; ++c) {
      const std::uint32_t i0 = idx[(c + m - 1) % m], i1 = idx[c], i2 = idx[(c + 1) % m];
      const P2 &a = p[i0], &b = p[i1], &d = p[i2];
      if (!(orient(a, b, d) > 0)) continue;  // reflex or collinear: not an ear
      bool empty = true;
      for (std::size_t j = 0; j < m && empty; ++j) {
        const std::uint32_t ij = idx[j];
        if (ij == i0 || ij == i1 || ij == i2) continue;
        const P2& q = p[ij];
        if (same(q, a) || same(q, b) || same(q, d)) continue;  // a repeated vertex
        // On the boundary blocks too: a vertex on the new diagonal would otherwise be a
        // T-junction inside the polygon.
        if (in_closed_triangle(a, b, d, q)) empty = false;
      }
      if (!empty) continue;
      out.push_back({i0, i1, i2});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(c));
      clipped = true;
    }
    if (clipped) continue;
    // No proper ear: only degenerate pieces remain (collinear runs, spikes, or input
    // that is not simple).  Drop a vertex whose corner has zero area (no triangle is
    // lost); failing that, clip the largest convex corner regardless of containment;
    // failing that (the remainder is clockwise: self-intersecting input), stop.
    std::size_t best = m;
    double best_area = 0;
    for (std::size_t c = 0; c < m; ++c) {
      const double ar = orient(p[idx[(c + m - 1) % m]], p[idx[c]], p[idx[(c + 1) % m]]);
      if (ar == 0) {
        best = c;
        best_area = 0;
        break;
      }
      if (ar > best_area) {
        best = c;
        best_area = ar;
      }
    }
    if (best == m) break;
    if (best_area > 0)
      out.push_back({idx[(best + m - 1) % m], idx[best], idx[(best + 1) % m]});
    idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(best));
  }
  if (idx.size() == 3 && orient(p[idx[0]], p[idx[1]], p[idx[2]]) > 0)
    out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

}  // namespace transray::rt
