#pragma once
// Area of a planar (possibly concave) polygon, and when it counts as zero.  The reader
// uses this to count degenerate polygons; renderers may use it to agree on which to drop.
#include <vector>

#include "scene/scene.h"

namespace transray::scene {

// Twice the vector area: sum of (v[i]-v[0]) x (v[i+1]-v[0]).  Exact zero for repeated
// vertices (the SPD teapot's pole patches), correct for concave polygons.
dvec3 polygon_area_vector(const std::vector<dvec3>& vertices);

// Zero area to rounding: |area vector| <= 1e-12 * (largest bounding-box extent)^2, or
// fewer than three vertices.  Scale-free, so a scene scaled by 1e-3 or 1e4 counts alike.
bool polygon_is_degenerate(const std::vector<dvec3>& vertices);

}  // namespace transray::scene
