#pragma once
// Ray/shape intersection kernels.  Each returns the nearest hit with 0 < t < t_max.
// Robustness (docs/numerics.md): spheres use the reformulated discriminant and the
// stable quadratic; triangles use the watertight test of Woop, Benthin and Wald;
// spawned rays start at an offset origin (rt/spawn.h), so no t epsilon is needed here.
//
// All kernels are defined here, inline, so the renderer's hot loop can inline them.
// Preconditions: ray.direction != 0, all inputs finite.  Outputs are never NaN/Inf.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "rt/ray.h"
#include "rt/shapes.h"

namespace transray::rt {

template <class R>
struct TriangleHit {
  R t;
  R b1, b2;  // barycentric weights of p1 and p2 (p0 has 1 - b1 - b2)
};

// ---------------------------------------------------------------------------------
// Per-ray precomputation, built once per ray and reused for every shape it is tested
// against: the Woop/Benthin/Wald axis permutation and shear, and 1/|d|^2 for spheres.
template <class R>
struct PreparedRay {
  Vec3<R> origin;
  Vec3<R> direction;
  R dd;           // dot(d, d)
  R inv_dd;       // 1 / dd
  int kx, ky, kz; // kz: axis of largest |d|; kx, ky the others, swapped if d[kz] < 0
  R sx, sy, sz;   // shear d[kx]/d[kz], d[ky]/d[kz], and scale 1/d[kz]
  R ox, oy, oz;   // origin[kx], origin[ky], origin[kz]
};
template <class R>
using RayShear = PreparedRay<R>;

template <class R>
inline PreparedRay<R> prepare_ray(const Ray<R>& ray) {
  PreparedRay<R> p;
  p.origin = ray.origin;
  p.direction = ray.direction;
  const Vec3<R>& d = ray.direction;
  p.dd = dot3(d, d);
  p.inv_dd = R(1) / p.dd;
  const R ax = abs_r(d.x), ay = abs_r(d.y), az = abs_r(d.z);
  // Largest |d| component; ties go to the lower axis so the choice is deterministic.
  int kz = 0;
  if (ay > ax) kz = 1;
  if (az > (kz == 0 ? ax : ay)) kz = 2;
  int kx = kz + 1 == 3 ? 0 : kz + 1;
  int ky = kx + 1 == 3 ? 0 : kx + 1;
  const bool swapped = comp(d, kz) < R(0);
  if (swapped) {  // keep the winding: swap the 2D axes for a mirrored z
    const int tmp = kx;
    kx = ky;
    ky = tmp;
  }
  p.kx = kx;
  p.ky = ky;
  p.kz = kz;
  p.sz = R(1) / comp(d, kz);
  p.sx = comp(d, kx) * p.sz;
  p.sy = comp(d, ky) * p.sz;
  p.ox = comp(ray.origin, kx);
  p.oy = comp(ray.origin, ky);
  p.oz = comp(ray.origin, kz);
  return p;
}

// ---------------------------------------------------------------------------------
// Sphere (Haines, Guenther, Akenine-Moeller, RTG ch. 7).
//   L = c - o, B = L.d, a = d.d.  The perpendicular from the centre to the ray line is
//   l = L - (B/a) d, and the discriminant is a * (r^2 - |l|^2): no b^2 - ac
//   cancellation, so a small sphere far away keeps its silhouette.  Roots via the
//   stable quadratic: q = B + sign(B) sqrt(a (r^2 - |l|^2)), t = c/q and t = q/a,
//   with c = |L|^2 - r^2, so the root near the origin (a ray leaving the surface) is
//   not the difference of two nearly equal numbers.
namespace detail {
template <class R>
inline __attribute__((always_inline)) bool sphere_core(const Sphere<R>& s, const Vec3<R>& o,
                                                       const Vec3<R>& d, R a, R inv_dd, R t_max,
                                                       R& t) {
  using std::sqrt;
  const Vec3<R> L = s.centre - o;
  const R B = dot3(L, d);
  const Vec3<R> l = L - (B * inv_dd) * d;
  const R r2 = s.radius * s.radius;
  const R disc = r2 - dot3(l, l);  // r^2 - (distance from centre to the ray line)^2
  if (disc < R(0)) return false;
  const R root = sqrt(a * disc);
  const R q = B >= R(0) ? B + root : B - root;
  if (q == R(0)) return false;  // tangent exactly at the origin: t = 0 only
  const R c = dot3(L, L) - r2;  // > 0 outside, < 0 inside
  R tf;
  if (q > R(0)) {                // centre ahead: roots c/q (near) and q/a (far)
    const R tn = c / q;
    if (tn > R(0)) {             // outside, sphere ahead: the near root decides
      if (!(tn < t_max)) return false;
      t = tn;
      return true;
    }
    tf = q * inv_dd;             // origin inside or on the surface: exit point
  } else {                       // centre behind: q/a < 0, only c/q can be ahead
    tf = c / q;
  }
  if (tf > R(0) && tf < t_max) {
    t = tf;
    return true;
  }
  return false;
}
}  // namespace detail

template <class R>
inline bool intersect(const Sphere<R>& s, const Ray<R>& ray, R t_max, R& t) {
  const R dd = dot3(ray.direction, ray.direction);
  const R inv_dd = R(1) / dd;
  return detail::sphere_core(s, ray.origin, ray.direction, dd, inv_dd, t_max, t);
}

// Bit-identical to the Ray overload.
template <class R>
inline bool intersect(const Sphere<R>& s, const PreparedRay<R>& ray, R t_max, R& t) {
  return detail::sphere_core(s, ray.origin, ray.direction, ray.dd, ray.inv_dd, t_max, t);
}

// ---------------------------------------------------------------------------------
// Triangle: watertight test of Woop, Benthin and Wald (JCGT 2(1), 2013).
// In the sheared frame the ray is the +z axis through (0,0); the 2D edge functions
// U, V, W of the sheared vertices decide.  Each edge function depends only on its two
// vertices (shared vertices shear identically, and fl(a-b) = -fl(b-a)), so neighbours
// see exactly opposite values on a shared edge.  The sign of every edge function is
// made exact (see exact_edge): rounding can only turn a nonzero value into 0, and a 0
// is recomputed exactly (in double for float, with fma error terms for double).
// Tie rule: edge functions equal to 0 are ACCEPTED (U,V,W all >= 0 or all <= 0), so a
// ray exactly through a shared edge or vertex hits every triangle that touches it (at
// least one, never zero); the nearest-hit search then keeps one of them.
namespace detail {
// Sign-exact recomputation of a*b - c*d, called only when the rounded value was 0.
// A nonzero rounded value never has the wrong sign: rounding is monotonic, so
// fl(a*b) > fl(c*d) implies a*b >= c*d; only a spurious 0 needs refining.
inline float exact_edge(float a, float b, float c, float d) {
  // float products are exact in double; one rounding of the difference keeps the sign.
  return static_cast<float>(static_cast<double>(a) * b - static_cast<double>(c) * d);
}
inline double exact_edge(double a, double b, double c, double d) {
  // Rounded U was 0, so fl(a*b) == fl(c*d); the exact difference is the difference of
  // the two product rounding errors, which fma gives exactly.
  const double p = a * b, r = c * d;
  return std::fma(a, b, -p) - std::fma(c, d, -r);
}
template <class R>
inline R exact_edge(R a, R b, R c, R d) {  // other real types (op counting): no refinement
  return a * b - c * d;
}

// The ray's permutation is applied by indexing the vertices (kx, ky, kz are in
// registers; the vertices come from memory either way), so there is one test and no
// dispatch over six compiled copies per call.  Each permuted component is the same
// single subtraction as (p - origin)[k].
template <class R>
inline __attribute__((always_inline)) bool triangle_core(const Triangle<R>& tri, const PreparedRay<R>& r,
                                                         R t_max, TriangleHit<R>& hit) {
  const int kx = r.kx, ky = r.ky, kz = r.kz;
  const R Akz = comp(tri.p0, kz) - r.oz, Bkz = comp(tri.p1, kz) - r.oz, Ckz = comp(tri.p2, kz) - r.oz;
  const R ax = (comp(tri.p0, kx) - r.ox) - r.sx * Akz;
  const R ay = (comp(tri.p0, ky) - r.oy) - r.sy * Akz;
  const R bx = (comp(tri.p1, kx) - r.ox) - r.sx * Bkz;
  const R by = (comp(tri.p1, ky) - r.oy) - r.sy * Bkz;
  const R cx = (comp(tri.p2, kx) - r.ox) - r.sx * Ckz;
  const R cy = (comp(tri.p2, ky) - r.oy) - r.sy * Ckz;
  R U = cx * by - cy * bx;  // edge p1-p2: weight of p0
  R V = ax * cy - ay * cx;  // edge p2-p0: weight of p1
  R W = bx * ay - by * ax;  // edge p0-p1: weight of p2
  // Reject when the signs differ: min < 0 < max.  A zero can only change the outcome
  // when it is the min or the max; then (rarely) refine the zeros and decide again.
  R mn = min_r(min_r(U, V), W), mx = max_r(max_r(U, V), W);
  if ((mn == R(0)) | (mx == R(0))) {
    if (U == R(0)) U = exact_edge(cx, by, cy, bx);
    if (V == R(0)) V = exact_edge(ax, cy, ay, cx);
    if (W == R(0)) W = exact_edge(bx, ay, by, ax);
    mn = min_r(min_r(U, V), W);
    mx = max_r(max_r(U, V), W);
  }
  if ((mn < R(0)) & (mx > R(0))) return false;
  const R det = U + V + W;
  if (det == R(0)) return false;  // ray in the triangle's plane, or degenerate triangle
  const R T = U * (r.sz * Akz) + V * (r.sz * Bkz) + W * (r.sz * Ckz);
  const R rcp = R(1) / det;
  const R t = T * rcp;
  if (!(t > R(0)) || !(t < t_max)) return false;
  hit.t = t;
  hit.b1 = V * rcp;
  hit.b2 = W * rcp;
  return true;
}
}  // namespace detail

template <class R>
// Always inlined into the renderer's cell loop (render/kernel.h test_prim): as a call it
// spilled the ray's fields for every test (mount, teapot: 2-3 % of the trace time).
inline __attribute__((always_inline)) bool intersect(const Triangle<R>& tri, const PreparedRay<R>& ray,
                                                     R t_max, TriangleHit<R>& hit) {
  return detail::triangle_core(tri, ray, t_max, hit);
}

// Builds the shear for this one test; prefer the PreparedRay overload in loops.
template <class R>
inline bool intersect(const Triangle<R>& tri, const Ray<R>& ray, R t_max, TriangleHit<R>& hit) {
  return detail::triangle_core(tri, prepare_ray(ray), t_max, hit);
}

// ---------------------------------------------------------------------------------
// Truncated cone / cylinder without caps, in the cone's frame: with f = o' - base
// (o' the ray point nearest the cone's middle, see below),
// h(t) = f.a + t d.a the height along the axis, the radial vector
// w(t) = fp + t dp (fp, dp the parts of f, d perpendicular to a) and the radius
// rho(t) = rf + t rd (rf = r0 + k f.a, rd = k d.a, k = (r1 - r0)/length), the surface
// is |w|^2 = rho^2:  A t^2 + 2 B t + C = 0 with A = dp.dp - rd^2, B = fp.dp - rf rd,
// C = fp.fp - rf^2 (the code uses G = -B).  The discriminant B^2 - AC is evaluated as
// |rf dp - rd fp|^2 - |fp x dp|^2 (an identity), which, like the sphere's reformulation,
// avoids the catastrophic b^2 - ac cancellation for a thin cone far away (for a
// cylinder it is |dp|^2 (r^2 - dist^2)).  Stable quadratic as for the sphere; A may be 0
// (ray parallel to a generator line: one root) or negative (the other nappe, removed
// by the height test).  Only hits with 0 <= h <= length count.
namespace detail {
// t = tc + tr is the root on the original ray; h is measured from the shifted origin.
template <class R>
inline bool cone_root_ok(const Cone<R>& c, R hf, R hd, R tc, R tr, R t_max, R& t) {
  t = tc + tr;
  if (!(t > R(0)) || !(t < t_max)) return false;
  const R h = hf + tr * hd;
  return h >= R(0) && h <= c.length;
}

template <class R>
inline bool cone_core(const Cone<R>& c, const Vec3<R>& o, const Vec3<R>& d, R inv_dd, R t_max,
                      R& t) {
  using std::sqrt;
  const Vec3<R>& a = c.axis;
  // Solve from the point of the ray nearest the cone's middle (Wald, RTG II ch. 34):
  // the quadric's coefficients are then of the size of the cone, not of the distance
  // to it, so a thin cone far away keeps its shape.  The shift itself costs only the
  // rounding of that point (ULPs of its coordinates).
  const R half = R(0.5) * c.length;
  const Vec3<R> mid = c.base + half * a;
  const R tc = dot3(mid - o, d) * inv_dd;
  const Vec3<R> g = (o + tc * d) - mid;
  // Early out: the ray's nearest point to the middle is outside the bounding sphere
  // (radius^2 = half^2 + max radius^2), enlarged by 1/16 for the rounding of g, which
  // is a few ULPs of the coordinates: safe while the cone is not 1e5 (float) / 1e14
  // (double) times smaller than its distance from the origin.
  const R rm = max_r(c.base_radius, c.apex_radius);
  const R bound = (half * half + rm * rm) * R(1.0625);
  if (dot3(g, g) > bound) return false;
  const Vec3<R> f = g + half * a;  // shifted origin - base
  const R hf = dot3(f, a);
  const R hd = dot3(d, a);
  const Vec3<R> fp = f - hf * a;
  const Vec3<R> dp = d - hd * a;
  const R k = (c.apex_radius - c.base_radius) / c.length;
  const R rf = c.base_radius + k * hf;
  const R rd = k * hd;
  const Vec3<R> m = rf * dp - rd * fp;
  const Vec3<R> x = cross3(fp, dp);
  const R disc = dot3(m, m) - dot3(x, x);
  if (disc < R(0)) return false;
  const R A = dot3(dp, dp) - rd * rd;
  const R G = rf * rd - dot3(fp, dp);  // G = -B
  const R C = dot3(fp, fp) - rf * rf;
  const R root = sqrt(disc);
  // Roots of A t^2 - 2G t + C: q = G + sign(G) root, t = C/q and t = q/A.
  const R q = G >= R(0) ? G + root : G - root;
  if (q == R(0)) return false;  // G = 0 and disc = 0: double root at the shifted origin
  R t0;
  const bool ok0 = cone_root_ok(c, hf, hd, tc, C / q, t_max, t0);
  if (A != R(0)) {
    R t1;
    const bool ok1 = cone_root_ok(c, hf, hd, tc, q / A, t_max, t1);
    if (ok1 && (!ok0 || t1 < t0)) {
      t = t1;
      return true;
    }
  }
  if (ok0) {
    t = t0;
    return true;
  }
  return false;
}
}  // namespace detail

template <class R>
inline bool intersect(const Cone<R>& c, const Ray<R>& ray, R t_max, R& t) {
  const R inv_dd = R(1) / dot3(ray.direction, ray.direction);
  return detail::cone_core(c, ray.origin, ray.direction, inv_dd, t_max, t);
}

// Bit-identical to the Ray overload, without its division.
template <class R>
inline bool intersect(const Cone<R>& c, const PreparedRay<R>& ray, R t_max, R& t) {
  return detail::cone_core(c, ray.origin, ray.direction, ray.inv_dd, t_max, t);
}

// ---------------------------------------------------------------------------------
// Normals and hit points.

// Outward unit normal (to the rounding of p).
template <class R>
inline Vec3<R> sphere_normal(const Sphere<R>& s, const Vec3<R>& p) {
  const R inv_r = R(1) / s.radius;
  return (p - s.centre) * inv_r;
}

// (p1-p0) x (p2-p0): counter-clockwise vertices face the viewer.  Not normalised.
template <class R>
inline Vec3<R> triangle_normal(const Triangle<R>& tri) {
  return cross3(tri.p1 - tri.p0, tri.p2 - tri.p0);
}

// Outward unit normal of the lateral surface at (or near) p.
template <class R>
inline Vec3<R> cone_normal(const Cone<R>& c, const Vec3<R>& p) {
  using std::sqrt;
  const Vec3<R> f = p - c.base;
  const Vec3<R> w = f - dot3(f, c.axis) * c.axis;
  const R ww = dot3(w, w);
  const R k = (c.apex_radius - c.base_radius) / c.length;
  Vec3<R> u;
  if (ww > R(0)) {
    u = w * (R(1) / sqrt(ww));
  } else {  // on the axis (pointed tip): any radial direction
    const Vec3<R>& a = c.axis;
    u = abs_r(a.x) < R(0.5) ? Vec3<R>(R(0), a.z, -a.y) : Vec3<R>(a.y, -a.x, R(0));
    u = u * (R(1) / sqrt(dot3(u, u)));
  }
  const Vec3<R> n = u - k * c.axis;
  return n * (R(1) / sqrt(dot3(n, n)));
}

// Hit point from barycentrics over the vertices (Waechter & Binder): its error is a
// few ULPs of the vertex coordinates, independent of the ray's length, so the origin
// offset of rt/spawn.h is large enough.  Prefer it to o + t d.
template <class R>
inline Vec3<R> triangle_hit_point(const Triangle<R>& tri, const TriangleHit<R>& hit) {
  const R b0 = R(1) - hit.b1 - hit.b2;
  return tri.p0 * b0 + tri.p1 * hit.b1 + tri.p2 * hit.b2;
}

// o + t d, moved back onto the sphere along its radius: error a few ULPs of the centre
// and radius instead of ULPs of the (possibly long) ray.
template <class R>
inline Vec3<R> sphere_hit_point(const Sphere<R>& s, const Ray<R>& ray, R t) {
  using std::sqrt;
  const Vec3<R> v = (ray.origin + t * ray.direction) - s.centre;
  const R len2 = dot3(v, v);
  if (!(len2 > R(0))) return ray.origin + t * ray.direction;
  return s.centre + v * (s.radius / sqrt(len2));
}

}  // namespace transray::rt
