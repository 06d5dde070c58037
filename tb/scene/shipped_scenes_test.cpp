#define BOOST_TEST_MODULE scene_shipped_scenes
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include <glm/geometric.hpp>

#include "common/source_dir.h"
#include "scene/effects.h"
#include "scene/generators.h"
#include "scene/nff_reader.h"
#include "scene/polygon_area.h"

using namespace transray::scene;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Scene shipped(const std::string& file) { return read_nff_file(transray::tb::scenes_dir() + "/" + file); }

std::size_t flake_count(int level) {
  std::size_t n = 1, p = 8;
  for (int l = 0; l < level; ++l, p *= 7) n += p;
  return n;
}

}  // namespace

BOOST_AUTO_TEST_CASE(committed_files_equal_the_generator_output) {
  BOOST_TEST_REQUIRE(shipped_scenes().size() >= 6u);
  for (const ShippedScene& s : shipped_scenes()) {
    BOOST_TEST_CONTEXT(s.file) {
      const std::string path = transray::tb::scenes_dir() + "/" + s.file;
      const std::string text = generated_scene_text(s.kind, s.options);
      BOOST_TEST(text == generated_scene_text(s.kind, s.options));  // deterministic
      BOOST_TEST(slurp(path) == text, "scenes/" << s.file
                                                << " is stale: run transray gen-scene --all scenes");
      const Scene scene = read_nff_file(path);
      BOOST_TEST(scene.degenerate_polygons == 0u);
      BOOST_TEST(scene.primitive_count() > 0u);
      BOOST_TEST(!scene.lights.empty());
    }
  }
}

BOOST_AUTO_TEST_CASE(flake3_is_the_main_default_scene) {
  const Scene s = shipped("flake3.nff");
  BOOST_TEST(s.spheres.size() == flake_count(3));
  BOOST_TEST(s.spheres.size() == 457u);
  BOOST_TEST(s.polygons.size() == 1u);
  BOOST_TEST(s.lights.size() == 3u);
  BOOST_TEST(s.camera.xres == 256);
  BOOST_TEST(s.camera.yres == 256);
  const Effects e = analyse_effects(s);
  BOOST_TEST(e.reflection);
  BOOST_TEST(e.shadows);
  BOOST_TEST(e.highlights);
  BOOST_TEST(!e.refraction);
}

