// The ray statistics of `transray render --spd` checked against the SPD's own published
// table (tb/spd/spd_published.json, from the SPD Readme), within the Readme's stated
// agreement of about 10% between classical ray tracers.  The renderer is run as a
// separate process, exactly as a user runs it, so this checks the command too.
#define BOOST_TEST_MODULE spd_published
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "common/source_dir.h"

namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  BOOST_REQUIRE_MESSAGE(in, "cannot open " << path);
  return nlohmann::json::parse(in);
}

void check_scene(const std::string& scene) {
  const auto published = read_json(transray::tb::source_dir() + "/tb/spd/spd_published.json");
  const double tolerance = published.at("tolerance").get<double>();
  const auto& want = published.at("scenes").at(scene);

  const char* exe = std::getenv("TRANSRAY_EXE");
  BOOST_REQUIRE_MESSAGE(exe, "TRANSRAY_EXE not set");
  const std::string stats = "spd_" + scene + ".json";
  const std::string image = "spd_" + scene + ".png";
  const std::string cmd = std::string(exe) + " render " + transray::tb::spd_dir() + "/" + scene +
                          ".nff --spd --threads 2 --stats " + stats + " --out " + image;
  BOOST_REQUIRE_EQUAL(std::system(cmd.c_str()), 0);
  const auto rays = read_json(stats).at("rays");
  std::remove(stats.c_str());
  std::remove(image.c_str());

  BOOST_CHECK_EQUAL(rays.at("eye").get<long>(), 513L * 513L);
  for (const char* key : {"eye_hits", "reflected", "refracted", "shadow"}) {
    const double expected = want.at(key).get<double>();
    const double got = rays.at(key).get<double>();
    BOOST_TEST_INFO(scene << " rays." << key << ": got " << got << ", SPD published " << expected);
    if (expected == 0)
      BOOST_CHECK_EQUAL(got, 0);
    else
      BOOST_CHECK_LE(std::abs(got - expected) / expected, tolerance);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(balls) { check_scene("balls"); }
BOOST_AUTO_TEST_CASE(gears) { check_scene("gears"); }
BOOST_AUTO_TEST_CASE(mount) { check_scene("mount"); }
BOOST_AUTO_TEST_CASE(rings) { check_scene("rings"); }
BOOST_AUTO_TEST_CASE(teapot) { check_scene("teapot"); }
BOOST_AUTO_TEST_CASE(tetra) { check_scene("tetra"); }
BOOST_AUTO_TEST_CASE(tree) { check_scene("tree"); }
