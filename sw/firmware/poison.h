#pragma once
// A worker's database keeps every primitive's slot (ray messages name global primitive
// numbers), but the slots of primitives it does not hold are poisoned: all bits set, a
// NaN in every real, so using one could never reproduce the native image.  The entries of
// cell lists it does not hold are poisoned alike: every bit set names no primitive.
#include <cstdint>
#include <cstring>

#include "render/database.h"

namespace transray::fw {

inline constexpr unsigned char poison_byte = 0xFF;
inline constexpr std::uint32_t poison_item = ~std::uint32_t{0};

template <class R>
void poison_primitive(render::Database<R>& db, std::uint32_t p) {
  auto fill = [](auto& v) { std::memset(static_cast<void*>(&v), poison_byte, sizeof(v)); };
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
