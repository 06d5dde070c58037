#define BOOST_TEST_MODULE scene_random_scene
// The random scene generator (scene/random_scene.h): a seed is one scene, every scene is
// legal NFF that reads back as it was written, and over a few hundred seeds the cases it
// exists for all occur.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "scene/effects.h"
#include "scene/generators.h"
#include "scene/nff_reader.h"
#include "scene/nff_writer.h"
#include "scene/random_scene.h"

using namespace transray::scene;

namespace {

RandomSceneOptions with(std::uint64_t seed, int primitives = 24, double scale = 1) {
  RandomSceneOptions o;
  o.seed = seed;
  o.primitives = primitives;
  o.scale = scale;
  return o;
}

bool on_lattice(double v, double scale) {
  const double k = v / scale * 4;
  return std::fabs(k - std::round(k)) < 1e-9 && std::fabs(k) <= 8;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_seed_is_one_scene) {
  BOOST_TEST(nff_string(random_scene(with(7))) == nff_string(random_scene(with(7))));
  BOOST_TEST(nff_string(random_scene(with(7))) != nff_string(random_scene(with(8))));
  // gen-scene random is the same scene, with its header naming the command.
  GenOptions g;
  g.seed = 7;
  const std::string text = generated_scene_text("random", g);
  BOOST_TEST(text.find("transray gen-scene random --seed 7 --primitives 24 --scale 1") != std::string::npos);
  BOOST_TEST(text.find(nff_string(random_scene(with(7)))) != std::string::npos);
}

BOOST_AUTO_TEST_CASE(every_scene_reads_back_as_written) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    BOOST_TEST_CONTEXT("seed " << seed) {
      const double scale = seed % 3 == 0 ? 1e-4 : seed % 3 == 1 ? 1 : 1e4;
      const Scene s = random_scene(with(seed, 1 + static_cast<int>(seed % 90), scale));
      const std::string text = nff_string(s);
      Scene back;
      BOOST_REQUIRE_NO_THROW(back = read_nff_string(text, "random.nff"));
      BOOST_TEST(nff_string(back) == text);
      BOOST_TEST(back.primitive_count() == 1 + seed % 90);
      BOOST_TEST(back.degenerate_polygons == s.degenerate_polygons);
    }
  }
}

// The hard cases occur, each in a fair share of seeds.
BOOST_AUTO_TEST_CASE(the_cases_it_is_for_occur) {
  int eye_inside = 0, axis_view = 0, no_lights = 0, transparent = 0, degenerate = 0, concave = 0, patches = 0,
      cylinders = 0, lattice_faces = 0, big_floor = 0;
  const int n = 400;
  for (int seed = 1; seed <= n; ++seed) {
    const Scene s = random_scene(with(static_cast<std::uint64_t>(seed), 40));
    const Camera& c = s.camera;
    eye_inside += std::fabs(c.from.x) <= 1 && std::fabs(c.from.y) <= 1 && std::fabs(c.from.z) <= 1;
    const dvec3 v = c.at - c.from;
    axis_view += (v.x == 0) + (v.y == 0) + (v.z == 0) == 2;
    no_lights += s.lights.empty();
    transparent += analyse_effects(s).refraction;
    degenerate += s.degenerate_polygons > 0;
    bool has_concave = false, has_patch = false, has_cylinder = false, has_lattice_face = false, has_big = false;
    for (const Polygon& p : s.polygons) {
      has_concave |= p.vertices.size() == 6;
      has_patch |= !p.normals.empty();
      has_big |= std::fabs(p.vertices[0].x) >= 50;
      for (int a = 0; a < 3; ++a) {
        bool same = on_lattice(p.vertices[0][a], 1);
        for (const dvec3& q : p.vertices) same &= q[a] == p.vertices[0][a];
        has_lattice_face |= same;
      }
    }
    for (const Cone& k : s.cones) has_cylinder |= k.base_radius == k.apex_radius;
    concave += has_concave;
    patches += has_patch;
    cylinders += has_cylinder;
    lattice_faces += has_lattice_face;
    big_floor += has_big;
  }
  BOOST_TEST_MESSAGE("of " << n << ": eye inside " << eye_inside << ", axis view " << axis_view << ", no lights "
                           << no_lights << ", refraction " << transparent << ", degenerate " << degenerate
                           << ", concave " << concave << ", patches " << patches << ", cylinders " << cylinders
                           << ", lattice faces " << lattice_faces << ", big floor " << big_floor);
  for (int count : {eye_inside, axis_view, no_lights, transparent, degenerate, big_floor}) BOOST_TEST(count >= n / 20);
  for (int count : {concave, patches, cylinders, lattice_faces}) BOOST_TEST(count >= n / 2);
}

BOOST_AUTO_TEST_CASE(scale_scales_every_coordinate) {
  const Scene a = random_scene(with(11, 30, 1)), b = random_scene(with(11, 30, 1e4));
  BOOST_REQUIRE_EQUAL(a.spheres.size(), b.spheres.size());
  BOOST_REQUIRE_EQUAL(a.polygons.size(), b.polygons.size());
  for (std::size_t i = 0; i < a.spheres.size(); ++i) {
    BOOST_TEST(b.spheres[i].radius == a.spheres[i].radius * 1e4, boost::test_tools::tolerance(1e-8));
    BOOST_TEST(glm::length(b.spheres[i].centre - a.spheres[i].centre * 1e4) <= 1e-4 * glm::length(b.spheres[i].centre) + 1e-9);
  }
  BOOST_TEST(glm::length(b.camera.from - a.camera.from * 1e4) <= 1e-4 * glm::length(b.camera.from));
}

BOOST_AUTO_TEST_CASE(options_out_of_range_are_refused) {
  BOOST_CHECK_THROW(random_scene(with(1, 0)), std::invalid_argument);
  BOOST_CHECK_THROW(random_scene(with(1, 100001)), std::invalid_argument);
  BOOST_CHECK_THROW(random_scene(with(1, 10, 0)), std::invalid_argument);
  BOOST_CHECK_THROW(random_scene(with(1, 10, 1e7)), std::invalid_argument);
  BOOST_CHECK_THROW(random_scene(with(1, 10, std::nan(""))), std::invalid_argument);
  RandomSceneOptions o;
  o.resolution = 0;
  BOOST_CHECK_THROW(random_scene(o), std::invalid_argument);
}
