#pragma once
// The scene model: what an NFF file describes, in double precision and world space,
// before any renderer-specific preprocessing (rendering space, tessellation, grids).
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace transray::scene {

using dvec3 = glm::dvec3;

// NFF "v" block.  `angle` is the full field of view in degrees measured between the
// centres of the first and last pixel rows/columns (NFF.TXT), aspect ratio 1.
struct Camera {
  dvec3 from{0, 0, 0}, at{0, 0, -1}, up{0, 1, 0};
  double angle_deg = 45;
  double hither = 1e-3;
  int xres = 512, yres = 512;
};

struct Light {
  dvec3 position;
  dvec3 colour{1, 1, 1};   // NFF lights are white unless a colour is given
  bool has_colour = false;
};

// NFF "f": colour, diffuse Kd, specular Ks (Phong highlight and mirror weight), Phong
// exponent Shine, transmittance T and index of refraction ior.
struct Material {
  dvec3 colour{1, 1, 1};
  double kd = 1, ks = 0, shine = 0, t = 0, ior = 1;
};

struct Sphere {
  dvec3 centre;
  double radius;
  std::uint32_t material;
};

// NFF "c": truncated cone (or cylinder) without end caps; radii may differ and may be
// negative in the file (the sign is irrelevant to the surface, |r| is stored).
struct Cone {
  dvec3 base;
  double base_radius;
  dvec3 apex;
  double apex_radius;
  std::uint32_t material;
};

// NFF "p" (normals empty) and "pp" (one normal per vertex).  Planar, possibly concave.
struct Polygon {
  std::vector<dvec3> vertices;
  std::vector<dvec3> normals;
  std::uint32_t material;
};

struct Scene {
  std::string source;              // file name the scene came from
  Camera camera;
  dvec3 background{0, 0, 0};
  std::vector<Light> lights;
  std::vector<Material> materials;  // indexed by the primitives' `material`
  std::vector<Sphere> spheres;
  std::vector<Cone> cones;
  std::vector<Polygon> polygons;
  // Polygons kept in `polygons` whose area is zero (to rounding): legal NFF (the SPD
  // teapot has them at its poles), the renderer drops them; counted so tools report it.
  std::size_t degenerate_polygons = 0;

  std::size_t primitive_count() const {
    return spheres.size() + cones.size() + polygons.size();
  }
};

}  // namespace transray::scene
