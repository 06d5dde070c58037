#define BOOST_TEST_MODULE scene_nff_errors
#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "common/source_dir.h"
#include "scene/nff_reader.h"

using namespace transray::scene;

namespace {

// Lines 1-7: a valid view; line 8: a material.  Each case's text starts on line 9.
const std::string kView =
    "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0.01\nresolution 64 64\n";
const std::string kMat = "f 1 1 1 1 0 0 0 1\n";
const std::string kHead = kView + kMat;

// The scene must be rejected at exactly line:column with a message containing `what`,
// and what() must be the full "file:line:column: error: ..." line.
void expect_error(const std::string& text, int line, int column, const std::string& what) {
  try {
    read_nff_string(text, "bad.nff");
  } catch (const NffError& e) {
    const std::string msg = e.what();
    BOOST_TEST(e.file() == "bad.nff");
    BOOST_TEST(e.line() == line, "line " << e.line() << " != " << line << " in: " << msg);
    BOOST_TEST(e.column() == column, "column " << e.column() << " != " << column << " in: " << msg);
    BOOST_TEST(msg.find(what) != std::string::npos, "'" << what << "' not in: " << msg);
    const std::string prefix = "bad.nff:" + std::to_string(line) + ":" + std::to_string(column) + ": error: ";
    BOOST_TEST(msg.rfind(prefix, 0) == 0u, "prefix '" << prefix << "' missing in: " << msg);
    return;
  }
  BOOST_FAIL("scene accepted, expected an error at " << line << ":" << column << " (" << what << ")");
}

}  // namespace

BOOST_AUTO_TEST_CASE(truncated_sphere) {
  expect_error(kHead + "s 0 0", 9, 6, "expected a number for sphere centre z, got end of file");
}

BOOST_AUTO_TEST_CASE(truncated_polygon) {
  expect_error(kHead + "p 3\n0 0 0\n1 0 0\n0 1", 12, 4,
               "expected a number for polygon vertex 3 z, got end of file");
}

BOOST_AUTO_TEST_CASE(truncated_view) {
  expect_error("v\nfrom 0 0 5\nat 0 0", 3, 7, "expected a number for camera at z, got end of file");
}

BOOST_AUTO_TEST_CASE(bad_number) {
  expect_error(kHead + "s 0 0 0 abc\n", 9, 9, "expected a number for sphere radius, got 'abc'");
  expect_error(kHead + "s 0 0 0 1.5x\n", 9, 9, "expected a number for sphere radius, got '1.5x'");
  expect_error(kHead + "s 0 1,5 0 1\n", 9, 5, "sphere centre y, got '1,5'");
}

BOOST_AUTO_TEST_CASE(non_finite_numbers) {
  expect_error(kHead + "s 0 nan 0 1\n", 9, 5, "expected a finite number for sphere centre y, got 'nan'");
  expect_error(kHead + "s 0 0 -inf 1\n", 9, 7, "finite number for sphere centre z, got '-inf'");
  expect_error(kHead + "s 0 0 0 1e999\n", 9, 9, "finite number for sphere radius, got '1e999'");
  expect_error(kView + "f 1 1 1 Infinity 0 0 0 1\n", 8, 9, "finite number for material Kd");
}

BOOST_AUTO_TEST_CASE(nan_where_an_optional_light_colour_could_start) {
  expect_error(kView + "l 1 2 3 NaN 1 1\n", 8, 9, "finite number for light colour r, got 'NaN'");
}

BOOST_AUTO_TEST_CASE(polygon_with_too_few_vertices) {
  expect_error(kHead + "p 2\n0 0 0\n1 0 0\n", 9, 3, "polygon needs at least 3 vertices, got '2'");
  expect_error(kHead + "pp 0\n", 9, 4, "patch needs at least 3 vertices, got '0'");
}

BOOST_AUTO_TEST_CASE(negative_count) {
  expect_error(kHead + "p -4\n", 9, 3, "at least 3 vertices, got '-4'");
}

BOOST_AUTO_TEST_CASE(count_larger_than_the_file_can_hold) {
  expect_error(kHead + "p 1000000000\n0 0 0\n1 0 0\n0 1 0\n", 13, 1,
               "expected a number for polygon vertex 4 x, got end of file (the polygon vertex count "
               "'1000000000' at 9:3 is more than the rest of the file can hold)");
  expect_error(kHead + "pp 400000000 0 0 0 0 0 1 s 0 0 0 1\n", 9, 26,
               "expected a number for patch vertex 2 x, got 's' (the patch vertex count");
  expect_error(kHead + "p 99999999999999999999\n", 9, 3, "out of range");
}

