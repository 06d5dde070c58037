#pragma once
// Empty-space skipping for the 3-D DDA (docs/accel.md section 3).  From an empty cell
// whose forward box (CellTable::skip) is k >= 2 cells wide, dda_jump moves the walk to
// the first cell after the box in ONE step, landing in exactly the state (cell, linear,
// t_next, block countdowns) the cell-by-cell dda_step walk would reach, and reporting
// exactly the cells and sub-region entries that walk would count.  So images, ray
// statistics and the machine's forwarding are unchanged; only the work per empty cell
// goes.
//
// Why it is exact.  The walk takes the face crossings of the three axes in the order
// of (t, axis): per axis the crossing t = (plane - o) * inv_dir is non-decreasing in the
// cell, and argmin3 breaks ties to the lowest axis.  The walk therefore leaves the box
// through the box face with the smallest (t, axis), say axis x at time T, and by then
// has taken, on every other axis b, exactly the crossings with (t, b) < (T, x).  Those
// counts are found by comparing the very same crossing values the walk would compute
// (a position guess, then a search against the face table); nothing is located by
// rounding a point.  Inside the box every cell is empty, so the walk's only ways to stop
// there are its t_max (it ends at the cell holding t_max: the crossings with t <= t_max
// are taken) and leaving the grid after the box's last cell.
//
// Preconditions (the kernel's): the current cell is empty and no hit candidate is held
// (the walk would stop at a candidate's cell, which the jump does not look for).
// AllLocal (native): the box may span sub-regions; each boundary crossed counts one
// sub-region entry (the mailbox resets in between cost nothing: no tests happen).
// Otherwise (a worker of the machine): the box is clipped to the current sub-region, so
// a jump ends at the first cell of the next sub-region at the latest, where the kernel
// decides whether to forward the ray, with the state an uninterrupted walk would have.
#include <cstdint>

#include "accel/dda.h"

