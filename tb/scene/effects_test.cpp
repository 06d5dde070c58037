#define BOOST_TEST_MODULE scene_effects
#include <boost/test/unit_test.hpp>

#include <string>

#include "common/source_dir.h"
#include "scene/effects.h"
#include "scene/nff_reader.h"

using namespace transray::scene;

namespace {
const std::string kView = "v from 0 0 5 at 0 0 0 up 0 1 0 angle 45 hither 0 resolution 8 8\n";
Effects of(const std::string& body) { return analyse_effects(read_nff_string(kView + body, "t.nff")); }
}  // namespace

BOOST_AUTO_TEST_CASE(diffuse_lit_scene_has_shadows_only) {
  const Effects e = of("l 1 1 1\nf 1 1 1 1 0 0 0 1\ns 0 0 0 1\n");
  BOOST_TEST(e.shadows);
  BOOST_TEST(!e.highlights);
  BOOST_TEST(!e.reflection);
  BOOST_TEST(!e.refraction);
}

BOOST_AUTO_TEST_CASE(no_lights_no_shadows_no_highlights) {
  const Effects e = of("f 1 1 1 1 0.5 20 0.5 1.5\ns 0 0 0 1\n");
  BOOST_TEST(!e.shadows);
  BOOST_TEST(!e.highlights);
  BOOST_TEST(e.reflection);  // mirror and transmission need no light
  BOOST_TEST(e.refraction);
}

BOOST_AUTO_TEST_CASE(black_surfaces_cast_no_shadow_rays) {
  const Effects e = of("l 1 1 1\nf 1 1 1 0 0 0 0.9 1.5\ns 0 0 0 1\n");
  BOOST_TEST(!e.shadows);
  BOOST_TEST(e.refraction);
}

BOOST_AUTO_TEST_CASE(specular_without_exponent_is_mirror_without_highlight) {
  const Effects e = of("l 1 1 1\nf 1 1 1 0 0.5 0 0 1\ns 0 0 0 1\n");
  BOOST_TEST(e.shadows);  // Ks > 0 alone is a lit surface
  BOOST_TEST(!e.highlights);
  BOOST_TEST(e.reflection);
  const Effects h = of("l 1 1 1\nf 1 1 1 0 0.5 10 0 1\ns 0 0 0 1\n");
  BOOST_TEST(h.highlights);
}

BOOST_AUTO_TEST_CASE(unused_materials_do_not_count) {
  // The glass and mirror materials are overridden before any primitive uses them.
  const Effects e = of("l 1 1 1\nf 1 1 1 0 0.9 50 0.9 1.5\nf 1 1 1 1 0 0 0 1\np 3 0 0 0 1 0 0 0 1 0\n"
                       "c 0 0 0 1 0 0 1 1\nf 0 0 0 0 1 1 1 1.5\n");
  BOOST_TEST(e.shadows);
  BOOST_TEST(!e.highlights);
  BOOST_TEST(!e.reflection);
  BOOST_TEST(!e.refraction);
}

BOOST_AUTO_TEST_CASE(cones_and_polygons_count_as_users) {
  BOOST_TEST(of("f 1 1 1 0 0 0 0.5 1.5\nc 0 0 0 1 0 0 1 1\n").refraction);
  BOOST_TEST(of("f 1 1 1 0 0.5 0 0 1\np 3 0 0 0 1 0 0 0 1 0\n").reflection);
  BOOST_TEST(!of("f 1 1 1 0 0.5 0 0 1\n").reflection);  // no primitive at all
}

BOOST_AUTO_TEST_CASE(spd_scenes) {
  const std::string d = transray::tb::spd_dir();
  const Effects mount = analyse_effects(read_nff_file(d + "/mount.nff"));
  BOOST_TEST(mount.refraction);
  BOOST_TEST(mount.reflection);
  BOOST_TEST(mount.shadows);
  const Effects balls = analyse_effects(read_nff_file(d + "/balls.nff"));
  BOOST_TEST(balls.reflection);
  BOOST_TEST(balls.highlights);
  BOOST_TEST(!balls.refraction);
  const Effects tetra = analyse_effects(read_nff_file(d + "/tetra.nff"));
  BOOST_TEST(tetra.shadows);
  BOOST_TEST(!tetra.reflection);
  BOOST_TEST(!tetra.refraction);
  BOOST_TEST(!tetra.highlights);
  BOOST_TEST(analyse_effects(read_nff_file(d + "/gears.nff")).refraction);
}
