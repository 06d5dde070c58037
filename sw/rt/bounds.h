#pragma once
// Axis-aligned boxes and the conservative slab test used by the grid and the regions.
#include "rt/ray.h"
#include "rt/shapes.h"

namespace transray::rt {

template <class R>
struct Bounds3 {
  Vec3<R> lo, hi;
};

// Conservative: a ray grazing a face or edge is never culled (t_far is enlarged by
// the rounding-error bound of the slab computation, pbrt's 1 + 2*gamma(3)).
// On success [t_near, t_far] overlaps [0, t_max]; t_near may be clamped to 0.
template <class R>
bool intersect_bounds(const Bounds3<R>& b, const Ray<R>& ray, R t_max, R& t_near, R& t_far);

template <class R> Bounds3<R> bounds_of(const Sphere<R>& s);
template <class R> Bounds3<R> bounds_of(const Triangle<R>& t);
template <class R> Bounds3<R> bounds_of(const Cone<R>& c);

}  // namespace transray::rt
