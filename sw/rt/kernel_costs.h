#pragma once
// Static operation counts of the rt kernels, counted by hand from rt/intersect.h,
// rt/bounds.h and rt/spawn.h, per path through the code.  tb/rt/kernel_costs_test.cpp
// re-measures the FP classes (fp_add, fp_mul, fp_div, fp_sqrt, fp_cmp) by running each
// kernel on Counted<double> along the stated path, and fails if a kernel changes
// without this table.
//
// Conventions:
//   - unary minus and abs of a negative value count as fp_add (the T800 negates by
//     subtraction); comparisons count one fp_cmp each, including those combined with |.
//   - branch: each if / ?: / short-circuit decision evaluated on the path (hand count).
//   - db_load: reals of the shape read from the scene database; local_load: reals of
//     the (prepared) ray and t_max read; local_store: reals written to the caller's
//     result.  Temporaries are taken to stay in registers (spills are the cycle
//     table's business).
//   - int_alu: index arithmetic and bool logic (hand count).
// Counts do not depend on R: the float triangle test's exact-zero recomputation in
// double is a rare path and is not part of these counts.
#include "rt/op_counts.h"

namespace transray::rt::cost {

struct Entry {
  Op op;
  std::uint64_t n;
};

template <std::size_t N>
constexpr OpCounts make(const Entry (&e)[N]) {
  OpCounts c{};
  for (std::size_t i = 0; i < N; ++i) c.n[static_cast<std::size_t>(e[i].op)] += e[i].n;
  return c;
}

// prepare_ray (PreparedRay), for a direction with no negative component; each negative
// component adds one fp_add (the abs).  Done once per ray.
inline constexpr OpCounts prepare_ray = make({{Op::fp_mul, 5}, {Op::fp_add, 2},
    {Op::fp_div, 2}, {Op::fp_cmp, 6}, {Op::branch, 6}, {Op::int_alu, 6},
    {Op::local_load, 3}, {Op::local_store, 12}});

// Per-test setup of the Ray (not PreparedRay) sphere overload: dd and 1/dd.
inline constexpr OpCounts sphere_ray_setup = make({{Op::fp_mul, 3}, {Op::fp_add, 2},
    {Op::fp_div, 1}, {Op::local_load, 3}});

// Sphere, PreparedRay overload.  miss: the discriminant is negative.
inline constexpr OpCounts sphere_miss = make({{Op::fp_add, 11}, {Op::fp_mul, 11},
    {Op::fp_cmp, 1}, {Op::branch, 1}, {Op::db_load, 4}, {Op::local_load, 7}});
// hit: origin outside, sphere ahead, nearest root inside (0, t_max).
inline constexpr OpCounts sphere_hit = make({{Op::fp_add, 15}, {Op::fp_mul, 15},
    {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::fp_cmp, 6}, {Op::branch, 6},
    {Op::db_load, 4}, {Op::local_load, 9}, {Op::local_store, 1}});
// exit: origin inside (or on the surface going in), far root returned.
inline constexpr OpCounts sphere_exit = make({{Op::fp_add, 15}, {Op::fp_mul, 16},
    {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::fp_cmp, 7}, {Op::branch, 7},
    {Op::db_load, 4}, {Op::local_load, 9}, {Op::local_store, 1}});

// Triangle, PreparedRay overload (the ray's axis permutation kx, ky, kz applied by
// indexing the vertices; int_alu and branch here are that selection, by hand).  miss: rejected by the edge-function signs (min < 0 <
// max of U, V, W; no min or max exactly 0).
inline constexpr OpCounts triangle_miss = make({{Op::fp_add, 18}, {Op::fp_mul, 12},
    {Op::fp_cmp, 8}, {Op::branch, 3}, {Op::int_alu, 3}, {Op::db_load, 9},
    {Op::local_load, 5}});
// hit: inside, in front, before t_max.
inline constexpr OpCounts triangle_hit = make({{Op::fp_add, 22}, {Op::fp_mul, 21},
    {Op::fp_div, 1}, {Op::fp_cmp, 11}, {Op::branch, 6}, {Op::int_alu, 3},
    {Op::db_load, 9}, {Op::local_load, 7}, {Op::local_store, 3}});

// Cone, PreparedRay overload (shift of the origin to the cone's middle included; the Ray
// overload adds cone_ray_setup).  cull: outside the bounding sphere, the usual miss.
inline constexpr OpCounts cone_cull = make({{Op::fp_add, 17}, {Op::fp_mul, 17},
    {Op::fp_cmp, 2}, {Op::branch, 2}, {Op::db_load, 9}, {Op::local_load, 7}});
// miss: inside the bounding sphere, negative discriminant.
inline constexpr OpCounts cone_miss = make({{Op::fp_add, 43}, {Op::fp_mul, 52},
    {Op::fp_div, 1}, {Op::fp_cmp, 3}, {Op::branch, 3}, {Op::db_load, 9},
    {Op::local_load, 7}});
// hit: both roots positive, before t_max and within the height range.
inline constexpr OpCounts cone_hit = make({{Op::fp_add, 57}, {Op::fp_mul, 66},
    {Op::fp_div, 3}, {Op::fp_sqrt, 1}, {Op::fp_cmp, 15}, {Op::branch, 15},
    {Op::db_load, 9}, {Op::local_load, 8}, {Op::local_store, 1}});
inline constexpr OpCounts cone_ray_setup = sphere_ray_setup;

// Slab test, all three axes with nonzero direction, box hit.
inline constexpr OpCounts box_hit = make({{Op::fp_add, 6}, {Op::fp_mul, 9},
    {Op::fp_div, 3}, {Op::fp_cmp, 15}, {Op::branch, 18}, {Op::int_alu, 3},
    {Op::db_load, 6}, {Op::local_load, 7}, {Op::local_store, 2}});

// offset_ray_origin, all three coordinates on the integer (ULP) path.  The float-bit
// arithmetic cannot run on Counted<>, so this one is a hand count only: normalise
// (dot, sqrt, 1/x, 3 mul), then per coordinate |p| < origin, 256 n, p < 0, and the
// int conversion, sign select and add.
// Split as the kernel runs it: offset_unit (the normalisation, once per hit that spawns;
// u is stored for the hit's later spawns) and offset_ray_origin_unit (per spawned ray).
inline constexpr OpCounts offset_unit = make({{Op::fp_mul, 6}, {Op::fp_add, 2},
    {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::local_load, 3}, {Op::local_store, 3}});
inline constexpr OpCounts offset_origin_unit = make({{Op::fp_mul, 3}, {Op::fp_cmp, 6},
    {Op::branch, 6}, {Op::int_alu, 12}, {Op::local_load, 6}, {Op::local_store, 3}});
// The normalising offset_ray_origin in one piece (u stays in registers).
inline constexpr OpCounts offset_origin = make({{Op::fp_mul, 9}, {Op::fp_add, 2},
    {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::fp_cmp, 6}, {Op::branch, 6},
    {Op::int_alu, 12}, {Op::local_load, 6}, {Op::local_store, 3}});

inline constexpr OpCounts sphere_normal = make({{Op::fp_add, 3}, {Op::fp_mul, 3},
    {Op::fp_div, 1}, {Op::db_load, 4}, {Op::local_load, 3}, {Op::local_store, 3}});
inline constexpr OpCounts triangle_normal = make({{Op::fp_add, 9}, {Op::fp_mul, 6},
    {Op::db_load, 9}, {Op::local_store, 3}});
// Off-axis point (the usual path).
inline constexpr OpCounts cone_normal = make({{Op::fp_add, 16}, {Op::fp_mul, 21},
    {Op::fp_div, 3}, {Op::fp_sqrt, 2}, {Op::fp_cmp, 1}, {Op::branch, 1},
    {Op::db_load, 9}, {Op::local_load, 3}, {Op::local_store, 3}});
inline constexpr OpCounts triangle_hit_point = make({{Op::fp_add, 8}, {Op::fp_mul, 9},
    {Op::db_load, 9}, {Op::local_load, 2}, {Op::local_store, 3}});
inline constexpr OpCounts sphere_hit_point = make({{Op::fp_add, 11}, {Op::fp_mul, 9},
    {Op::fp_div, 1}, {Op::fp_sqrt, 1}, {Op::fp_cmp, 1}, {Op::branch, 1},
    {Op::db_load, 4}, {Op::local_load, 7}, {Op::local_store, 3}});

}  // namespace transray::rt::cost
