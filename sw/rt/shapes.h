#pragma once
// Shapes as the intersection kernels see them, in rendering space and real type R.
// Built from scene:: primitives by the renderer's preprocessing (polygons are split
// into triangles by rt/triangulate.h; patches keep their vertex normals).
#include <cstdint>

#include "rt/vec.h"

namespace transray::rt {

template <class R>
struct Sphere {
  Vec3<R> centre;
  R radius;
};

template <class R>
struct Triangle {
  Vec3<R> p0, p1, p2;
};

// A truncated cone without caps: the surface between the base circle (centre `base`,
// radius base_radius) and the apex circle (centre base + length * axis, radius
// apex_radius).  `axis` is unit length.
template <class R>
struct Cone {
  Vec3<R> base;
  Vec3<R> axis;
  R length;
  R base_radius;
  R apex_radius;
};

}  // namespace transray::rt
