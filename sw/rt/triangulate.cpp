// Ear clipping in double precision, in the plane that the polygon's Newell normal
// dominates.  Triangles are made of the polygon's own vertices (no new points), so two
// triangles share an edge exactly when they share its two vertex indices, and a
// neighbouring polygon that uses the same vertices meets them without a crack.
#include "rt/triangulate.h"

#include <cmath>
#include <limits>

namespace transray::rt {
namespace {

struct P2 {
  double x, y;
};

// Twice the signed area of (a, b, c); > 0 counter-clockwise.  A value within its own
// rounding-error bound is returned as exactly 0: vertices that are collinear before
// rounding (edge midpoints of a tilted face, say) then stay collinear, so they never
// form sliver ears.
double orient(const P2& a, const P2& b, const P2& c) {
  const double l = (b.x - a.x) * (c.y - a.y), r = (b.y - a.y) * (c.x - a.x);
  const double det = l - r;
  const double bound = 8 * std::numeric_limits<double>::epsilon() * (std::fabs(l) + std::fabs(r));
  return std::fabs(det) <= bound ? 0.0 : det;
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

  // Remaining polygon, cleaned of zero-length edges (consecutive repeats) and of
  // spikes (a -> b -> c turning back along the same line, zero area), repeated until
  // stable.  Collinear vertices that go on in the same direction are kept: a
  // neighbouring polygon may use them, and dropping them would leave a T-junction.
  std::vector<std::uint32_t> idx;
  idx.reserve(n);
  for (std::size_t i = 0; i < n; ++i) idx.push_back(static_cast<std::uint32_t>(i));
  for (bool changed = true; changed && idx.size() >= 3;) {
    changed = false;
    for (std::size_t c = 0; c < idx.size() && idx.size() >= 3; ++c) {
      const std::size_t m = idx.size();
      const P2 &a = p[idx[(c + m - 1) % m]], &b = p[idx[c]], &d = p[idx[(c + 1) % m]];
      const bool repeat = same(a, b);
      const bool spike = orient(a, b, d) == 0 &&
                         (b.x - a.x) * (d.x - b.x) + (b.y - a.y) * (d.y - b.y) < 0;
      if (repeat || spike) {
        // Of a repeated pair keep the earlier occurrence (at the wrap: the first vertex).
        const std::size_t drop = repeat && c == 0 ? m - 1 : c;
        idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(drop));
        changed = true;
        if (drop == c) --c;
      }
    }
  }
  if (idx.size() < 3) return out;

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
        if (same(q, a) || same(q, b) || same(q, d)) {
          // A repeated vertex (e.g. a keyhole bridge) on an ear corner: it blocks the ear
          // if one of its edges leaves that corner into the ear's interior.
          const P2 &qp = p[idx[(j + m - 1) % m]], &qn = p[idx[(j + 1) % m]];
          const auto into = [&](const P2& x) {
            if (same(q, a)) return orient(a, b, x) > 0 && orient(d, a, x) > 0;
            if (same(q, b)) return orient(a, b, x) > 0 && orient(b, d, x) > 0;
            return orient(b, d, x) > 0 && orient(d, a, x) > 0;
          };
          if (into(qp) || into(qn)) empty = false;
          continue;
        }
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
