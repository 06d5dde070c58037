#define BOOST_TEST_MODULE scene_nff_reader
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/source_dir.h"
#include "scene/nff_reader.h"
#include "scene/polygon_area.h"

using namespace transray::scene;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The expected counts come from the file text alone, the way `grep -c` would find them:
// keywords are the only whitespace-separated tokens that are not numbers.
struct TextCounts {
  std::map<std::string, std::size_t> keyword;
  std::size_t polygon_vertices = 0, polygons_144 = 0;
};
TextCounts count_text(const std::string& text) {
  TextCounts c;
  std::istringstream in(text);
  std::string tok, prev;
  for (std::string line; std::getline(in, line);) {
    if (auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream ls(line);
    while (ls >> tok) {
      if (prev == "p" || prev == "pp") {
        const std::size_t n = std::stoul(tok);
        c.polygon_vertices += n;
        c.polygons_144 += n == 144;
      }
      if (!tok.empty() && std::isalpha(static_cast<unsigned char>(tok[0]))) ++c.keyword[tok];
      prev = tok;
    }
  }
  return c;
}

std::vector<std::string> spd_files() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(transray::tb::spd_dir()))
    if (e.path().extension() == ".nff") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

const std::string kView =
    "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0.01\nresolution 64 48\n";
const std::string kMat = "f 1 0.5 0.25 0.7 0.3 20 0 1\n";

}  // namespace

BOOST_AUTO_TEST_CASE(every_spd_scene_loads_with_text_counts) {
  const auto files = spd_files();
  BOOST_TEST_REQUIRE(files.size() >= 20u, "SPD folder " << transray::tb::spd_dir());
  for (const std::string& f : files) {
    BOOST_TEST_CONTEXT(f) {
      const std::string text = slurp(f);
      TextCounts t = count_text(text);
      const Scene s = read_nff_file(f);
      BOOST_TEST(s.source == f);
      BOOST_TEST(s.spheres.size() == t.keyword["s"]);
      BOOST_TEST(s.cones.size() == t.keyword["c"]);
      BOOST_TEST(s.polygons.size() == t.keyword["p"] + t.keyword["pp"]);
      BOOST_TEST(s.lights.size() == t.keyword["l"]);
      BOOST_TEST(s.materials.size() == t.keyword["f"]);
      std::size_t verts = 0, with_normals = 0, n144 = 0;
      for (const Polygon& p : s.polygons) {
        verts += p.vertices.size();
        with_normals += !p.normals.empty();
        n144 += p.vertices.size() == 144;
        if (!p.normals.empty()) BOOST_TEST(p.normals.size() == p.vertices.size());
      }
      BOOST_TEST(verts == t.polygon_vertices);
      BOOST_TEST(with_normals == t.keyword["pp"]);
      BOOST_TEST(n144 == t.polygons_144);
      for (const Sphere& sp : s.spheres) BOOST_TEST_REQUIRE(sp.material < s.materials.size());
      BOOST_TEST(s.degenerate_polygons <= s.polygons.size());
      BOOST_TEST_MESSAGE(fs::path(f).filename().string()
                         << ": " << s.degenerate_polygons << " degenerate polygons");
    }
  }
}

