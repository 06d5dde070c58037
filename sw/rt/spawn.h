#pragma once
// Where secondary rays start.  A hit point is moved off the surface along the geometric
// normal by a few ULPs of its own coordinates (Wächter and Binder, Ray Tracing Gems
// ch. 6), with a fixed offset near zero where ULPs vanish: correct at every scale,
// with no scene-dependent epsilon.
#include "rt/vec.h"

namespace transray::rt {

// `n` is the geometric normal, any length, pointing to the side the new ray leaves on.
template <class R>
Vec3<R> offset_ray_origin(const Vec3<R>& p, const Vec3<R>& n);

}  // namespace transray::rt
