#pragma once
// Uniform cell grid over the scene box (docs/accel.md).  The grid is the renderer's
// acceleration structure and, cut into sub-regions, the distributed machine's regions.
//
// Primitive identity is an index 0..N-1 into the caller's primitive array.  Cells hold
// primitive indices in CSR form (offsets + items), each cell's list ascending, so a cell's
// intersection order is the same natively and on every processor.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "accel/paged_vector.h"
#include "rt/bounds.h"
#include "rt/vec.h"

namespace transray::accel {

struct GridOptions {
  // Woo's heuristic: about density * N cells in all, cubes scaled to the box aspect.
  double density = 3.0;  // measured on the SPD scenes: 3 beats 5 and 8 (docs/accel.md)
  int32_t max_axis_cells = 256;    // per-axis clamp (before rounding to sub-regions)
  int64_t max_cells = int64_t{1} << 22;
  // Requested sub-region division per axis; an axis with fewer cells gets one sub-region
  // per cell.  Each axis's cell count is rounded to the nearest multiple of its division.
  std::array<int32_t, 3> subregions{8, 8, 8};
};

// The integer part of the grid: resolution, sub-region layout and the cell lists.  Not
// templated, so regions and allocation (region_map.h) are independent of the real type.
struct CellTable {
  std::array<int32_t, 3> res{1, 1, 1};     // cells per axis
  std::array<int32_t, 3> sub{1, 1, 1};     // sub-regions per axis (res % sub == 0)
  std::array<int32_t, 3> block{1, 1, 1};   // cells per sub-region per axis (res / sub)
  std::array<int32_t, 3> stride{1, 1, 1};  // linear cell index = x*stride0 + y*stride1 + z*stride2
  std::array<std::vector<int32_t>, 3> sub_coord;  // per axis: cell coordinate -> sub-region coordinate
  paged_vector<uint32_t> offsets;  // cell_count() + 1 entries
  paged_vector<uint32_t> items;    // primitive indices, ascending within a cell
  // Empty-space skipping (accel/skip.h, docs/accel.md section 3): for each octant o of
  // the walking direction (bit a set when axis a steps down) and cell c,
  // skip[o * cell_count() + c] = the largest k <= 255 such that the box of k x k x k
  // cells from c toward octant o (clipped to the grid) holds no primitive; 0 for a
  // non-empty cell.  A function of the cell lists only: build_grid fills it; make_grid
  // leaves it all 0 (no skipping); whoever rewrites the lists of the full grid must call
  // compute_skip.  Restricted databases (firmware/setup.cpp) leave it empty: their walks
  // go cell by cell, which reaches the same states with the same counts.
  std::vector<uint8_t> skip;

  int32_t cell_count() const { return res[0] * res[1] * res[2]; }
  int32_t subregion_count() const { return sub[0] * sub[1] * sub[2]; }
  int32_t linear(int32_t x, int32_t y, int32_t z) const { return x + y * stride[1] + z * stride[2]; }
  int32_t linear(const int32_t c[3]) const { return linear(c[0], c[1], c[2]); }
  // Sub-region id = sx + sub0 * (sy + sub1 * sz); cheap (three table loads).
  int32_t subregion_of(const int32_t c[3]) const {
    return sub_coord[0][c[0]] + sub[0] * (sub_coord[1][c[1]] + sub[1] * sub_coord[2][c[2]]);
  }
  std::array<int32_t, 3> subregion_coords(int32_t s) const {
    return {s % sub[0], (s / sub[0]) % sub[1], s / (sub[0] * sub[1])};
  }
  int32_t subregion_id(int32_t sx, int32_t sy, int32_t sz) const { return sx + sub[0] * (sy + sub[1] * sz); }
  const uint32_t* cell_begin(int32_t linear_cell) const { return items.data() + offsets[linear_cell]; }
  const uint32_t* cell_end(int32_t linear_cell) const { return items.data() + offsets[linear_cell + 1]; }
  // Linear indices of the cells of sub-region s, z-major as linear().
  std::vector<int32_t> cells_of_subregion(int32_t s) const;
  // Sorted unique primitives of one sub-region (union of its cells).
  std::vector<uint32_t> primitives_of_subregion(int32_t s) const;
};

template <class R>
struct Grid {
  rt::Bounds3<R> box;                       // padded scene box; box.lo == planes[a][0], box.hi == planes[a][res]
  std::array<std::vector<R>, 3> planes;     // canonical cell-face coordinates, res[a] + 1 per axis, ascending
  std::array<R, 3> inv_cell{1, 1, 1};       // res / extent: only a first guess for locating a point
  R pad = 0;                                // how far primitive bounds were enlarged on insertion
  CellTable cells;