BOOST_AUTO_TEST_CASE(spd_scenes_known_contents) {
  // Values read off the files' first lines and the SPD Readme's object counts.
  const Scene balls = read_nff_file(transray::tb::spd_dir() + "/balls.nff");
  BOOST_TEST(balls.spheres.size() == 7381u);
  BOOST_TEST(balls.camera.from.x == 2.1);
  BOOST_TEST(balls.camera.up.z == 1.0);
  BOOST_TEST(balls.camera.hither == 0.01);
  BOOST_TEST(balls.camera.xres == 512);
  BOOST_TEST(balls.background.z == 0.753);
  BOOST_TEST(balls.spheres[0].radius == 0.5);
  BOOST_TEST(balls.spheres[1].centre.z == 0.544331);
  BOOST_TEST(balls.materials[1].shine == 3.0827);

  const Scene gears = read_nff_file(transray::tb::spd_dir() + "/gears.nff");
  std::size_t faces144 = 0;
  for (const Polygon& p : gears.polygons) faces144 += p.vertices.size() == 144;
  BOOST_TEST(faces144 == 128u);
  BOOST_TEST(gears.polygons.size() == 128u + 9216u + 1u);
  BOOST_TEST(gears.materials[1].t == 0.8);
  BOOST_TEST(gears.materials[1].ior == 1.1);
  BOOST_TEST(gears.materials[0].ior == 0.0);  // SPD writes ior 0 on opaque materials

  const Scene tree = read_nff_file(transray::tb::spd_dir() + "/tree.nff");
  BOOST_TEST(tree.lights.size() == 7u);
  BOOST_TEST(tree.cones.size() == 4095u);
  BOOST_TEST(tree.cones[0].base_radius == 0.15);  // "c 0 0 0 0.15 0 0 1 0.1005"
  BOOST_TEST(tree.cones[0].apex_radius == 0.1005);
  BOOST_TEST(tree.cones[0].apex.z == 1.0);

  const Scene teapot = read_nff_file(transray::tb::spd_dir() + "/teapot.nff");
  const auto it = std::find_if(teapot.polygons.begin(), teapot.polygons.end(),
                               [](const Polygon& p) { return !p.normals.empty(); });
  BOOST_TEST_REQUIRE((it != teapot.polygons.end()));
  // first pp: "1.4 0 2.4 -0.902861 -0 -0.429934"
  BOOST_TEST(it->vertices[0].x == 1.4);
  BOOST_TEST(it->normals[0].x == -0.902861);
  BOOST_TEST(it->normals[0].z == -0.429934);
}

BOOST_AUTO_TEST_CASE(gears_reads_fast_enough_to_matter) {
  // Not a timing assertion (host time is not deterministic): the figure is printed.
  const auto t0 = std::chrono::steady_clock::now();
  const Scene s = read_nff_file(transray::tb::spd_dir() + "/gears.nff");
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST_MESSAGE("gears.nff: " << s.polygons.size() << " polygons read in " << dt * 1e3 << " ms");
  BOOST_TEST(s.polygons.size() == 9345u);
}

