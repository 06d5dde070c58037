#pragma once
// The ray kernel: a pure function of (ray message, local database) that walks the grid,
// intersects, shades and emits.  The native renderer and the distributed firmware run
// this very code; they differ only in the Sink (what "local", "forward", "spawn" and
// "contribute" mean), so the simulated machine reproduces the native image bit for bit.
//
//   launch<R, Fx>(db, params, msg, sink, stats)   a NEW ray (eye or spawned): counts it,
//       tests it against the database's global primitives (database.h; the result
//       travels in the message as t_max + global_prim), enters the grid (DDA begin); a
//       ray that misses the grid box is finished on the spot (shaded global hit,
//       background or unblocked light); otherwise sink.spawn(msg) gets it, its DDA
//       state at its first cell (whose sub-region decides where it is processed).
//   process(db, params, msg, mailbox, sink, stats)   walks msg from its current cell
//       (which must be in a local sub-region) until it hits, misses, or its next cell's
//       sub-region is not local (sink.forward(msg), DDA state inside).
//
// Sink concept (all called synchronously from the kernel):
//   static constexpr bool all_local;              true: never asks local(), never forwards
//   bool local(std::int32_t subregion);           is this sub-region's database here?
//   void forward(const RayMessage<R>& msg);       msg leaves for msg.dda's sub-region
//   void spawn(const RayMessage<R>& msg);         a new ray to process (its first cell)
//   void contribute(std::uint32_t slot, const rt::Vec3<R>& rgb);
//
// Semantics that are part of the bit-exact contract:
//  - The mailbox is reset whenever the ray enters a sub-region (also on each process()
//    call), and a nearest-hit candidate found beyond the current cell is NOT carried
//    across a sub-region boundary: the grid pads every primitive so its hit lies in a
//    cell that lists it, and the primitive is re-tested there after the reset.  So a
//    message carries no hit state and no sub-region order dependence.
//  - Shadow rays stop at the first blocker with t < 1 (any hit, no nearest search).
//  - A sink may hold a shadow cache (shadow_cache.h: `ShadowCache* shadow_cache`, null
//    for none): a shadow ray then tests the light's last blocker first, on every
//    process() call (ShadowCacheUse::on) or only the first (origin).  Same image and ray
//    counts; fewer or more tests and walks.
//  - Cell lists are ascending; the nearest hit is the first strict minimum of t.
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>

#include "accel/dda.h"
#include "accel/mailbox.h"
#include "accel/skip.h"
#include "render/database.h"
#include "render/eye_coverage.h"
#include "render/shadow_cache.h"
#include "render/stats.h"
#include "rt/intersect.h"
#include "rt/spawn.h"

