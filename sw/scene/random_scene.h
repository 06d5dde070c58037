#pragma once
// Random NFF scenes for property tests and soak runs (tb/, scripts/soak): one seed, one
// scene, the same text on every host.  The geometry is drawn to hit the cases where a
// distributed renderer can disagree with a sequential one: faces on the planes a region
// or cell subdivision puts its boundaries on, spheres tangent to them, cylinder axes on
// cell edges, eye rays parallel to boundary planes, the eye inside the scene, huge and
// tiny coordinates, concave and zero-area polygons, patches, transparent materials,
// scenes without lights.
#include <cstdint>

#include "scene/scene.h"

namespace transray::scene {

struct RandomSceneOptions {
  std::uint64_t seed = 1;
  int primitives = 24;  // 1..100000
  double scale = 1;     // every coordinate times this (1e-6..1e6): huge and tiny scenes
  int resolution = 16;  // image width = height written in the file
};

// Throws std::invalid_argument for options out of range.
Scene random_scene(const RandomSceneOptions& options);

}  // namespace transray::scene
