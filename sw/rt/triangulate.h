#pragma once
// Splitting planar, possibly concave polygons (gear faces have 144 vertices) into
// triangles that share edges exactly, so the watertight triangle test leaves no gaps.
#include <array>
#include <cstdint>
#include <vector>

#include "rt/vec.h"

namespace transray::rt {

// Indices into `vertices`, counter-clockwise as the polygon is given.  Collinear and
// repeated vertices are allowed; a polygon with zero area yields no triangles.
std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(const std::vector<dvec3>& vertices);

}  // namespace transray::rt