namespace transray::render {

enum class RayKind : std::uint8_t { eye = 0, shadow = 1, reflected = 2, refracted = 3 };
constexpr std::uint32_t no_prim = 0xffffffffu;
const char* ray_kind_name(RayKind k);

// What travels between processors: everything the kernel needs to continue the ray.
template <class R>
struct RayMessage {
  rt::Vec3<R> origin;
  rt::Vec3<R> direction;  // unit for eye/reflected/refracted; light - origin for shadow rays
  rt::Vec3<R> weight;     // eye/reflected/refracted: product of Ks / T factors (eye: 1)
                          // shadow: the contribution it adds to `slot` if unblocked
  R t_max;                // +inf, or 1 for a shadow ray (the light); after launch: the
                          // nearest global primitive's t if one was hit
  R global_b1, global_b2; // barycentrics of that global hit (triangles)
  std::uint32_t global_prim;  // the global primitive hit at launch, or no_prim
  accel::DdaState<R> dda; // current cell and next crossings (valid after launch)
  std::uint32_t slot;     // sample slot the ray tree contributes to (film.h)
  RayKind kind;
  std::uint8_t depth;     // eye ray = 1; shadow rays carry the depth of their parent
  // Shadow rays: the light's index (the shadow cache's key), and whether a cache has been
  // looked in (--shadow-cache origin looks once).  In what was padding, so a message is
  // as long as before.
  std::uint16_t light : 15;
  std::uint16_t cache_looked : 1;
};
static_assert(sizeof(RayMessage<float>) == 88 && sizeof(RayMessage<double>) == 152,
              "a ray message's wire size (link timing) is part of the machine's figures");

// Which effects the kernel is compiled with (scene::analyse_effects decides at run time;
// render_dispatch.h maps the four booleans to one instantiation).
template <bool Shadows, bool Highlights, bool Reflect, bool Refract>
struct Effects {
  static constexpr bool shadows = Shadows;
  static constexpr bool highlights = Highlights;
  static constexpr bool reflect = Reflect;
  static constexpr bool refract = Refract;
};

struct KernelParams {
  int max_depth = 5;  // reflected/refracted rays are spawned only from depth < max_depth
  // SPD procedure (--spd): a transmitting surface (T > 0) also spawns a reflection ray
  // (weight Ks, which may be 0), as the SPD's reference tracer does: the published gears
  // counts (reflected 304643, refracted 207564) are only reached this way.  Needs the
  // kernel instantiated with Reflect (render_effects() says so).
  bool glass_reflects = false;
  // The frame's eye-ray coverage (eye_coverage.h), or null: eye rays of unmarked slots
  // are finished at launch without walking the grid (same image, counts and tests).
  std::shared_ptr<const EyeCoverage> eye_cover;
  // --shadow-cache on|origin: every driver gives its sinks a ShadowCache (one per thread
  // or processor).  The kernel looks at the sink's pointer, and here only for `origin`.
  ShadowCacheUse shadow_cache = ShadowCacheUse::off;
};

namespace detail {

// A sink may declare `static constexpr bool immediate = true` and a member
// `accel::Mailbox* mailbox`: launch then processes a new ray at once (recursively, with
// the DDA setup it already has) instead of calling spawn().  Same results, same
// counters: only the order of independent rays changes.
template <class S, class = void>
struct is_immediate : std::false_type {};
template <class S>
struct is_immediate<S, std::void_t<decltype(S::immediate)>> : std::bool_constant<S::immediate> {};

// A sink with a member `ShadowCache* shadow_cache` (may be null) caches shadow blockers.
template <class S, class = void>
struct has_shadow_cache : std::false_type {};
template <class S>
struct has_shadow_cache<S, std::void_t<decltype(std::declval<S&>().shadow_cache)>> : std::true_type {};
template <class Sink>
inline ShadowCache* shadow_cache_of(Sink& sink) {
  if constexpr (has_shadow_cache<Sink>::value) return sink.shadow_cache;
  else return nullptr;
}

template <class R>
struct Hit {
  R t;
  std::uint32_t prim;
  R b1, b2;
};

template <class R>
inline rt::Vec3<R> mul(const rt::Vec3<R>& a, const rt::Vec3<R>& b) {
  return rt::Vec3<R>(a.x * b.x, a.y * b.y, a.z * b.z);
}
template <class R>
inline rt::Vec3<R> normalised(const rt::Vec3<R>& v) {
  return v * (R(1) / std::sqrt(rt::dot3(v, v)));
}

// accel::dda_begin, with a shortcut for the common case of a spawned ray whose origin
// is inside the grid box (finite, non-zero direction, t_max >= 0): then dda_begin's slab
// test cannot fail and enters at t = 0, so the state is just the located cell and its
// crossings, computed here exactly as dda_begin computes them.
template <class R>
inline bool enter_grid(const accel::Grid<R>& g, const rt::Ray<R>& ray, R t_max, accel::DdaSetup<R>& s,
                       accel::DdaState<R>& st) {
  const accel::CellTable& ct = g.cells;
  bool inside = t_max >= R(0);
  for (int a = 0; a < 3 && inside; ++a) {
    const R o = ray.origin[a], d = ray.direction[a];
    inside = o >= g.planes[a][0] && o <= g.planes[a][ct.res[a]] && d == d;
  }
  if (!inside) {
    R t_enter;
    return accel::dda_begin(g, ray, t_max, s, st, t_enter);
  }
  accel::dda_setup(g, ray, t_max, s);
  if (s.step[0] == 0 && s.step[1] == 0 && s.step[2] == 0) return false;
  for (int a = 0; a < 3; ++a) {
    const std::int32_t c = g.locate(a, s.origin[a], s.step[a] < 0);
    st.cell[a] = c;
    st.t_next[a] = s.step[a] == 0 ? std::numeric_limits<R>::infinity()
                                  : accel::detail::plane_t(g.planes[a][c + s.face[a]], s.origin[a], s.inv_dir[a]);
  }
  st.linear = ct.linear(st.cell);
  return true;
}

// Tests one primitive.  Any: returns true on any hit (shadow rays); otherwise keeps the
// strictly nearest in `best` and returns false.
template <bool Any, class R>
inline bool test_prim(const Database<R>& db, const rt::PreparedRay<R>& pr, std::uint32_t p,
                      Hit<R>& best, RayStats& st) {
  if (p < db.sphere_end) {
    ++st.sphere_tests;
    R t;
    if (rt::intersect(db.spheres[p], pr, best.t, t)) {
      ++st.sphere_hits;
      best.prim = p;  // an any-hit reports its blocker (the shadow cache keeps it)
      if (Any) return true;
      best.t = t;
    }
  } else if (p < db.triangle_end) {
    ++st.triangle_tests;
    rt::TriangleHit<R> h;
    if (rt::intersect(db.triangles[p - db.sphere_end], pr, best.t, h)) {
      ++st.triangle_hits;
      best.prim = p;
      if (Any) return true;
      best.t = h.t;
      best.b1 = h.b1;
      best.b2 = h.b2;
    }
  } else {
    ++st.cone_tests;
    R t;
    // The prepared overload: bit-identical, without a division per test (kernel_ops
    // charges cone tests at this overload's cost).
    if (rt::intersect(db.cones[p - db.triangle_end], pr, best.t, t)) {
      ++st.cone_hits;
      best.prim = p;
      if (Any) return true;
      best.t = t;
    }
  }
  return false;
}

// Tests every not-yet-seen primitive of one cell.
template <bool Any, class R>
inline bool test_cell(const Database<R>& db, const rt::PreparedRay<R>& pr, std::int32_t cell,
                      accel::Mailbox& mb, Hit<R>& best, RayStats& st) {
  const std::uint32_t* it = db.grid.cells.cell_begin(cell);
  const std::uint32_t* end = db.grid.cells.cell_end(cell);
  for (; it != end; ++it) {
    const std::uint32_t p = *it;
    if (!mb.first_visit(p)) {
      ++st.mailbox_skips;
      continue;
    }
    if (test_prim<Any>(db, pr, p, best, st)) return true;
  }
  return false;
}

}  // namespace detail

// A ray that never enters the grid (or leaves it without a hit).
template <class R, class Sink>
inline void finish_miss(const Database<R>& db, const RayMessage<R>& m, Sink& sink, RayStats& st) {
  if (m.kind == RayKind::shadow) {
    ++st.contributions;
    sink.contribute(m.slot, m.weight);
  } else if (db.background.x != R(0) || db.background.y != R(0) || db.background.z != R(0)) {
    ++st.contributions;
    sink.contribute(m.slot, detail::mul(m.weight, db.background));
  }
}

template <class R, class Fx, class Sink>
void shade(const Database<R>& db, const KernelParams& params, const RayMessage<R>& m,
           const detail::Hit<R>& h, Sink& sink, RayStats& st);

template <class R, class Fx, class Sink>
void process_from(const Database<R>& db, const KernelParams& params, RayMessage<R>& m,
                  const accel::DdaSetup<R>& setup, const rt::PreparedRay<R>& pr, accel::Mailbox& mb,
                  Sink& sink, RayStats& st);

// A new ray: count it, test the global primitives, enter the grid, hand it to the sink
// (or finish it here if it misses the grid box).  m.origin, direction, weight, t_max,
// slot, kind, depth must be set.
template <class R, class Fx, class Sink>
inline void launch(const Database<R>& db, const KernelParams& params, RayMessage<R>& m, Sink& sink,
                   RayStats& st) {
  switch (m.kind) {
    case RayKind::eye: ++st.eye; break;
    case RayKind::shadow: ++st.shadow; break;
    case RayKind::reflected: ++st.reflected; break;
    case RayKind::refracted: ++st.refracted; break;
  }
  const rt::Ray<R> ray{m.origin, m.direction};
  m.global_prim = no_prim;
  m.global_b1 = m.global_b2 = R(0);
  // prepare_ray is a pure function of the ray: the immediate path below hands this one to
  // process_from instead of preparing again (still counted there: a message-passing sink
  // prepares again in process(), and the statistics must not depend on the sink).
  rt::PreparedRay<R> pr;
  const bool have_pr = !db.globals.empty();
  if (have_pr) {
    pr = rt::prepare_ray(ray);
    ++st.prepared;
    detail::Hit<R> best{m.t_max, no_prim, R(0), R(0)};
    if (m.kind == RayKind::shadow) {
      for (std::uint32_t g : db.globals) {
        ++st.global_tests;
        if (detail::test_prim<true>(db, pr, g, best, st)) {
          ++st.shadow_blocked;
          return;
        }
      }
    } else {
      st.global_tests += db.globals.size();
      for (std::uint32_t g : db.globals) detail::test_prim<false>(db, pr, g, best, st);
      if (best.prim != no_prim) {
        m.t_max = best.t;
        m.global_prim = best.prim;
        m.global_b1 = best.b1;
        m.global_b2 = best.b2;
      }
    }
  }
  accel::DdaSetup<R> setup;
  bool culled = false;
  if (m.kind == RayKind::eye && params.eye_cover) {
    ++st.coverage_checks;
    culled = !params.eye_cover->may_hit(m.slot);
    st.eye_culled += culled;
  }
  if (culled || !detail::enter_grid(db.grid, ray, m.t_max, setup, m.dda)) {
    if (m.global_prim != no_prim)
      shade<R, Fx>(db, params, m, detail::Hit<R>{m.t_max, m.global_prim, m.global_b1, m.global_b2}, sink, st);
    else
      finish_miss(db, m, sink, st);
    return;
  }
  if constexpr (detail::is_immediate<Sink>::value) {
    if (!have_pr) pr = rt::prepare_ray(ray);
    process_from<R, Fx>(db, params, m, setup, pr, *sink.mailbox, sink, st);
  } else
    sink.spawn(m);
}

// Walks m from its current cell.  See the file comment.
template <class R, class Fx, class Sink>
inline void process(const Database<R>& db, const KernelParams& params, RayMessage<R>& m,
                    accel::Mailbox& mb, Sink& sink, RayStats& st) {
  accel::DdaSetup<R> setup;
  const rt::Ray<R> ray{m.origin, m.direction};
  accel::dda_resume(db.grid, ray, m.t_max, setup);
  process_from<R, Fx>(db, params, m, setup, rt::prepare_ray(ray), mb, sink, st);
}

// process() with the DDA setup and the prepared ray of this very ray already computed
// (dda_setup and prepare_ray are pure functions of the ray, its t_max and the grid).
template <class R, class Fx, class Sink>
void process_from(const Database<R>& db, const KernelParams& params, RayMessage<R>& m,
                  const accel::DdaSetup<R>& setup, const rt::PreparedRay<R>& pr, accel::Mailbox& mb,
                  Sink& sink, RayStats& st) {
  ++st.prepared;
  ++st.processed;
  detail::Hit<R> best{m.t_max, 0, R(0), R(0)};
  bool found = false;
  mb.next();
  ++st.subregion_entries;
  const bool shadow = m.kind == RayKind::shadow;
  ShadowCache* const cache = shadow ? detail::shadow_cache_of(sink) : nullptr;
  if (cache && !(m.cache_looked && params.shadow_cache == ShadowCacheUse::origin)) {
    m.cache_looked = 1;
    ++st.shadow_cache_lookups;
    const std::uint32_t p = cache->blocker(m.light);
    if (p != ShadowCache::empty) {
      ++st.shadow_cache_tests;
      if (detail::test_prim<true>(db, pr, p, best, st)) {
        ++st.shadow_cache_hits;
        ++st.shadow_blocked;
        return;
      }
      mb.first_visit(p);  // it misses: the walk need not test it again in this sub-region
    }
  }
  // The walk is accel::dda_step unrolled into registers (the very same arithmetic: the
  // argmin with its tie rule, the end tests, the crossing from the face table), with the
  // sub-region boundary found by a per-axis countdown of cells to the block edge
  // instead of two table loads per step.  m.dda is written back only when the ray is
  // handed on.
  const accel::CellTable& ct = db.grid.cells;
  // The walk registers as scalars (c*, t*, l*: cell, next crossing and sub-region
  // countdown per axis), so they stay in machine registers: each axis has its own copy of
  // the step below (the axis is a constant in it), and only a jump spills them to arrays.
  std::int32_t c0 = m.dda.cell[0], c1 = m.dda.cell[1], c2 = m.dda.cell[2];
  std::int32_t linear = m.dda.linear;
  R t0 = m.dda.t_next[0], t1 = m.dda.t_next[1], t2 = m.dda.t_next[2];
  auto countdown = [&](int a, std::int32_t c) {
    return accel::detail::block_left(ct, setup.sub[a], setup.step[a], a, c);
  };
  std::int32_t l0 = countdown(0, c0), l1 = countdown(1, c1), l2 = countdown(2, c2);
  // One cell step along axis A (the walk's exit tests first): 0 the walk ends, 1 the next
  // cell is in the same sub-region, 2 in a new one.
  auto step_along = [&](auto axis, std::int32_t& c, R& t, std::int32_t& l) -> int {
    constexpr int a = decltype(axis)::value;
    if (found && best.t <= t) return 0;  // the hit lies in this cell (t <= its exit)
    if (t > setup.t_max) return 0;       // t_max inside this cell
    const std::int32_t next = c + setup.step[a];
    if (next == setup.stop[a]) return 0;  // left the grid
    c = next;
    linear += setup.dlinear[a];
    t = accel::detail::plane_t(setup.crossing[a][next], setup.origin[a], setup.inv_dir[a]);
    if (--l != 0) return 1;
    l = ct.block[a];
    return 2;
  };
  // From this box size on, a jump (one search per axis) is cheaper than walking the box.
  // Measured (callgrind, SPD tetra, teapot, mount): 8 beats 4, 6, 10, 12, 16 and 24.
  constexpr std::int32_t jump_room = 8;
  for (;;) {
    ++st.cells_visited;
    int k;
    // room: 0 for a cell with primitives, else the size of its empty forward box.
    const std::int32_t room = accel::dda_room(setup, linear);
    if (room >= 2 && !found && room < jump_room) {
      // A small empty box: walk it cell by cell without the table look-up and the test
      // (every cell in it is empty), until the walk leaves the box, ends or changes
      // sub-region.  Cheaper than the jump's search for a box this small.  The axis choice
      // is spelled out per axis like the walk's below: one helper for both that returns the
      // axis (box countdowns in an array) measured 4-7 % more instructions.
      std::int32_t b0 = room - 1, b1 = room - 1, b2 = room - 1;  // box cells ahead per axis
      std::uint64_t walked = 0;
      for (;;) {
        bool out;
        if (t0 <= t1) {
          if (t0 <= t2) {
            k = step_along(std::integral_constant<int, 0>{}, c0, t0, l0);
            out = --b0 < 0;
          } else {
            k = step_along(std::integral_constant<int, 2>{}, c2, t2, l2);
            out = --b2 < 0;
          }
        } else if (t1 <= t2) {
          k = step_along(std::integral_constant<int, 1>{}, c1, t1, l1);
          out = --b1 < 0;
        } else {
          k = step_along(std::integral_constant<int, 2>{}, c2, t2, l2);
          out = --b2 < 0;
        }
        if (k != 1 || out) break;
        ++walked;  // a cell of the box: counted here, not looked up
      }
      st.cells_visited += walked;
      if (k == 0) break;
    } else if (room >= 2 && !found) {
      // Empty-space skipping (accel/skip.h): the same walk, state and counters, in one jump.
      std::int32_t cell[3] = {c0, c1, c2}, left[3] = {l0, l1, l2};
      R tn[3] = {t0, t1, t2};
      const accel::DdaStep j = accel::dda_jump<Sink::all_local>(db.grid, setup, room, cell, linear, tn, left,
                                                                 st.cells_visited, st.subregion_entries);
      if (j == accel::DdaStep::end) break;
      c0 = cell[0], c1 = cell[1], c2 = cell[2];
      t0 = tn[0], t1 = tn[1], t2 = tn[2];
      l0 = left[0], l1 = left[1], l2 = left[2];
      k = j == accel::DdaStep::new_subregion ? 2 : 1;
    } else {
      if (room != 0) {
        // An empty cell (the table says so): nothing to test.
      } else if (shadow) {
        if (detail::test_cell<true>(db, pr, linear, mb, best, st)) {
          ++st.shadow_blocked;
          if (cache) {
            cache->remember(m.light, best.prim);
            ++st.shadow_cache_stores;
          }
          return;
        }
      } else {
        const R before = best.t;
        detail::test_cell<false>(db, pr, linear, mb, best, st);
        if (best.t != before) found = true;
      }
      // accel::detail::argmin3's order: the lowest axis wins ties.
      if (t0 <= t1)
        k = t0 <= t2 ? step_along(std::integral_constant<int, 0>{}, c0, t0, l0)
                     : step_along(std::integral_constant<int, 2>{}, c2, t2, l2);
      else
        k = t1 <= t2 ? step_along(std::integral_constant<int, 1>{}, c1, t1, l1)
                     : step_along(std::integral_constant<int, 2>{}, c2, t2, l2);
      if (k == 0) break;
    }
    if (k == 2) {
      // A new sub-region.  Allocation-independent: the same reset and the same dropped
      // candidate whether or not it is on this processor (a forwarded ray gets both from
      // process() on the receiving side).
      if constexpr (!Sink::all_local) {
        const std::int32_t cell[3] = {c0, c1, c2};
        if (!sink.local(ct.subregion_of(cell))) {
          m.dda.cell[0] = c0, m.dda.cell[1] = c1, m.dda.cell[2] = c2;
          m.dda.t_next[0] = t0, m.dda.t_next[1] = t1, m.dda.t_next[2] = t2;
          m.dda.linear = linear;
          sink.forward(m);
          return;
        }
      }
      mb.next();
      ++st.subregion_entries;
      best = detail::Hit<R>{m.t_max, 0, R(0), R(0)};
      found = false;
    }
  }
  if (!found) {
    if (m.global_prim != no_prim)
      shade<R, Fx>(db, params, m, detail::Hit<R>{m.t_max, m.global_prim, m.global_b1, m.global_b2}, sink, st);
    else
      finish_miss(db, m, sink, st);
    return;
  }
  shade<R, Fx>(db, params, m, best, sink, st);
}

template <class R, class Fx, class Sink>
void shade(const Database<R>& db, const KernelParams& params, const RayMessage<R>& m,
           const detail::Hit<R>& h, Sink& sink, RayStats& st) {
  using V = rt::Vec3<R>;
  switch (m.kind) {
    case RayKind::eye: ++st.eye_hits; break;
    case RayKind::reflected: ++st.reflected_hits; break;
    case RayKind::refracted: ++st.refracted_hits; break;
    case RayKind::shadow: break;
  }
  const std::uint32_t p = h.prim;
  const ShadeMaterial<R>& mat = db.materials[db.material[p]];
  const V& D = m.direction;
  V P, Ng;
  V Ns;
  bool patch = false;
  if (p < db.sphere_end) {
    ++st.shaded[0];
    const rt::Sphere<R>& s = db.spheres[p];
    P = rt::sphere_hit_point(s, rt::Ray<R>{m.origin, m.direction}, h.t);
    Ng = rt::sphere_normal(s, P);
  } else if (p < db.triangle_end) {
    ++st.shaded[1];
    const rt::Triangle<R>& tri = db.triangles[p - db.sphere_end];
    P = rt::triangle_hit_point(tri, rt::TriangleHit<R>{h.t, h.b1, h.b2});
    Ng = detail::normalised(rt::triangle_normal(tri));
    if (p >= db.flat_end) {
      const PatchNormals<R>& pn = db.patch_normals[p - db.flat_end];
      const R b0 = R(1) - h.b1 - h.b2;
      Ns = pn.n0 * b0 + pn.n1 * h.b1 + pn.n2 * h.b2;
      const R len2 = rt::dot3(Ns, Ns);
      patch = len2 > R(0);
      if (patch) Ns = Ns * (R(1) / std::sqrt(len2));
    }
  } else {
    ++st.shaded[2];
    const rt::Cone<R>& c = db.cones[p - db.triangle_end];
    P = m.origin + h.t * m.direction;
    Ng = rt::cone_normal(c, P);
  }
  // Geometric normal facing the incoming ray; `entering` by the outward (file) side.
  const bool entering = rt::dot3(D, Ng) < R(0);
  const V Nf = entering ? Ng : -Ng;
  if (patch) {
    if (rt::dot3(Ns, Nf) < R(0)) Ns = -Ns;  // interpolated normal on the geometric side
  } else {
    Ns = Nf;
  }
  const R cos_i = -rt::dot3(D, Ns);
  const V mirror = D + (R(2) * cos_i) * Ns;
  const rt::SpawnScale<R>& sc = db.spawn;
  // Origin of a spawned ray leaving on the front (Nf) or back side.  Nf is normalised
  // once per hit, at the first spawn (rt::offset_unit: the same origins as
  // offset_ray_origin(P, +-Nf), which would normalise for every ray).
  V un{};
  bool have_un = false;
  auto spawn_origin = [&](bool front) {
    if (!have_un) {
      un = rt::offset_unit(Nf);
      have_un = true;
      ++st.spawn_normals;
    }
    return rt::offset_ray_origin_unit(P, front ? un : -un, sc);
  };

  if constexpr (Fx::shadows) {
    for (std::size_t li = 0; li < db.lights.size(); ++li) {
      const ShadeLight<R>& l = db.lights[li];
      ++st.light_samples;
      const V L = l.position - P;
      const R nl = rt::dot3(Ns, L);
      if (!(nl > R(0))) continue;  // the surface faces away from the light: no shadow ray
      const R inv_len = R(1) / std::sqrt(rt::dot3(L, L));
      V c = mat.diffuse * (nl * inv_len);
      if constexpr (Fx::highlights) {
        if (mat.ks > R(0) && mat.shine > R(0)) {
          const R rv = rt::dot3(mirror, L) * inv_len;
          if (rv > R(0)) {
            ++st.highlights;
            const R s = mat.ks * std::pow(rv, mat.shine);
            c = c + V(s, s, s);
          }
        }
      }
      RayMessage<R> sh;
      sh.origin = spawn_origin(rt::dot3(Nf, L) > R(0));
      sh.direction = l.position - sh.origin;
      sh.weight = detail::mul(detail::mul(m.weight, l.intensity), c);
      sh.t_max = R(1);
      sh.slot = m.slot;
      sh.kind = RayKind::shadow;
      sh.depth = m.depth;
      sh.light = static_cast<std::uint16_t>(std::min<std::size_t>(li, ShadowCache::uncached_light));
      sh.cache_looked = 0;
      launch<R, Fx>(db, params, sh, sink, st);
    }
  }
  if (m.depth >= params.max_depth) return;
  if constexpr (Fx::reflect) {
    if (mat.ks > R(0) || (params.glass_reflects && mat.t > R(0))) {
      RayMessage<R> r;
      r.origin = spawn_origin(rt::dot3(mirror, Nf) > R(0));
      r.direction = mirror;
      r.weight = m.weight * mat.ks;
      r.t_max = std::numeric_limits<R>::infinity();
      r.slot = m.slot;
      r.kind = RayKind::reflected;
      r.depth = static_cast<std::uint8_t>(m.depth + 1);
      launch<R, Fx>(db, params, r, sink, st);
    }
  }
  if constexpr (Fx::refract) {
    if (mat.t > R(0)) {
      // Snell at the shading normal; from outside (by the geometric normal) into ior.
      const R eta = entering ? R(1) / mat.ior : mat.ior;
      const R k = R(1) - eta * eta * (R(1) - cos_i * cos_i);
      RayMessage<R> r;
      if (k < R(0)) {
        ++st.total_internal_reflections;
        r.direction = mirror;  // SPD: total internal reflection still spawns a ray
      } else {
        r.direction = eta * D + (eta * cos_i - std::sqrt(k)) * Ns;
      }
      r.origin = spawn_origin(rt::dot3(r.direction, Nf) > R(0));
      r.weight = m.weight * mat.t;
      r.t_max = std::numeric_limits<R>::infinity();
      r.slot = m.slot;
      r.kind = RayKind::refracted;
      r.depth = static_cast<std::uint8_t>(m.depth + 1);
      launch<R, Fx>(db, params, r, sink, st);
    }
  }
}

}  // namespace transray::render