BOOST_AUTO_TEST_CASE(cone_one_line_equals_three_lines) {
  const std::string one = kView + kMat + "c 0 0 0 0.5 0 0 2 -0.25\n";
  const std::string three = kView + kMat + "c\n0 0 0 0.5\n0 0 2 -0.25\n";
  const std::string odd = kView + kMat + "c 0\n 0\t0 0.5 0 0\n\n2 -0.25";
  for (const std::string& text : {one, three, odd}) {
    const Scene s = read_nff_string(text, "cone.nff");
    BOOST_TEST_REQUIRE(s.cones.size() == 1u);
    const Cone& c = s.cones[0];
    BOOST_TEST(c.base_radius == 0.5);
    BOOST_TEST(c.apex_radius == 0.25);  // negative radius: |r| stored
    BOOST_TEST(c.apex.z == 2.0);
    BOOST_TEST(c.base.z == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(cone_may_have_one_zero_radius) {
  const Scene s = read_nff_string(kView + kMat + "c 0 0 0 1 0 0 1 0\n", "t.nff");
  BOOST_TEST(s.cones.at(0).apex_radius == 0.0);
  BOOST_TEST(s.cones.at(0).base_radius == 1.0);
}

BOOST_AUTO_TEST_CASE(background_before_view) {
  const Scene a = read_nff_string("b 0.1 0.2 0.3\n" + kView + kMat + "s 0 0 0 1\n", "a.nff");
  const Scene b = read_nff_string(kView + "b 0.1 0.2 0.3\n" + kMat + "s 0 0 0 1\n", "b.nff");
  BOOST_TEST(a.background.x == 0.1);
  BOOST_TEST(a.background.z == 0.3);
  BOOST_TEST((a.background == b.background));
  BOOST_TEST(a.camera.xres == 64);
  BOOST_TEST(a.camera.yres == 48);
}

BOOST_AUTO_TEST_CASE(view_keywords_in_any_order_and_hither_optional) {
  const Scene s = read_nff_string(
      "v resolution 10 20 up 0 0 1 angle 30 at 1 2 3 from 4 5 6\n" + kMat + "s 0 0 0 1", "t.nff");
  BOOST_TEST(s.camera.xres == 10);
  BOOST_TEST(s.camera.yres == 20);
  BOOST_TEST(s.camera.from.x == 4.0);
  BOOST_TEST(s.camera.at.z == 3.0);
  BOOST_TEST(s.camera.angle_deg == 30.0);
  BOOST_TEST(s.camera.hither == Camera{}.hither);
}

BOOST_AUTO_TEST_CASE(light_colour_is_optional) {
  const Scene s = read_nff_string(kView +
                                      "l 1 2 3\n"
                                      "l 4 5 6 0.5 0.25 1\n"
                                      "l 7 8 9 l -1 -2 -3 1 0 0 f 1 1 1 1 0 0 0 1 s 0 0 0 1",
                                  "t.nff");
  BOOST_TEST_REQUIRE(s.lights.size() == 4u);
  BOOST_TEST(!s.lights[0].has_colour);
  BOOST_TEST((s.lights[0].colour == dvec3(1, 1, 1)));
  BOOST_TEST(s.lights[0].position.z == 3.0);
  BOOST_TEST(s.lights[1].has_colour);
  BOOST_TEST((s.lights[1].colour == dvec3(0.5, 0.25, 1)));
  BOOST_TEST(!s.lights[2].has_colour);
  BOOST_TEST(s.lights[3].has_colour);
  BOOST_TEST(s.lights[3].position.x == -1.0);
  BOOST_TEST(s.spheres.size() == 1u);
}

BOOST_AUTO_TEST_CASE(comments_anywhere) {
  const std::string text =
      "# header comment\n"
      "#\n" + kView +
      "  # indented comment\n" + kMat +
      "s 0 0 0 1 # trailing comment with keywords s p c 1 2 3\n"
      "c 0 0 0 1 # inside a cone\n 0 0 1 1\n"
      "s 1 1 1 2#glued to a number\n"
      "# last line without newline: s 9 9 9 9";
  const Scene s = read_nff_string(text, "t.nff");
  BOOST_TEST(s.spheres.size() == 2u);
  BOOST_TEST(s.cones.size() == 1u);
  BOOST_TEST(s.spheres[1].radius == 2.0);
}

BOOST_AUTO_TEST_CASE(crlf_tabs_and_number_spellings) {
  const std::string text =
      "v\r\nfrom 0 0 +5\r\nat 0 0 0\r\nup 0 1 0\r\nangle 4.5E1\r\nhither .01\r\nresolution +8 8\r\n"
      "f 1 1 1 1 0 0 0 1\r\n"
      "s\t1e-3\t-0\t1.\t2.5e+0\r\n"
      "s 0 0 0 1e-400\r\n";  // underflows to the smallest subnormal or zero: caught below
  try {
    read_nff_string(text, "t.nff");
    BOOST_FAIL("radius 1e-400 should not be accepted as a positive radius");
  } catch (const NffError& e) {
    BOOST_TEST(e.line() == 10);
    BOOST_TEST(e.column() == 9);
  }
  const Scene s = read_nff_string(text.substr(0, text.rfind("s 0 0 0")), "t.nff");
  BOOST_TEST(s.camera.from.z == 5.0);
  BOOST_TEST(s.camera.angle_deg == 45.0);
  BOOST_TEST(s.camera.hither == 0.01);
  BOOST_TEST(s.camera.xres == 8);
  BOOST_TEST(s.spheres.at(0).centre.x == 1e-3);
  BOOST_TEST(s.spheres.at(0).centre.z == 1.0);
  BOOST_TEST(s.spheres.at(0).radius == 2.5);
}

BOOST_AUTO_TEST_CASE(concave_144_vertex_polygon) {
  // A gear-like star: 72 teeth, alternating radii, so the outline is concave.
  std::ostringstream text;
  text.precision(17);
  text << kView << kMat << "p 144\n";
  std::vector<dvec3> expect;
  for (int i = 0; i < 144; ++i) {
    const double a = 2 * M_PI * i / 144, r = (i % 2) ? 1.0 : 0.8;
    expect.emplace_back(r * std::cos(a), r * std::sin(a), 0.25);
    text << expect.back().x << ' ' << expect.back().y << ' ' << expect.back().z << '\n';
  }
  const Scene s = read_nff_string(text.str(), "gear.nff");
  BOOST_TEST_REQUIRE(s.polygons.size() == 1u);
  BOOST_TEST(s.polygons[0].vertices.size() == 144u);
  BOOST_TEST(s.polygons[0].normals.empty());
  BOOST_TEST((s.polygons[0].vertices == expect));
  BOOST_TEST(s.degenerate_polygons == 0u);
  const dvec3 n = polygon_area_vector(s.polygons[0].vertices);
  BOOST_TEST(n.z > 0);  // counter-clockwise seen from +z
  BOOST_TEST(std::fabs(n.x) < 1e-12);
}

BOOST_AUTO_TEST_CASE(patch_normals_per_vertex) {
  const Scene s = read_nff_string(kView + kMat +
                                      "pp 3\n0 0 0 0 0 1\n1 0 0 0.1 0 1\n0 1 0 0 0.2 1\n"
                                      "p 3 0 0 1 1 0 1 0 1 1",
                                  "t.nff");
  BOOST_TEST_REQUIRE(s.polygons.size() == 2u);
  BOOST_TEST_REQUIRE(s.polygons[0].normals.size() == 3u);
  BOOST_TEST((s.polygons[0].normals[1] == dvec3(0.1, 0, 1)));
  BOOST_TEST((s.polygons[0].normals[2] == dvec3(0, 0.2, 1)));
  BOOST_TEST((s.polygons[0].vertices[1] == dvec3(1, 0, 0)));
  BOOST_TEST(s.polygons[1].normals.empty());
  BOOST_TEST(s.polygons[1].vertices[2].z == 1.0);
}

BOOST_AUTO_TEST_CASE(materials_attach_to_following_primitives) {
  const Scene s = read_nff_string(kView + kMat + "s 0 0 0 1\nf 0 1 0 0.5 0.5 3 0.5 1.5\ns 1 1 1 1 p 3 0 0 0 1 0 0 0 1 0",
                                  "t.nff");
  BOOST_TEST_REQUIRE(s.materials.size() == 2u);
  BOOST_TEST(s.spheres[0].material == 0u);
  BOOST_TEST(s.spheres[1].material == 1u);
  BOOST_TEST(s.polygons[0].material == 1u);
  BOOST_TEST(s.materials[1].t == 0.5);
  BOOST_TEST(s.materials[1].ior == 1.5);
  BOOST_TEST(s.materials[0].shine == 20.0);
  BOOST_TEST(s.materials[0].colour.z == 0.25);
}

BOOST_AUTO_TEST_CASE(zero_area_polygons_are_kept_and_counted) {
  const Scene s = read_nff_string(kView + kMat +
                                      "p 3 0 0 0 1 0 0 1 0 0\n"        // repeated vertex
                                      "p 3 0 0 0 1 1 1 2 2 2\n"        // collinear
                                      "p 4 0 0 0 1 0 0 1 1 0 0 1 0\n"  // a real square
                                      "p 3 0 0 0 1e-7 0 0 0 1e-7 0\n", // tiny but not zero
                                  "t.nff");
  BOOST_TEST(s.polygons.size() == 4u);
  BOOST_TEST(s.degenerate_polygons == 2u);
  BOOST_TEST(polygon_is_degenerate(s.polygons[0].vertices));
  BOOST_TEST(polygon_is_degenerate(s.polygons[1].vertices));
  BOOST_TEST(!polygon_is_degenerate(s.polygons[2].vertices));
  BOOST_TEST(!polygon_is_degenerate(s.polygons[3].vertices));
}

BOOST_AUTO_TEST_CASE(empty_scene_with_view_only) {
  const Scene s = read_nff_string(kView, "t.nff");
  BOOST_TEST(s.primitive_count() == 0u);
  BOOST_TEST(s.lights.empty());
}