BOOST_AUTO_TEST_CASE(flake_levels_and_geometry) {
  for (int level = 0; level <= 4; ++level) {
    const Scene s = generate_scene("flake", {level, 0});
    BOOST_TEST(s.spheres.size() == flake_count(level));
    // The floor is tangent to the lowest sphere and below all of them.
    const double floor_z = s.polygons.at(0).vertices.at(0).z;
    double lowest = 1e300;
    for (const Sphere& sp : s.spheres) lowest = std::min(lowest, sp.centre.z - sp.radius);
    BOOST_TEST(std::fabs(lowest - floor_z) < 1e-8);
  }
  // Spheres of the same size (siblings and cousins) never overlap.
  const Scene s = generate_scene("flake", {3, 0});
  std::map<double, std::vector<const Sphere*>> by_radius;
  for (const Sphere& sp : s.spheres) by_radius[sp.radius].push_back(&sp);
  BOOST_TEST(by_radius.size() == 4u);
  for (auto& [r, list] : by_radius)
    for (std::size_t i = 0; i < list.size(); ++i)
      for (std::size_t j = i + 1; j < list.size(); ++j)
        BOOST_TEST_REQUIRE(glm::length(list[i]->centre - list[j]->centre) >= 2 * r);
  BOOST_CHECK_THROW(generate_scene("flake", {7, 0}), std::invalid_argument);
  BOOST_CHECK_THROW(generate_scene("flake", {-1, 0}), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(handedness_markers_are_where_the_docs_say) {
  const Scene s = shipped("handedness.nff");
  const dvec3 dir = glm::normalize(s.camera.at - s.camera.from);
  const dvec3 right = glm::normalize(glm::cross(dir, s.camera.up));  // NFF: right-handed
  const dvec3 up = glm::cross(right, dir);
  auto screen = [&](const Sphere& sp) {
    return std::pair<double, double>(glm::dot(sp.centre - s.camera.at, right), glm::dot(sp.centre - s.camera.at, up));
  };
  BOOST_TEST_REQUIRE(s.spheres.size() == 4u);
  auto colour = [&](const Sphere& sp) { return s.materials[sp.material].colour; };
  for (const Sphere& sp : s.spheres) {
    const auto [x, y] = screen(sp);
    const dvec3 c = colour(sp);
    if (c == dvec3(1, 0, 0)) {
      BOOST_TEST(x > 1.0);
      BOOST_TEST(std::fabs(y) < 1e-9);
    } else if (c == dvec3(0, 1, 0)) {
      BOOST_TEST(y > 1.0);
      BOOST_TEST(std::fabs(x) < 1e-9);
    } else if (c == dvec3(0, 0, 1)) {
      BOOST_TEST(x < -1.0);
      BOOST_TEST(y < -1.0);
      BOOST_TEST(sp.radius < 0.5);
    } else {
      BOOST_TEST(std::fabs(x) + std::fabs(y) < 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(glass_over_checker) {
  const Scene s = shipped("glass.nff");
  BOOST_TEST(s.polygons.size() == 64u);
  BOOST_TEST(s.spheres.size() == 1u);
  BOOST_TEST(s.lights.size() == 1u);
  const Material& g = s.materials.at(s.spheres[0].material);
  BOOST_TEST(g.t > 0);
  BOOST_TEST(g.ior > 1);  // total internal reflection exists inside
  BOOST_TEST(analyse_effects(s).refraction);
  // The sphere floats above the board.
  BOOST_TEST(s.spheres[0].centre.z - s.spheres[0].radius > 0);
  // Two alternating materials, neighbours differ.
  std::map<std::pair<int, int>, std::uint32_t> cell;
  for (const Polygon& p : s.polygons)
    cell[{int(std::floor(p.vertices[0].x)), int(std::floor(p.vertices[0].y))}] = p.material;
  BOOST_TEST(cell.size() == 64u);
  for (auto& [k, m] : cell) {
    const auto right = cell.find(std::make_pair(k.first + 1, k.second));
    if (right != cell.end()) BOOST_TEST(right->second != m);
  }
}

BOOST_AUTO_TEST_CASE(floor_is_one_large_square) {
  const Scene s = shipped("floor.nff");
  BOOST_TEST(s.primitive_count() == 1u);
  BOOST_TEST_REQUIRE(s.polygons.size() == 1u);
  const double area = glm::length(polygon_area_vector(s.polygons[0].vertices)) / 2;
  BOOST_TEST(area >= 1e4);
  BOOST_TEST(s.lights.size() == 1u);
  BOOST_TEST(s.lights[0].position.z > 0);
  BOOST_TEST(s.camera.from.z > 0);
  BOOST_TEST(polygon_area_vector(s.polygons[0].vertices).z > 0);  // faces up, towards the light
}

BOOST_AUTO_TEST_CASE(tess_sphere_is_closed_and_consistently_oriented) {
  const Scene s = shipped("tess-sphere.nff");
  using Key = std::tuple<double, double, double>;
  auto key = [](const dvec3& v) { return Key{v.x, v.y, v.z}; };
  std::map<std::pair<Key, Key>, int> directed;
  std::map<Key, int> vertices;
  for (const Polygon& p : s.polygons) {
    BOOST_TEST_REQUIRE(p.vertices.size() == 3u);
    dvec3 centroid = (p.vertices[0] + p.vertices[1] + p.vertices[2]) / 3.0;
    BOOST_TEST_REQUIRE(glm::dot(polygon_area_vector(p.vertices), centroid) > 0);  // outward
    for (int i = 0; i < 3; ++i) {
      ++vertices[key(p.vertices[i])];
      BOOST_TEST_REQUIRE(std::fabs(glm::length(p.vertices[i]) - 1) < 1e-8);
      ++directed[{key(p.vertices[i]), key(p.vertices[(i + 1) % 3])}];
    }
  }
  // Every directed edge once, and its reverse exactly once: closed, two-manifold, oriented.
  for (auto& [e, n] : directed) {
    BOOST_TEST_REQUIRE(n == 1);
    BOOST_TEST_REQUIRE(directed.count({e.second, e.first}) == 1u);
  }
  const long V = long(vertices.size()), E = long(directed.size() / 2), F = long(s.polygons.size());
  BOOST_TEST(V - E + F == 2);
  BOOST_TEST(F == 2208);
}

BOOST_AUTO_TEST_CASE(boundary_faces_lie_on_integer_planes) {
  const Scene s = shipped("boundary.nff");
  for (const Polygon& p : s.polygons) {
    bool on_plane = false;
    for (int a = 0; a < 3; ++a) {
      bool same = true;
      for (const dvec3& v : p.vertices) same &= v[a] == p.vertices[0][a];
      on_plane |= same && p.vertices[0][a] == std::floor(p.vertices[0][a]);
    }
    BOOST_TEST(on_plane);
  }
  for (const Sphere& sp : s.spheres)
    for (int a = 0; a < 3; ++a) {
      const double lo = sp.centre[a] - sp.radius;
      BOOST_TEST(lo == std::floor(lo));  // tangent to a cell plane
    }
  BOOST_TEST_REQUIRE(s.cones.size() == 1u);
  BOOST_TEST(s.cones[0].apex.z == 4.0);
}

BOOST_AUTO_TEST_CASE(options_and_bad_kinds) {
  const Scene s = generate_scene("glass", {3, 64});
  BOOST_TEST(s.camera.xres == 64);
  BOOST_TEST(s.camera.yres == 64);
  BOOST_CHECK_THROW(generate_scene("teapot"), std::invalid_argument);
  BOOST_CHECK_THROW(generate_scene("glass", {3, -5}), std::invalid_argument);
  for (const std::string& k : generated_scene_kinds())
    BOOST_TEST(!generated_scene_summary(k).empty());
}
