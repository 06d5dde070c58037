#pragma once
// Ray/shape intersection kernels.  Each returns the nearest hit with 0 < t < t_max.
// Robustness (docs/numerics.md): spheres use the reformulated discriminant and the
// stable quadratic; triangles use the watertight test of Woop, Benthin and Wald;
// spawned rays start at an offset origin (rt/spawn.h), so no t epsilon is needed here.
#include "rt/ray.h"
#include "rt/shapes.h"

namespace transray::rt {

template <class R>
struct TriangleHit {
  R t;
  R b1, b2;  // barycentric weights of p1 and p2 (p0 has 1 - b1 - b2)
};

template <class R>
bool intersect(const Sphere<R>& s, const Ray<R>& ray, R t_max, R& t);

template <class R>
bool intersect(const Triangle<R>& tri, const Ray<R>& ray, R t_max, TriangleHit<R>& hit);

template <class R>
bool intersect(const Cone<R>& c, const Ray<R>& ray, R t_max, R& t);

// Outward geometric normals (not normalised unless stated) at a point on the surface.
template <class R>
Vec3<R> sphere_normal(const Sphere<R>& s, const Vec3<R>& p);      // unit
template <class R>
Vec3<R> triangle_normal(const Triangle<R>& tri);                   // (p1-p0) x (p2-p0)
template <class R>
Vec3<R> cone_normal(const Cone<R>& c, const Vec3<R>& p);          // unit

}  // namespace transray::rt
