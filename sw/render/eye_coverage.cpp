#include "render/eye_coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace transray::render {

std::uint32_t EyeCoverage::marked_count() const {
  if (all_) return slots_;
  std::uint32_t n = 0;
  for (std::uint64_t w : bits_) n += static_cast<std::uint32_t>(__builtin_popcountll(w));
  return n;
}

template <class R>
EyeCoverage EyeCoverage::build(const accel::Grid<R>& grid, const CameraFrame& cam, const FilmLayout& layout) {
  EyeCoverage c;
  const std::uint32_t sw = layout.slot_width(), sh = layout.slot_height();
  c.slots_ = sw * sh;
  const accel::CellTable& ct = grid.cells;
  double scale = 0;  // the scene's coordinate scale (rendering space: distance from the eye)
  for (int a = 0; a < 3; ++a)
    scale = std::max({scale, std::fabs(static_cast<double>(grid.planes[a].front())),
                      std::fabs(static_cast<double>(grid.planes[a].back()))});
  const double grow = 256.0 * static_cast<double>(std::numeric_limits<R>::epsilon()) * scale;
  // Below this depth a projection is not trusted (and a corner behind the eye has none).
  const double min_depth = 1e-9 * scale;
  const double px_pad = 1.0;
  // Slot (sx, sy)'s sample square is [bx - 0.5, bx + 0.5] with bx = sx - off (film.h).
  const double off = layout.corners ? 0.5 : 0.0;
  if (!(cam.pitch > 0) || !std::isfinite(scale) || !(scale > 0)) return c;  // off
  // Corner coordinates along each basis vector, per face index and side (the box grown
  // by `grow`): a corner's dot product with forward / right / up is a sum of three.
  struct Terms {
    std::vector<double> f, r, u;
  };
  Terms lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const std::size_t n = grid.planes[a].size();
    for (Terms* t : {&lo[a], &hi[a]}) {
      t->f.resize(n);
      t->r.resize(n);
      t->u.resize(n);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double p = static_cast<double>(grid.planes[a][i]);
      const double pl = p - grow, ph = p + grow;
      lo[a].f[i] = pl * cam.forward[a];
      lo[a].r[i] = pl * cam.right[a];
      lo[a].u[i] = pl * cam.up[a];
      hi[a].f[i] = ph * cam.forward[a];
      hi[a].r[i] = ph * cam.right[a];
      hi[a].u[i] = ph * cam.up[a];
    }
  }
  const double inv_pitch = 1.0 / cam.pitch;
  // Slot rectangles [x0, x1) x [y0, y1), bucketed by first row; marked by one sweep.
  struct Span {
    std::uint32_t x0, x1, y1;
  };
  std::vector<std::vector<Span>> starts(sh);
  for (std::int32_t z = 0; z < ct.res[2]; ++z)
    for (std::int32_t y = 0; y < ct.res[1]; ++y)
      for (std::int32_t x = 0; x < ct.res[0]; ++x) {
        const std::int32_t l = ct.linear(x, y, z);
        if (ct.offsets[l + 1] == ct.offsets[l]) continue;  // empty cell
        double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
        int behind = 0;
        bool unbounded = false;
        for (int k = 0; k < 8; ++k) {
          const Terms& tx = (k & 1) ? hi[0] : lo[0];
          const Terms& ty = (k & 2) ? hi[1] : lo[1];
          const Terms& tz = (k & 4) ? hi[2] : lo[2];
          const std::size_t ix = static_cast<std::size_t>(x + ((k & 1) ? 1 : 0));
          const std::size_t iy = static_cast<std::size_t>(y + ((k & 2) ? 1 : 0));
          const std::size_t iz = static_cast<std::size_t>(z + ((k & 4) ? 1 : 0));
          const double depth = tx.f[ix] + ty.f[iy] + tz.f[iz];
          if (depth < 0) {
            ++behind;
            continue;
          }
          if (!(depth > min_depth)) {
            unbounded = true;
            continue;
          }
          const double s = inv_pitch / depth;
          const double px = cam.cx + (tx.r[ix] + ty.r[iy] + tz.r[iz]) * s;
          const double py = cam.cy - (tx.u[ix] + ty.u[iy] + tz.u[iz]) * s;
          x0 = std::min(x0, px);
          x1 = std::max(x1, px);
          y0 = std::min(y0, py);
          y1 = std::max(y1, py);
        }
        if (behind == 8) continue;  // wholly behind the eye: no eye ray gets there
        if (behind != 0 || unbounded || !std::isfinite(x0 + x1 + y0 + y1)) {
          c.all_ = true;  // reaches the eye plane: no bounded footprint
          return c;
        }
        // Slots whose sample square meets the padded rectangle.
        const double sx0 = std::ceil(x0 - px_pad - 0.5 + off), sx1 = std::floor(x1 + px_pad + 0.5 + off);
        const double sy0 = std::ceil(y0 - px_pad - 0.5 + off), sy1 = std::floor(y1 + px_pad + 0.5 + off);
        if (sx1 < 0 || sy1 < 0 || sx0 > sw - 1.0 || sy0 > sh - 1.0) continue;  // off the image
        const auto ax0 = static_cast<std::size_t>(std::max(0.0, sx0));
        const auto ax1 = static_cast<std::size_t>(std::min(sw - 1.0, sx1)) + 1;
        const auto ay0 = static_cast<std::size_t>(std::max(0.0, sy0));
        const auto ay1 = static_cast<std::size_t>(std::min(sh - 1.0, sy1)) + 1;
        starts[ay0].push_back(Span{static_cast<std::uint32_t>(ax0), static_cast<std::uint32_t>(ax1),
                                   static_cast<std::uint32_t>(ay1)});
      }
  // Row sweep: a column difference array holds the rectangles covering the current row
  // (added at their first row, removed after their last); its prefix sum marks the row.
  c.bits_.assign((std::size_t{c.slots_} + 63) / 64, 0);
  std::vector<std::int32_t> col(sw + 1, 0);
  std::vector<std::vector<Span>> ends(sh + 1);
  for (std::uint32_t y = 0; y < sh; ++y) {
    for (const Span& r : starts[y]) {
      ++col[r.x0];
      --col[r.x1];
      ends[r.y1].push_back(r);
    }
    for (const Span& r : ends[y]) {
      --col[r.x0];
      ++col[r.x1];
    }
    std::int32_t run = 0;
    for (std::uint32_t x = 0; x < sw; ++x) {
      run += col[x];
      if (run > 0) {
        const std::size_t i = std::size_t{y} * sw + x;
        c.bits_[i >> 6] |= std::uint64_t{1} << (i & 63);
      }
    }
  }
  c.all_ = false;
  return c;
}

template EyeCoverage EyeCoverage::build(const accel::Grid<float>&, const CameraFrame&, const FilmLayout&);
template EyeCoverage EyeCoverage::build(const accel::Grid<double>&, const CameraFrame&, const FilmLayout&);

}  // namespace transray::render
