#pragma once
// Vector types of the renderer.  Everything geometric is templated on the real type R
// (float or double): the T800 FPU does both, at different costs, and the accuracy
// study compares them.
#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

namespace transray::rt {

template <class R>
using Vec3 = glm::vec<3, R, glm::defaultp>;

using dvec3 = glm::dvec3;

}  // namespace transray::rt