BOOST_AUTO_TEST_CASE(count_not_an_integer) {
  expect_error(kHead + "p 3.0 0 0 0 1 0 0 0 1 0\n", 9, 3,
               "expected an integer for polygon vertex count, got '3.0'");
}

BOOST_AUTO_TEST_CASE(wrong_count_too_few_vertices_follow) {
  expect_error(kHead + "p 4\n0 0 0\n1 0 0\n0 1 0\ns 0 0 0 1\n", 13, 1,
               "expected a number for polygon vertex 4 x, got 's'");
}

BOOST_AUTO_TEST_CASE(wrong_count_too_many_vertices_follow) {
  expect_error(kHead + "p 3\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n", 13, 1,
               "expected a keyword (v b l f c s p pp), got the number '1': too many numbers after 'p' at 9:1");
}

BOOST_AUTO_TEST_CASE(patch_normal_missing_or_zero) {
  expect_error(kHead + "pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0\n", 13, 1,
               "expected a number for patch normal 3 nz, got end of file");
  expect_error(kHead + "pp 3\n0 0 0 0 0 1\n1 0 0 0 0 0\n0 1 0 0 0 1\n", 11, 7,
               "patch normal 2 is the zero vector");
}

BOOST_AUTO_TEST_CASE(camera_from_equals_at) {
  expect_error("v\nfrom 1 2 3\nat 1 2 3\nup 0 1 0\nangle 45\nhither 0\nresolution 8 8\n", 3, 1,
               "camera 'at' equals 'from'");
}

BOOST_AUTO_TEST_CASE(camera_up_parallel_or_zero) {
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 0 -2\nangle 45\nhither 0\nresolution 8 8\n", 4, 1,
               "camera 'up' is parallel to the view direction");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 0 0\nangle 45\nhither 0\nresolution 8 8\n", 4, 1,
               "camera 'up' is the zero vector");
}

BOOST_AUTO_TEST_CASE(camera_angle_out_of_range) {
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 0\nhither 0\nresolution 8 8\n", 5, 7,
               "camera angle must be > 0 and < 180 degrees, got '0'");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 180\nhither 0\nresolution 8 8\n", 5, 7,
               "got '180'");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle -30\nhither 0\nresolution 8 8\n", 5, 7,
               "got '-30'");
}

BOOST_AUTO_TEST_CASE(negative_and_absurd_resolution) {
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution -512 512\n", 7, 12,
               "resolution width must be >= 1, got '-512'");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution 512 0\n", 7, 16,
               "resolution height must be >= 1, got '0'");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution 100000 8\n", 7, 12,
               "exceeds the maximum 65536");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution 65536 65536\n", 7, 12,
               "pixels");
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution 512.5 512\n", 7, 12,
               "expected an integer for resolution width");
}

BOOST_AUTO_TEST_CASE(negative_hither) {
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither -1\nresolution 8 8\n", 6, 8,
               "camera hither must be >= 0");
}

BOOST_AUTO_TEST_CASE(view_block_incomplete_or_repeated) {
  expect_error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\n" + kMat, 7, 1,
               "expected 'resolution' in the 'v' block at 1:1, got 'f'");
  expect_error("v\nfrom 0 0 5\nfrom 0 0 6\n", 3, 1, "'from' given twice in the 'v' block (first at 2:1)");
  expect_error(kHead + "v from 0 0 5 at 0 0 0 up 0 1 0 angle 45 resolution 8 8\n", 9, 1,
               "a second 'v' block (the first is at 1:1)");
  expect_error(kHead + "s 0 0 0 1\nangle 30\n", 10, 1, "'angle' outside a 'v' block");
}

BOOST_AUTO_TEST_CASE(no_view_at_all) {
  expect_error(kMat + "s 0 0 0 1\n", 3, 1, "no 'v' block");
  expect_error("", 1, 1, "no 'v' block");
}

BOOST_AUTO_TEST_CASE(sphere_radius_not_positive) {
  expect_error(kHead + "s 0 0 0 0\n", 9, 9, "sphere radius must be > 0, got '0'");
  expect_error(kHead + "s 0 0 0 -1\n", 9, 9, "sphere radius must be > 0, got '-1'");
}

BOOST_AUTO_TEST_CASE(primitive_before_any_material) {
  expect_error(kView + "l 1 1 1\ns 0 0 0 1\n", 9, 1, "'s' before any 'f'");
  expect_error(kView + "  pp 3\n", 8, 3, "'pp' before any 'f'");
}

