#pragma once
// A worker's database keeps every primitive's slot (ray messages name global primitive
// numbers), but the slots of primitives it does not hold are poisoned: all bits set, a
// NaN in every real, so using one could never reproduce the native image.
#include <cstdint>
#include <cstring>

#include "render/database.h"

namespace transray::fw {

template <class R>
void poison_primitive(render::Database<R>& db, std::uint32_t p) {
  auto fill = [](auto& v) { std::memset(static_cast<void*>(&v), 0xFF, sizeof(v)); };
  if (p < db.sphere_end) {
    fill(db.spheres[p]);
  } else if (p < db.triangle_end) {
    fill(db.triangles[p - db.sphere_end]);
    if (p >= db.flat_end) fill(db.patch_normals[p - db.flat_end]);
  } else {
    fill(db.cones[p - db.triangle_end]);
  }
}

}  // namespace transray::fw
