#include "accel/grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace transray::accel {

std::vector<int32_t> CellTable::cells_of_subregion(int32_t s) const {
  const std::array<int32_t, 3> sc = subregion_coords(s);
  std::vector<int32_t> out;
  out.reserve(static_cast<std::size_t>(block[0]) * block[1] * block[2]);
  for (int32_t z = sc[2] * block[2]; z < (sc[2] + 1) * block[2]; ++z)
    for (int32_t y = sc[1] * block[1]; y < (sc[1] + 1) * block[1]; ++y)
      for (int32_t x = sc[0] * block[0]; x < (sc[0] + 1) * block[0]; ++x) out.push_back(linear(x, y, z));
  return out;
}

std::vector<uint32_t> CellTable::primitives_of_subregion(int32_t s) const {
  std::vector<uint32_t> out;
  for (int32_t c : cells_of_subregion(s)) out.insert(out.end(), cell_begin(c), cell_end(c));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void compute_skip(CellTable& t) {
  const int32_t n = t.cell_count();
  t.skip.assign(static_cast<std::size_t>(n) * 8, 0);
  if (t.offsets.size() != static_cast<std::size_t>(n) + 1) return;  // no lists: no skipping
  const int32_t rx = t.res[0], ry = t.res[1], rz = t.res[2];
  // Work array with one layer of 255 ("outside the grid") beyond the far side of every
  // axis, so the 7 forward neighbours are at fixed offsets with no bounds checks.
  const int32_t px = rx + 1, py = ry + 1, pz = rz + 1;
  std::vector<uint8_t> d(static_cast<std::size_t>(px) * py * pz);
  for (int o = 0; o < 8; ++o) {
    // Forward box of cell c toward o: {c} and the forward boxes of its 7 forward
    // neighbours, one smaller; so D(c) = 0 if c holds primitives, else 1 + min D over
    // the forward neighbours (outside the grid counts as 255), saturated.  In the work
    // array the octant is mirrored to +x+y+z; cells are visited from the far corner.
    const bool fx = o & 1, fy = o & 2, fz = o & 4;  // axis steps down: mirrored
    std::fill(d.begin(), d.end(), uint8_t{255});
    const std::ptrdiff_t sy = px, sz = static_cast<std::ptrdiff_t>(px) * py;
    const std::ptrdiff_t nb[7] = {1, sy, 1 + sy, sz, 1 + sz, sy + sz, 1 + sy + sz};
    uint8_t* out = t.skip.data() + static_cast<std::size_t>(o) * static_cast<std::size_t>(n);
    for (int32_t z = rz - 1; z >= 0; --z)
      for (int32_t y = ry - 1; y >= 0; --y) {
        const int32_t gz = fz ? rz - 1 - z : z, gy = fy ? ry - 1 - y : y;
        const int32_t row = t.linear(0, gy, gz);
        uint8_t* p = d.data() + z * sz + y * sy;
        for (int32_t x = rx - 1; x >= 0; --x) {
          const int32_t gx = fx ? rx - 1 - x : x;
          const int32_t c = row + gx;
          uint8_t v = 0;
          if (t.offsets[static_cast<std::size_t>(c) + 1] == t.offsets[static_cast<std::size_t>(c)]) {
            uint8_t* q = p + x;
            int m = q[nb[0]];
            for (int e = 1; e < 7; ++e) m = std::min<int>(m, q[nb[e]]);
            v = static_cast<uint8_t>(std::min(255, m + 1));
          }
          p[x] = v;
          out[c] = v;
        }
      }
  }
}

std::array<int32_t, 3> woo_resolution(const std::array<double, 3>& extent, std::size_t n,
                                      const GridOptions& o) {
  std::array<int32_t, 3> res{1, 1, 1};
  const double emax = std::max({extent[0], extent[1], extent[2]});
  if (!(emax > 0) || n == 0) return res;
  // An axis much thinner than the others gets one cell; the others share the cells as
  // squares or cubes (a flat scene would otherwise get a huge cell count).
  bool thick[3];
  int dims = 0;
  double prod = 1;
  for (int a = 0; a < 3; ++a) {
    thick[a] = extent[a] > emax * 1e-3;
    if (thick[a]) { ++dims; prod *= extent[a]; }
  }
  const double target = std::max(1.0, o.density * static_cast<double>(n));
  double k = std::pow(target / prod, 1.0 / dims);
  for (int pass = 0; pass < 8; ++pass) {
    int64_t total = 1;
    for (int a = 0; a < 3; ++a) {
      int64_t r = thick[a] ? static_cast<int64_t>(std::llround(extent[a] * k)) : 1;
      r = std::clamp<int64_t>(r, 1, std::max<int32_t>(1, o.max_axis_cells));
      res[a] = static_cast<int32_t>(r);
      total *= r;
    }
    if (total <= std::max<int64_t>(1, o.max_cells)) break;
    k *= std::pow(static_cast<double>(o.max_cells) / static_cast<double>(total), 1.0 / dims) * 0.999;
  }
  return res;
}

template <class R>
Grid<R> make_grid(const rt::Bounds3<R>& box, const std::array<int32_t, 3>& res,
                  const std::array<int32_t, 3>& sub) {
  Grid<R> g;
  g.box = box;
  CellTable& t = g.cells;
  for (int a = 0; a < 3; ++a) {
    if (res[a] < 1 || sub[a] < 1 || res[a] % sub[a] != 0)
      throw std::invalid_argument("make_grid: axis " + std::to_string(a) + ": resolution " +
                                  std::to_string(res[a]) + " is not a positive multiple of " +
                                  std::to_string(sub[a]) + " sub-regions");
    if (!(box.lo[a] <= box.hi[a]) || !std::isfinite(box.lo[a]) || !std::isfinite(box.hi[a]))
      throw std::invalid_argument("make_grid: box is empty or not finite on axis " + std::to_string(a));
    t.res[a] = res[a];
    t.sub[a] = sub[a];
    t.block[a] = res[a] / sub[a];
  }
  if (int64_t{res[0]} * res[1] * res[2] > (int64_t{1} << 30))
    throw std::invalid_argument("make_grid: too many cells");
  t.stride = {1, t.res[0], t.res[0] * t.res[1]};
  for (int a = 0; a < 3; ++a) {
    const int32_t r = t.res[a];
    t.sub_coord[a].resize(r);
    for (int32_t c = 0; c < r; ++c) t.sub_coord[a][c] = c / t.block[a];
    // Canonical faces, computed once in double and rounded: monotone, ends exact.
    std::vector<R>& p = g.planes[a];
    p.resize(r + 1);
    const double l = g.box.lo[a], h = g.box.hi[a];
    for (int32_t j = 0; j <= r; ++j) p[j] = static_cast<R>(l + (h - l) * j / r);
    p[0] = g.box.lo[a];
    p[r] = g.box.hi[a];
    const R e = g.box.hi[a] - g.box.lo[a];
    g.inv_cell[a] = e > R(0) ? static_cast<R>(r) / e : R(0);
  }
  t.offsets.assign(static_cast<std::size_t>(t.cell_count()) + 1, 0u);
  t.skip.assign(static_cast<std::size_t>(t.cell_count()) * 8, 0);  // no skipping until lists exist
  return g;
}

template <class R>
Grid<R> build_grid(const std::vector<rt::Bounds3<R>>& bounds, const GridOptions& options,
                   const CellFilter<R>& filter) {
  Grid<R> g;
  const std::size_t n = bounds.size();
  if (n > std::numeric_limits<uint32_t>::max() / 2)
    throw std::invalid_argument("build_grid: too many primitives");
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) { lo[a] = -1; hi[a] = 1; }
  if (n > 0) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::numeric_limits<double>::infinity();
      hi[a] = -lo[a];
    }
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        const double l = bounds[i].lo[a], h = bounds[i].hi[a];
        if (!std::isfinite(l) || !std::isfinite(h) || l > h)
          throw std::invalid_argument("build_grid: primitive " + std::to_string(i) +
                                      " has non-finite or inverted bounds on axis " + std::to_string(a));
        lo[a] = std::min(lo[a], l);
        hi[a] = std::max(hi[a], h);
      }
  }
  // Padding: 32 ulps of the coordinate scale covers the DDA's rounding (docs/accel.md).
  double scale = 0;
  for (int a = 0; a < 3; ++a) scale = std::max({scale, std::fabs(lo[a]), std::fabs(hi[a]), hi[a] - lo[a]});
  R pad = static_cast<R>(32.0 * static_cast<double>(std::numeric_limits<R>::epsilon()) * scale);
  if (!(pad > R(0))) pad = R(1e-3);
  g.pad = pad;
  for (int a = 0; a < 3; ++a) {
    g.box.lo[a] = static_cast<R>(lo[a]) - R(2) * pad;
    g.box.hi[a] = static_cast<R>(hi[a]) + R(2) * pad;
  }

  std::array<double, 3> extent;
  for (int a = 0; a < 3; ++a) extent[a] = static_cast<double>(g.box.hi[a]) - static_cast<double>(g.box.lo[a]);
  std::array<int32_t, 3> res = woo_resolution(extent, n, options), sub;
  for (int a = 0; a < 3; ++a) {
    // Nearest multiple of the division (at least one block): rounding always up would
    // nearly double the cells of a small grid.
    sub[a] = std::min(std::max<int32_t>(1, options.subregions[a]), res[a]);
    res[a] = std::max<int32_t>(1, (res[a] + sub[a] / 2) / sub[a]) * sub[a];
  }
  {
    const R keep_pad = g.pad;
    g = make_grid(g.box, res, sub);
    g.pad = keep_pad;
  }
  CellTable& t = g.cells;

  // Insertion: (cell, prim) pairs in primitive order, then a stable counting sort by cell,
  // so each cell's list is ascending.
  std::vector<uint32_t> pair_cell, pair_prim;
  pair_cell.reserve(n * 2);
  pair_prim.reserve(n * 2);
  for (std::size_t i = 0; i < n; ++i) {
    int32_t c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
      c0[a] = g.locate(a, bounds[i].lo[a] - pad, false);
      c1[a] = g.locate(a, bounds[i].hi[a] + pad, true);
    }
    for (int32_t z = c0[2]; z <= c1[2]; ++z)
      for (int32_t y = c0[1]; y <= c1[1]; ++y)
        for (int32_t x = c0[0]; x <= c1[0]; ++x) {
          if (filter) {
            rt::Bounds3<R> cb = g.cell_bounds(x, y, z);
            for (int a = 0; a < 3; ++a) {
              cb.lo[a] -= pad;
              cb.hi[a] += pad;
            }
            if (!filter(static_cast<uint32_t>(i), cb)) continue;
          }
          pair_cell.push_back(static_cast<uint32_t>(t.linear(x, y, z)));
          pair_prim.push_back(static_cast<uint32_t>(i));
        }
  }
  const int32_t cells = t.cell_count();
  t.offsets.assign(static_cast<std::size_t>(cells) + 1, 0u);
  for (uint32_t c : pair_cell) ++t.offsets[c + 1];
  for (int32_t c = 0; c < cells; ++c) t.offsets[c + 1] += t.offsets[c];
  t.items.resize(pair_cell.size());
  std::vector<uint32_t> fill(t.offsets.begin(), t.offsets.end() - 1);
  for (std::size_t k = 0; k < pair_cell.size(); ++k) t.items[fill[pair_cell[k]]++] = pair_prim[k];
  compute_skip(t);
  return g;
}

template struct Grid<float>;
template struct Grid<double>;
template Grid<float> make_grid(const rt::Bounds3<float>&, const std::array<int32_t, 3>&,
                               const std::array<int32_t, 3>&);
template Grid<double> make_grid(const rt::Bounds3<double>&, const std::array<int32_t, 3>&,
                                const std::array<int32_t, 3>&);
template Grid<float> build_grid(const std::vector<rt::Bounds3<float>>&, const GridOptions&,
                                const CellFilter<float>&);
template Grid<double> build_grid(const std::vector<rt::Bounds3<double>>&, const GridOptions&,
                                 const CellFilter<double>&);

}  // namespace transray::accel
