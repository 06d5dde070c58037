#pragma once
// Which effects a scene calls for, so a renderer pays only for those (promise 3).
#include "scene/scene.h"

namespace transray::scene {

struct Effects {
  bool shadows = false;      // at least one light and one surface with Kd > 0 or Ks > 0
  bool highlights = false;   // a light and a surface with Ks > 0 and Shine > 0
  bool reflection = false;   // a surface with Ks > 0
  bool refraction = false;   // a surface with T > 0
};

Effects analyse_effects(const Scene& scene);

}  // namespace transray::scene