BOOST_AUTO_TEST_CASE(unknown_keyword) {
  expect_error(kHead + "sphere 0 0 0 1\n", 9, 1, "unknown keyword 'sphere'");
  expect_error(kHead + "S 0 0 0 1\n", 9, 1, "unknown keyword 'S'");
  expect_error(kHead + "s 0 0 0 1\n\x01\x7f\n", 10, 1, "unknown keyword '\\x01\\x7f'");
}

BOOST_AUTO_TEST_CASE(degenerate_cones) {
  expect_error(kHead + "c 0 0 0 1 0 0 0 0.5\n", 9, 11, "cone apex equals its base");
  expect_error(kHead + "c\n0 0 0 0\n0 0 1 -0\n", 11, 7, "cone has both radii zero");
}

BOOST_AUTO_TEST_CASE(bad_light_colour) {
  expect_error(kView + "l 1 2 3 0.5 0.5\nf 1 1 1 1 0 0 0 1\n", 9, 1,
               "expected a number for light colour b, got 'f'");
  expect_error(kView + "l 1 2 3 -1 1 1\n", 8, 9, "light colour r must be >= 0");
}

BOOST_AUTO_TEST_CASE(bad_materials) {
  expect_error(kView + "f 1 1 1 -0.5 0 0 0 1\n", 8, 9, "material Kd must be >= 0, got '-0.5'");
  expect_error(kView + "f 1 1 1 0.5 0 0 0.5 0\n", 8, 21, "index of refraction must be > 0 for a material with T > 0");
  expect_error(kView + "f 1 1 1 0.5 0 0 0\n", 9, 1, "expected a number for material index of refraction, got end of file");
  expect_error(kView + "f 1 -1 1 0.5 0 0 0 1\n", 8, 5, "material colour g must be >= 0");
}

BOOST_AUTO_TEST_CASE(background_short) {
  expect_error("b 0.1 0.2\n" + kView, 2, 1, "expected a number for background colour b, got 'v'");
}

BOOST_AUTO_TEST_CASE(missing_file_names_the_path) {
  try {
    read_nff_file("/nonexistent/dir/scene.nff");
    BOOST_FAIL("missing file accepted");
  } catch (const NffError& e) {
    const std::string msg = e.what();
    BOOST_TEST(msg.find("/nonexistent/dir/scene.nff") == 0u);
    BOOST_TEST(msg.find("cannot open") != std::string::npos);
  }
}

namespace {
std::string slurp_spd(const std::string& name) {
  std::ifstream in(transray::tb::spd_dir() + "/" + name, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

BOOST_AUTO_TEST_CASE(every_truncation_loads_or_fails_cleanly) {
  // Cutting a real file anywhere gives a scene or an NffError, never anything else.
  const std::string text = slurp_spd("balls-s1.nff");
  BOOST_TEST_REQUIRE(text.size() > 500u);
  std::size_t failed = 0;
  for (std::size_t n = 0; n <= text.size(); ++n) {
    try {
      read_nff_string(text.substr(0, n), "cut.nff");
    } catch (const NffError& e) {
      ++failed;
      BOOST_TEST_REQUIRE(e.line() >= 1);
      BOOST_TEST_REQUIRE(std::string(e.what()).rfind("cut.nff:", 0) == 0u);
    }
  }
  BOOST_TEST(failed > text.size() / 2);  // most cuts land inside a statement
}

BOOST_AUTO_TEST_CASE(random_byte_damage_loads_or_fails_cleanly) {
  const std::string text = slurp_spd("tetra-s2.nff");
  BOOST_TEST_REQUIRE(!text.empty());
  std::uint32_t state = 12345;  // fixed LCG: deterministic
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  const char alphabet[] = "0123456789.-+eE \n#abcpfslv\t\x01";
  std::size_t failed = 0;
  for (int round = 0; round < 3000; ++round) {
    std::string t = text;
    for (int k = 0; k < 3; ++k) t[next() % t.size()] = alphabet[next() % (sizeof alphabet - 1)];
    try {
      read_nff_string(t, "damaged.nff");
    } catch (const NffError& e) {
      ++failed;
      BOOST_TEST_REQUIRE(e.line() >= 1);
    }
  }
  BOOST_TEST(failed > 0u);
}

BOOST_AUTO_TEST_CASE(directory_is_not_a_scene) {
  try {
    read_nff_file(transray::tb::spd_dir());
    BOOST_FAIL("directory accepted");
  } catch (const NffError& e) {
    BOOST_TEST(std::string(e.what()).find("is a directory") != std::string::npos);
  }
}