  const std::array<int32_t, 3>& res() const { return cells.res; }
  // Cell of a coordinate along one axis: the j with planes[j] <= x < planes[j+1] when
  // toward_negative is false, planes[j] < x <= planes[j+1] when true (a point on a face
  // belongs to the cell the ray moves into); clamped to [0, res-1].
  int32_t locate(int axis, R x, bool toward_negative) const {
    const int32_t n = cells.res[axis];
    const R* p = planes[axis].data();
    const R f = (x - p[0]) * inv_cell[axis];
    int32_t j = 0;
    if (f >= R(n)) j = n - 1;
    else if (f > R(0)) j = static_cast<int32_t>(f);  // f > 0: truncation is floor
    // The guess can be one off through rounding; the face table decides.
    if (!toward_negative) {
      while (j > 0 && x < p[j]) --j;
      while (j < n - 1 && x >= p[j + 1]) ++j;
    } else {
      while (j > 0 && x <= p[j]) --j;
      while (j < n - 1 && x > p[j + 1]) ++j;
    }
    return j;
  }
  rt::Bounds3<R> cell_bounds(int32_t x, int32_t y, int32_t z) const {
    return {{planes[0][x], planes[1][y], planes[2][z]}, {planes[0][x + 1], planes[1][y + 1], planes[2][z + 1]}};
  }
};

// Optional exact refinement: called for each (primitive, cell) pair whose padded bounds
// overlap, with the cell's box grown by the grid's pad; return false to leave the
// primitive out of that cell.  It must be conservative: false only if the primitive
// certainly misses that grown box (accel/overlap.h has triangle and sphere tests).
template <class R>
using CellFilter = std::function<bool(uint32_t prim, const rt::Bounds3<R>& cell_box)>;

// Builds the grid over the union of `bounds` (one entry per primitive, index = identity).
// Bounds are padded by 32 ulps of the scene's coordinate scale before insertion, and the
// box by twice that, so every primitive lands inside and traversal rounding never loses a
// hit (docs/accel.md).  An empty list gives one cell over [-1, 1]^3.  Non-finite bounds
// are rejected with std::invalid_argument naming the primitive index.
template <class R>
Grid<R> build_grid(const std::vector<rt::Bounds3<R>>& bounds, const GridOptions& options = {},
                   const CellFilter<R>& filter = {});

// An empty grid with exactly this box, resolution and sub-region division (res % sub
// must be 0): faces, tables and an empty cell index.  build_grid starts from this; the
// firmware can use it for a coarse DDA over regions.
template <class R>
Grid<R> make_grid(const rt::Bounds3<R>& box, const std::array<int32_t, 3>& res,
                  const std::array<int32_t, 3>& sub);

// Fills cells.skip from cells.offsets (8 bytes per cell; one raster pass per octant).
void compute_skip(CellTable& cells);

// Woo resolution before rounding to the sub-region division (exposed for tests and docs).
std::array<int32_t, 3> woo_resolution(const std::array<double, 3>& extent, std::size_t n,
                                      const GridOptions& options);

extern template struct Grid<float>;
extern template struct Grid<double>;
extern template Grid<float> make_grid(const rt::Bounds3<float>&, const std::array<int32_t, 3>&,
                                      const std::array<int32_t, 3>&);
extern template Grid<double> make_grid(const rt::Bounds3<double>&, const std::array<int32_t, 3>&,
                                       const std::array<int32_t, 3>&);
extern template Grid<float> build_grid(const std::vector<rt::Bounds3<float>>&, const GridOptions&,
                                       const CellFilter<float>&);
extern template Grid<double> build_grid(const std::vector<rt::Bounds3<double>>&, const GridOptions&,
                                        const CellFilter<double>&);

}  // namespace transray::accel
