#pragma once
// 3-D DDA over the grid's cells (Amanatides & Woo 1987), written so that a ray can be
// stopped at any cell, its DdaState copied into a message, and resumed on another
// processor with bit-identical results (docs/accel.md).
//
// Traversal loop (renderer and firmware):
//
//   DdaSetup<R> s; DdaState<R> st; R t_enter;
//   if (dda_begin(grid, ray, t_max, s, st, t_enter)) {
//     mailbox.next();                                   // new ray
//     for (;;) {
//       const R t_exit = dda_exit(st);                  // exit t of the current cell
//       for (p in cell st.linear) if (mailbox.first_visit(p)) test p, keep the nearest hit
//       if (best_t <= t_exit) break;                    // hit inside this cell: done
//       const DdaStep k = dda_step(grid, s, st);
//       if (k == DdaStep::end) break;                   // left the grid or passed t_max
//       if (k == DdaStep::new_subregion) mailbox.next();// per sub-region mailbox reset
//     }
//   }
//
// With a mailbox the nearest hit must be kept across cells even when it lies beyond the
// current cell's exit (pbrt's GridAccel), because the primitive is not re-tested in the
// next cell of the same sub-region.
//
// Tie rule: the axis stepped is the one with the smallest t_next; equal t_next go to the
// lowest axis (x before y before z).  A point exactly on a cell face belongs to the cell
// the ray moves into along that axis (the upper cell when the direction component is 0).
// Both rules depend only on the ray and the canonical face table, never on the processor.
#include <cmath>
#include <cstdint>
#include <limits>

#include "accel/grid.h"
#include "rt/ray.h"

