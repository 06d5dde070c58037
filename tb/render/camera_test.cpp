#define BOOST_TEST_MODULE render_camera
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstring>
#include <utility>

#include "common/source_dir.h"
#include "render/camera.h"
#include "render/eye_rays.h"
#include "render_test_util.h"

using namespace transray;
using render::CameraFrame;

namespace {
double angle_deg(const rt::dvec3& a, const rt::dvec3& b) {
  return std::acos(std::clamp(glm::dot(a, b) / (glm::length(a) * glm::length(b)), -1.0, 1.0)) * 180.0 / M_PI;
}
scene::Camera cam(rt::dvec3 from, rt::dvec3 at, rt::dvec3 up, double angle) {
  scene::Camera c;
  c.from = from;
  c.at = at;
  c.up = up;
  c.angle_deg = angle;
  return c;
}
}  // namespace

BOOST_AUTO_TEST_CASE(angle_is_between_first_and_last_pixel_centres) {
  for (int n : {2, 5, 64, 513}) {
    for (double a : {10.0, 45.0, 90.0, 135.0}) {
      const CameraFrame f = CameraFrame::from_scene(cam({1, 2, 3}, {4, -1, 7}, {0, 0, 1}, a), n, n);
      const double cy = 0.5 * (n - 1);
      BOOST_TEST(angle_deg(f.direction(0, cy), f.direction(n - 1, cy)) == a, boost::test_tools::tolerance(1e-9));
      BOOST_TEST(angle_deg(f.direction(cy, 0), f.direction(cy, n - 1)) == a, boost::test_tools::tolerance(1e-9));
      // The optical axis is the image centre.
      BOOST_TEST(angle_deg(f.direction(cy, cy), rt::dvec3(3, -3, 4)) < 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(non_square_image_angle_spans_the_larger_dimension) {
  const CameraFrame f = CameraFrame::from_scene(cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60), 80, 40);
  BOOST_TEST(angle_deg(f.direction(0, 19.5), f.direction(79, 19.5)) == 60.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(angle_deg(f.direction(39.5, 0), f.direction(39.5, 39)) < 60.0);
}

BOOST_AUTO_TEST_CASE(up_need_not_be_unit_or_orthogonal) {
  // up tilted towards the view direction and scaled: same frame as the orthogonal up.
  const CameraFrame a = CameraFrame::from_scene(cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 45), 32, 32);
  const CameraFrame b = CameraFrame::from_scene(cam({0, 0, 0}, {0, 0, -1}, {0, 7, -5}, 45), 32, 32);
  for (int i = 0; i < 3; ++i) {
    BOOST_TEST(a.up[i] == b.up[i], boost::test_tools::tolerance(1e-12));
    BOOST_TEST(a.right[i] == b.right[i], boost::test_tools::tolerance(1e-12));
  }
  BOOST_TEST(std::fabs(glm::dot(b.up, b.forward)) < 1e-12);
  BOOST_TEST(std::fabs(glm::dot(b.right, b.forward)) < 1e-12);
  BOOST_TEST(glm::length(b.up) == 1.0, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(right_handed_orientation) {
  // Looking down -z with up +y: image right is +x, image top is +y.
  const CameraFrame f = CameraFrame::from_scene(cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 45), 33, 33);
  BOOST_TEST(f.right.x == 1.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.direction(32, 16).x > 0);  // last column is right
  BOOST_TEST(f.direction(16, 0).y > 0);   // first row is the top
}

BOOST_AUTO_TEST_CASE(degenerate_camera_is_an_error) {
  BOOST_CHECK_THROW(CameraFrame::from_scene(cam({0, 0, 0}, {0, 0, -1}, {0, 0, 3}, 45), 8, 8), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(handedness_scene_renders_red_right_green_top_blue_bottom_left) {
  // scenes/handedness.nff: red sphere at +x, green at +y, blue at (-x, -y), eye on +z.
  auto r = tb::render_scene(scene::read_nff_file(tb::scenes_dir() + "/handedness.nff"), tb::small_settings(64, 64));
  const int w = 64;
  auto lin = r.film.resolve_linear();
  // Sum of each channel over the image halves.
  double red_right = 0, red_left = 0, green_top = 0, green_bottom = 0, blue_bl = 0, blue_tr = 0;
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      const double* p = &lin[3 * (y * w + x)];
      (x >= w / 2 ? red_right : red_left) += p[0];
      (y < w / 2 ? green_top : green_bottom) += p[1];
      if (x < w / 2 && y >= w / 2) blue_bl += p[2];
      if (x >= w / 2 && y < w / 2) blue_tr += p[2];
    }
  BOOST_TEST(red_right > 10 * red_left);
  BOOST_TEST(green_top > 10 * green_bottom);
  BOOST_TEST(blue_bl > 10 * blue_tr);
  BOOST_TEST(red_right > 1.0);
}

BOOST_AUTO_TEST_CASE(jitter_depends_on_pixel_sample_and_seed_only) {
  double x0, y0, x1, y1;
  render::sample_jitter(17, 3, 0, x0, y0);
  render::sample_jitter(17, 3, 0, x1, y1);
  BOOST_TEST(x0 == x1);
  BOOST_TEST(y0 == y1);
  render::sample_jitter(17, 4, 0, x1, y1);
  BOOST_TEST((x0 != x1 || y0 != y1));
  render::sample_jitter(17, 3, 1, x1, y1);
  BOOST_TEST((x0 != x1 || y0 != y1));
  for (std::uint32_t s = 0; s < 1000; ++s) {
    render::sample_jitter(s * 7919u, s, 5, x0, y0);
    BOOST_TEST((x0 >= -0.5 && x0 < 0.5 && y0 >= -0.5 && y0 < 0.5));
  }
}

BOOST_AUTO_TEST_CASE(spd_corner_rays) {
  render::FilmLayout l{4, 3, 1, true};
  BOOST_TEST(l.slot_count() == 20u);
  double x, y;
  render::sample_position(l, 0, 0, 0, x, y);
  BOOST_TEST(x == -0.5);
  BOOST_TEST(y == -0.5);
  render::sample_position(l, 19, 0, 0, x, y);
  BOOST_TEST(x == 3.5);
  BOOST_TEST(y == 2.5);
}

// The native renderer's eye-ray table (eye_rays.h) must give exactly eye_ray's messages:
// the machine shoots eye_ray, and the images must agree bit for bit.
template <class R>
void check_eye_table(const CameraFrame& f, const render::FilmLayout& layout) {
  BOOST_REQUIRE(render::EyeRayTable::applies(layout));
  const render::EyeRayTable table(f, layout);
  const std::uint32_t sw = layout.slot_width(), sh = layout.slot_height();
  std::uint32_t checked = 0;
  for (std::uint32_t y = 0; y < sh; ++y)
    for (std::uint32_t x = 0; x < sw; ++x) {
      const render::RayMessage<R> a = table.ray<R>(x, y);
      const render::RayMessage<R> b = render::eye_ray<R>(f, layout, y * sw + x, 0, 7);
      BOOST_REQUIRE(std::memcmp(&a.direction, &b.direction, sizeof a.direction) == 0);
      BOOST_REQUIRE(std::memcmp(&a.origin, &b.origin, sizeof a.origin) == 0);
      BOOST_REQUIRE(std::memcmp(&a.weight, &b.weight, sizeof a.weight) == 0);
      BOOST_REQUIRE(a.slot == b.slot);
      BOOST_REQUIRE(a.t_max == b.t_max);
      BOOST_REQUIRE(a.kind == b.kind);
      BOOST_REQUIRE(a.depth == b.depth);
      BOOST_REQUIRE(a.global_prim == b.global_prim);
      ++checked;
    }
  BOOST_TEST(checked == layout.slot_count());
}

BOOST_AUTO_TEST_CASE(eye_ray_table_equals_eye_ray) {
  const scene::Camera cams[] = {cam({1, 2, 3}, {4, -1, 7}, {0, 0, 1}, 45),
                                cam({0.3, -7, 1e3}, {0, 0, 0}, {0.2, 3, 0.1}, 33.3),  // up not orthogonal
                                cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 90)};
  for (const scene::Camera& c : cams)
    for (auto wh : {std::pair<int, int>{37, 23}, {16, 16}, {1, 5}}) {
      render::FilmLayout centres;
      centres.width = wh.first;
      centres.height = wh.second;
      render::FilmLayout corners = centres;
      corners.corners = true;
      const CameraFrame f = CameraFrame::from_scene(c, wh.first, wh.second);
      check_eye_table<float>(f, centres);
      check_eye_table<double>(f, centres);
      check_eye_table<float>(f, corners);
      check_eye_table<double>(f, corners);
    }
  render::FilmLayout jittered;
  jittered.width = jittered.height = 4;
  jittered.spp = 4;
  BOOST_TEST(!render::EyeRayTable::applies(jittered));
}