namespace transray::accel {

// The box size to jump with from the cell `linear` (0 or 1: do not jump).
template <class R>
inline std::int32_t dda_room(const DdaSetup<R>& s, std::int32_t linear) {
  return s.skip ? s.skip[linear] : 0;
}

namespace detail {

template <class R>
inline R crossing_t(const DdaSetup<R>& s, int a, std::int32_t c) {
  return plane_t(s.crossing[a][c], s.origin[a], s.inv_dir[a]);
}

// Along axis a from cell c0: the first i in [0, lim] whose crossing t_i fails `before`
// (which holds for a prefix: t_i is non-decreasing in i), given that t_lim fails it.
// Starts at the crossing count the position at time `at` suggests.  Sets t to t_i.
template <class R, class Before>
inline std::int32_t first_not_before(const Grid<R>& g, const DdaSetup<R>& s, int a, std::int32_t c0,
                                     std::int32_t lim, R at, Before before, R& t) {
  const std::int32_t step = s.step[a];
  R f = (s.origin[a] + at * s.dir[a] - g.planes[a][0]) * g.inv_cell[a];
  const R hi = static_cast<R>(g.cells.res[a]);
  if (!(f >= R(0))) f = R(0);  // also NaN
  if (f > hi) f = hi;
  const std::int32_t j = static_cast<std::int32_t>(f);
  std::int32_t i = step * (j - c0);
  i = i < 0 ? 0 : (i > lim ? lim : i);
  // Every index up to lim names a face inside the grid, and crossing lim fails `before`.
  t = crossing_t(s, a, c0 + step * i);
  if (before(t)) {
    do {
      ++i;
      t = crossing_t(s, a, c0 + step * i);
    } while (before(t));
  } else {
    while (i > 0) {
      const R tp = crossing_t(s, a, c0 + step * (i - 1));
      if (before(tp)) break;
      --i;
      t = tp;
    }
  }
  return i;
}

// Sub-region countdown of axis a at cell c (cells until the next block edge, this one
// included), as the kernel keeps it.
inline std::int32_t block_left(const CellTable& ct, const std::int32_t* sub, std::int32_t step, int a,
                               std::int32_t c) {
  const std::int32_t blk = ct.block[a], sc = sub[c];
  return step > 0 ? (sc + 1) * blk - c : c - sc * blk + 1;
}

template <class R>
inline std::uint32_t subregion_crossings(const DdaSetup<R>& s, const std::int32_t cell[3], const std::int32_t n[3]) {
  std::uint32_t k = 0;
  for (int a = 0; a < 3; ++a)
    if (n[a] != 0) {
      const std::int32_t d = s.sub[a][cell[a] + s.step[a] * n[a]] - s.sub[a][cell[a]];
      k += static_cast<std::uint32_t>(d < 0 ? -d : d);
    }
  return k;
}

}  // namespace detail

// One jump from the current (empty) cell over its forward box of `room` >= 2 cells
// (dda_room).  cell, linear, t_next and left are the kernel's walk registers (left[a]:
// cells until the next sub-region edge along a, the current one included).  Adds to
// `cells` the cells entered on the way (the final one not included: the kernel counts
// it) and to `entries` the sub-region entries on the way (the final cell's not
// included).  Returns end (the walk stopped inside the box or left the grid; state
// undefined) or same_subregion / new_subregion: the walk is at its next cell, in the
// same or a new sub-region (the kernel's usual sub-region step follows).
template <bool AllLocal, class R>
inline DdaStep dda_jump(const Grid<R>& g, const DdaSetup<R>& s, std::int32_t room, std::int32_t cell[3],
                        std::int32_t& linear, R t_next[3], std::int32_t left[3], std::uint64_t& cells,
                        std::uint64_t& entries) {
  const CellTable& ct = g.cells;
  const std::int32_t r = room - 1;
  std::int32_t m[3];  // crossings of each axis inside the box
  R tb[3];            // t of each axis's box-exit crossing (+inf for a still axis)
  for (int a = 0; a < 3; ++a) {
    const std::int32_t step = s.step[a];
    const std::int32_t lim = AllLocal ? (step > 0 ? ct.res[a] - 1 - cell[a] : cell[a]) : left[a] - 1;
    m[a] = step == 0 ? 0 : (r < lim ? r : lim);
    const R tc = detail::crossing_t(s, a, cell[a] + step * m[a]);  // a valid face even if m == 0
    tb[a] = m[a] != 0 ? tc : t_next[a];
  }
  const int x = detail::argmin3(tb);
  const R tx = tb[x];
  std::int32_t n[3];
  R tn[3];
  if (tx > s.t_max) {
    // t_max lies inside the box: the walk takes the crossings with t <= t_max and ends.
    const R tm = s.t_max;
    for (int a = 0; a < 3; ++a)
      n[a] = m[a] == 0 ? 0
                       : detail::first_not_before(g, s, a, cell[a], m[a], tm, [tm](R t) { return t <= tm; }, tn[a]);
    cells += static_cast<std::uint64_t>(n[0] + n[1] + n[2]);
    if (AllLocal) entries += detail::subregion_crossings(s, cell, n);
    return DdaStep::end;
  }
  // Only if every moving axis's crossing t overflowed to +inf (|d| near the smallest
  // normal) can a still axis win the argmin: end the walk rather than "step" it.
  if (s.step[x] == 0) return DdaStep::end;
  {
    // The other two axes; on equal t the lower axis is crossed first.
    const int b1 = x == 0 ? 1 : 0, b2 = x == 2 ? 1 : 2;
    // m == 0 (a still axis, or the box's edge): its next crossing is the box's, not before.
    n[x] = n[b1] = n[b2] = 0;
    tn[b1] = t_next[b1];
    tn[b2] = t_next[b2];
    if (m[b1] != 0)
      n[b1] = detail::first_not_before(g, s, b1, cell[b1], m[b1], tx,
                                       [tx, x, b1](R t) { return (t < tx) | ((b1 < x) & (t == tx)); }, tn[b1]);
    if (m[b2] != 0)
      n[b2] = detail::first_not_before(g, s, b2, cell[b2], m[b2], tx,
                                       [tx, x, b2](R t) { return (t < tx) | ((b2 < x) & (t == tx)); }, tn[b2]);
  }
  const std::int32_t cx = cell[x] + s.step[x] * (m[x] + 1);
  if (cx == s.stop[x]) {  // the box's last cell is the grid's last: the walk leaves
    n[x] = m[x];
    cells += static_cast<std::uint64_t>(n[0] + n[1] + n[2]);
    if (AllLocal) entries += detail::subregion_crossings(s, cell, n);
    return DdaStep::end;
  }
  n[x] = m[x] + 1;
  tn[x] = detail::crossing_t(s, x, cx);
  std::uint32_t crossed = 0;
  for (int a = 0; a < 3; ++a) {  // n == 0 leaves the axis as it is
    const std::int32_t c = cell[a] + s.step[a] * n[a];
    const std::int32_t* sub = s.sub[a];
    const std::int32_t d = sub[c] - sub[cell[a]];
    crossed += static_cast<std::uint32_t>(d < 0 ? -d : d);
    const std::int32_t fresh = detail::block_left(ct, sub, s.step[a], a, c);
    left[a] = d != 0 ? fresh : left[a] - n[a];
    linear += n[a] * s.dlinear[a];
    cell[a] = c;
    t_next[a] = tn[a];
  }
  cells += static_cast<std::uint64_t>(n[0] + n[1] + n[2] - 1);
  if (crossed == 0) return DdaStep::same_subregion;
  entries += crossed - 1;
  return DdaStep::new_subregion;
}

}  // namespace transray::accel