namespace transray::accel {

// Per-ray invariants, recomputed from the ray by dda_setup (identically everywhere).
template <class R>
struct DdaSetup {
  R origin[3];
  R dir[3];           // d, 0 where the axis never steps (only guesses use it: accel/skip.h)
  R inv_dir[3];       // 1/d, 0 where d == 0 (that axis never steps)
  int32_t step[3];    // +1, -1, or 0
  int32_t face[3];    // 1 if step > 0 else 0: face index of the next crossing = cell + face
  int32_t stop[3];    // cell coordinate that means "left the grid": res or -1 (unused if step 0)
  int32_t dlinear[3]; // step * stride
  R t_max;
  // Into the grid's tables (valid while the grid lives; never sent): the face crossed
  // next from cell c is crossing[a][c], the sub-region coordinate of cell c is sub[a][c].
  const R* crossing[3];
  const int32_t* sub[3];
  // The skip table of this ray's octant (CellTable::skip; accel/skip.h), or null.
  const uint8_t* skip;
};

// The whole mutable state of a ray's walk: POD, copy it into a ray message.
template <class R>
struct DdaState {
  int32_t cell[3];
  int32_t linear;     // grid.cells.linear(cell)
  R t_next[3];        // t of the next face crossing per axis; +inf where the axis never steps
};

enum class DdaStep : int32_t { end = 0, same_subregion = 1, new_subregion = 2 };

namespace detail {
template <class R>
inline R plane_t(R plane, R origin, R inv_dir) { return (plane - origin) * inv_dir; }
// Lowest axis wins ties.
template <class R>
inline int argmin3(const R t[3]) {
  return (t[0] <= t[1]) ? ((t[0] <= t[2]) ? 0 : 2) : ((t[1] <= t[2]) ? 1 : 2);
}
}  // namespace detail

namespace detail {
// dda_setup with the reciprocals 1/d already computed (dda_begin's slab test needs them
// first): the same setup, bit for bit.
template <class R>
inline void dda_setup_inv(const Grid<R>& g, const rt::Ray<R>& ray, R t_max, const R inv_d[3], DdaSetup<R>& s) {
  const CellTable& ct = g.cells;
  unsigned octant = 0;
  for (int a = 0; a < 3; ++a) {
    const R d = ray.direction[a];
    s.origin[a] = ray.origin[a];
    // Zero, NaN, and a component so small that 1/d overflows (it moves the ray by nothing
    // over any finite t; (plane - o) * inf could be 0 * inf = NaN): the axis never steps.
    const R inv = inv_d[a];
    const bool moves = std::fabs(inv) <= std::numeric_limits<R>::max();
    const bool up = d > R(0);
    const int32_t step = moves ? (up ? 1 : -1) : 0;
    s.step[a] = step;
    s.face[a] = step > 0 ? 1 : 0;
    s.stop[a] = step > 0 ? ct.res[a] : -1;
    s.inv_dir[a] = moves ? inv : R(0);
    s.dir[a] = moves ? d : R(0);
    s.dlinear[a] = step * ct.stride[a];
    s.crossing[a] = g.planes[a].data() + s.face[a];
    s.sub[a] = ct.sub_coord[a].data();
    octant |= step < 0 ? (1u << a) : 0u;
  }
  s.t_max = t_max;
  const std::size_t n = static_cast<std::size_t>(ct.cell_count());
  s.skip = ct.skip.size() == 8 * n ? ct.skip.data() + octant * n : nullptr;
}
}  // namespace detail

template <class R>
inline void dda_setup(const Grid<R>& g, const rt::Ray<R>& ray, R t_max, DdaSetup<R>& s) {
  const R inv[3] = {R(1) / ray.direction[0], R(1) / ray.direction[1], R(1) / ray.direction[2]};
  detail::dda_setup_inv(g, ray, t_max, inv, s);
}

// Enters the grid.  Returns false if the ray misses the (padded) box within [0, t_max],
// has a zero or non-finite direction, or a non-finite origin (s and t_enter are then
// unspecified).  On success s is dda_setup's, st is the first cell and t_enter the
// parameter where the ray enters it (0 if the origin is inside).  The box test is
// conservative: t_far is enlarged by pbrt's 1 + 2*gamma(3).  The slab test comes first
// and needs only the reciprocals, so a ray that misses the box (most eye rays of a
// small object, shadow rays from a global floor) pays nothing for the rest of the setup.
template <class R>
inline bool dda_begin(const Grid<R>& g, const rt::Ray<R>& ray, R t_max, DdaSetup<R>& s,
                      DdaState<R>& st, R& t_enter) {
  const R inf = std::numeric_limits<R>::infinity();
  const R big = std::numeric_limits<R>::max();
  if (!(t_max >= R(0))) return false;
  constexpr R u = std::numeric_limits<R>::epsilon() / 2;
  constexpr R grow = R(1) + R(2) * (R(3) * u / (R(1) - R(3) * u));
  const R inv[3] = {R(1) / ray.direction[0], R(1) / ray.direction[1], R(1) / ray.direction[2]};
  R t0 = R(0), t1 = t_max;
  R tn[3];
  bool moves_any = false;
  for (int a = 0; a < 3; ++a) {
    const R o = ray.origin[a];
    if (!(o == o) || o == inf || o == -inf) return false;
    if (!(std::fabs(ray.direction[a]) <= big)) return false;  // NaN or inf
    const int32_t n = g.cells.res[a];
    const R lo = g.planes[a][0], hi = g.planes[a][n];
    if (!(std::fabs(inv[a]) <= big)) {  // the axis never steps (dda_setup's rule)
      if (o < lo || o > hi) return false;
      tn[a] = -inf;
      continue;
    }
    moves_any = true;
    R a_near = detail::plane_t(lo, o, inv[a]);
    R a_far = detail::plane_t(hi, o, inv[a]);
    if (ray.direction[a] < R(0)) { const R tmp = a_near; a_near = a_far; a_far = tmp; }
    a_far *= grow;
    tn[a] = a_near;
    if (a_near > t0) t0 = a_near;
    if (a_far < t1) t1 = a_far;
    if (!(t0 <= t1)) return false;
  }
  if (!moves_any) return false;
  detail::dda_setup_inv(g, ray, t_max, inv, s);
  t_enter = t0;
  for (int a = 0; a < 3; ++a) {
    const int32_t n = g.cells.res[a];
    int32_t c;
    if (t0 > R(0) && tn[a] == t0) {
      c = s.step[a] > 0 ? 0 : n - 1;  // entered through this axis's face (exact, incl. edges/corners)
    } else {
      const R x = (t0 > R(0) && s.step[a] != 0) ? s.origin[a] + t0 * ray.direction[a] : s.origin[a];
      c = g.locate(a, x, s.step[a] < 0);
    }
    st.cell[a] = c;
    st.t_next[a] = s.step[a] == 0 ? inf
                                  : detail::plane_t(g.planes[a][c + s.face[a]], s.origin[a], s.inv_dir[a]);
  }
  st.linear = g.cells.linear(st.cell);
  return true;
}

// Exit parameter of the current cell (the renderer accepts a hit in this cell only if
// t <= this).  May exceed t_max.
template <class R>
inline R dda_exit(const DdaState<R>& st) {
  return st.t_next[detail::argmin3(st.t_next)];
}

// Advances one cell.  end: the ray leaves the grid, or its t_max lies inside the current
// cell (the state is then unchanged).  Otherwise tells whether the new cell is in another
// sub-region than the old one (reset the mailbox; on the machine, maybe hand the ray on).
template <class R>
inline DdaStep dda_step(const Grid<R>& /*g: tables reached through s*/, const DdaSetup<R>& s, DdaState<R>& st) {
  const int a = detail::argmin3(st.t_next);
  if (st.t_next[a] > s.t_max) return DdaStep::end;
  const int32_t old = st.cell[a];
  const int32_t c = old + s.step[a];
  if (c == s.stop[a]) return DdaStep::end;
  st.cell[a] = c;
  st.linear += s.dlinear[a];
  st.t_next[a] = detail::plane_t(s.crossing[a][c], s.origin[a], s.inv_dir[a]);
  const int32_t* sc = s.sub[a];
  return sc[c] != sc[old] ? DdaStep::new_subregion : DdaStep::same_subregion;
}

// Rebuilds the whole state from the cell alone: every t_next is, at all times, the
// crossing formula of the current cell, so the result is bit-identical to the state
// the sender had (a ray message may carry just the three cell coordinates).
template <class R>
inline DdaState<R> dda_restore(const Grid<R>& g, const DdaSetup<R>& s, const int32_t cell[3]) {
  DdaState<R> st;
  for (int a = 0; a < 3; ++a) {
    st.cell[a] = cell[a];
    st.t_next[a] = s.step[a] == 0 ? std::numeric_limits<R>::infinity()
                                  : detail::plane_t(s.crossing[a][cell[a]], s.origin[a], s.inv_dir[a]);
  }
  st.linear = g.cells.linear(st.cell);
  return st;
}

// Resumes a copied state on another processor: recompute the setup from the ray message
// (same ray, same t_max) and continue with dda_step; nothing else is needed.
template <class R>
inline void dda_resume(const Grid<R>& g, const rt::Ray<R>& ray, R t_max, DdaSetup<R>& s) {
  dda_setup(g, ray, t_max, s);
}

}  // namespace transray::accel
