#define BOOST_TEST_MODULE scene_nff_writer
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <sstream>
#include <string>

#include "common/source_dir.h"
#include "scene/nff_reader.h"
#include "scene/nff_writer.h"

using namespace transray::scene;
namespace fs = std::filesystem;

namespace {

const Material& mat(const Scene& s, std::uint32_t i) { return s.materials.at(i); }
bool same(const Material& a, const Material& b) {
  return a.colour == b.colour && a.kd == b.kd && a.ks == b.ks && a.shine == b.shine && a.t == b.t &&
         a.ior == b.ior;
}

// Equal scenes up to material numbering (the writer emits one 'f' per run).
void check_equal(const Scene& a, const Scene& b) {
  BOOST_TEST((a.camera.from == b.camera.from));
  BOOST_TEST((a.camera.at == b.camera.at));
  BOOST_TEST((a.camera.up == b.camera.up));
  BOOST_TEST(a.camera.angle_deg == b.camera.angle_deg);
  BOOST_TEST(a.camera.hither == b.camera.hither);
  BOOST_TEST(a.camera.xres == b.camera.xres);
  BOOST_TEST(a.camera.yres == b.camera.yres);
  BOOST_TEST((a.background == b.background));
  BOOST_TEST_REQUIRE(a.lights.size() == b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    BOOST_TEST((a.lights[i].position == b.lights[i].position));
    BOOST_TEST((a.lights[i].colour == b.lights[i].colour));
    BOOST_TEST(a.lights[i].has_colour == b.lights[i].has_colour);
  }
  BOOST_TEST_REQUIRE(a.spheres.size() == b.spheres.size());
  for (std::size_t i = 0; i < a.spheres.size(); ++i) {
    BOOST_TEST_REQUIRE((a.spheres[i].centre == b.spheres[i].centre));
    BOOST_TEST_REQUIRE(a.spheres[i].radius == b.spheres[i].radius);
    BOOST_TEST_REQUIRE(same(mat(a, a.spheres[i].material), mat(b, b.spheres[i].material)));
  }
  BOOST_TEST_REQUIRE(a.cones.size() == b.cones.size());
  for (std::size_t i = 0; i < a.cones.size(); ++i) {
    BOOST_TEST_REQUIRE((a.cones[i].base == b.cones[i].base));
    BOOST_TEST_REQUIRE((a.cones[i].apex == b.cones[i].apex));
    BOOST_TEST_REQUIRE(a.cones[i].base_radius == b.cones[i].base_radius);
    BOOST_TEST_REQUIRE(a.cones[i].apex_radius == b.cones[i].apex_radius);
    BOOST_TEST_REQUIRE(same(mat(a, a.cones[i].material), mat(b, b.cones[i].material)));
  }
  BOOST_TEST_REQUIRE(a.polygons.size() == b.polygons.size());
  for (std::size_t i = 0; i < a.polygons.size(); ++i) {
    BOOST_TEST_REQUIRE((a.polygons[i].vertices == b.polygons[i].vertices));
    BOOST_TEST_REQUIRE((a.polygons[i].normals == b.polygons[i].normals));
    BOOST_TEST_REQUIRE(same(mat(a, a.polygons[i].material), mat(b, b.polygons[i].material)));
  }
  BOOST_TEST(a.degenerate_polygons == b.degenerate_polygons);
}

}  // namespace

BOOST_AUTO_TEST_CASE(spd_scenes_round_trip_exactly) {
  for (const char* name : {"balls-s2", "gears-s2", "teapot-s2", "rings-s2", "tree-s6", "mount-s3"}) {
    BOOST_TEST_CONTEXT(name) {
      const Scene a = read_nff_file(transray::tb::spd_dir() + "/" + name + ".nff");
      const std::string text = nff_string(a, "round trip\nof " + std::string(name));
      const Scene b = read_nff_string(text, "written.nff");
      check_equal(a, b);
      BOOST_TEST(text.rfind("# round trip\n# of ", 0) == 0u);
      BOOST_TEST(nff_string(b) == nff_string(a));  // writing is a function of the values
    }
  }
}

BOOST_AUTO_TEST_CASE(awkward_values_round_trip) {
  Scene s;
  s.camera.from = {0.1, 1e-300, -0.0};
  s.camera.at = {1.0 / 3.0, 2e300, 5};
  s.camera.up = {0, 0, 1};
  s.lights.push_back({{1, 2, 3}, {0.5, 0.25, 0.125}, true});
  s.lights.push_back({{4, 5, 6}, {1, 1, 1}, false});
  s.materials.push_back(Material{});
  s.spheres.push_back({{4.9e-324, 0, 0}, 1.0 / 7.0, 0});
  const Scene b = read_nff_string(nff_string(s), "t.nff");
  check_equal(s, b);
  BOOST_TEST(nff_string(s).find("-0") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(atomic_write_replaces_and_leaves_no_temporary) {
  const fs::path dir = fs::temp_directory_path() / ("transray_writer_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "out.nff").string();
  write_file_atomically(path, "first\n");
  write_file_atomically(path, "second\n");
  std::ifstream in(path);
  std::stringstream got;
  got << in.rdbuf();
  BOOST_TEST(got.str() == "second\n");
  const auto entries = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  BOOST_TEST(entries == 1);
  BOOST_CHECK_THROW(write_file_atomically((dir / "missing" / "x.nff").string(), "x"), std::runtime_error);
  fs::remove_all(dir);
}
