// Which effects a scene calls for.  Only materials some primitive refers to count: an
// SPD file may define a transmitting material it never uses, and paying for a
// refraction path nobody takes is exactly what promise 3 forbids.
#include "scene/effects.h"

#include <vector>

namespace transray::scene {

Effects analyse_effects(const Scene& scene) {
  std::vector<bool> used(scene.materials.size(), false);
  auto mark = [&](std::uint32_t m) {
    if (m < used.size()) used[m] = true;
  };
  for (const Sphere& s : scene.spheres) mark(s.material);
  for (const Cone& c : scene.cones) mark(c.material);
  for (const Polygon& p : scene.polygons) mark(p.material);

  bool lit_surface = false, highlight = false, mirror = false, transmit = false;
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) continue;
    const Material& m = scene.materials[i];
    lit_surface |= m.kd > 0 || m.ks > 0;
    highlight |= m.ks > 0 && m.shine > 0;
    mirror |= m.ks > 0;
    transmit |= m.t > 0;
  }
  const bool lights = !scene.lights.empty();
  Effects e;
  e.shadows = lights && lit_surface;
  e.highlights = lights && highlight;
  e.reflection = mirror;
  e.refraction = transmit;
  return e;
}

}  // namespace transray::scene
