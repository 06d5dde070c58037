#define BOOST_TEST_MODULE render_skip_walk
#include <boost/test/unit_test.hpp>

#include <string>

#include "common/source_dir.h"
#include "render_test_util.h"

// The kernel's empty-space skipping (render/kernel.h: the box walk for small empty boxes,
// accel/skip.h's jump for large ones) against the plain cell-by-cell walk of the same
// kernel without a skip table (--no-skip): the same image and every ray statistic,
// including the walk's own counters (cells_visited, subregion_entries), which the
// simulated machine charges; its workers hold no table.  Scenes with large empty spaces
// and many small ones, reflection and refraction, both precisions, on a fine grid where
// both small boxes (walked) and large ones (jumped) occur: a miscount of one cell in
// either path fails these checks (tried by mutation).

using namespace transray;

namespace {

void check_same_with_and_without_skip(const scene::Scene& sc, render::RenderSettings on) {
  render::RenderSettings off = on;
  off.empty_space_skipping = false;
  const render::RenderResult a = tb::render_scene(sc, on), b = tb::render_scene(sc, off);
  BOOST_TEST((a.film.slots() == b.film.slots()));
  const render::RayStats& x = a.report.stats;
  const render::RayStats& y = b.report.stats;
  BOOST_TEST(x.cells_visited == y.cells_visited);
  BOOST_TEST(x.subregion_entries == y.subregion_entries);
  BOOST_TEST(x.intersection_tests == y.intersection_tests);
  BOOST_TEST(x.mailbox_skips == y.mailbox_skips);
  BOOST_TEST(x.total_rays() == y.total_rays());
  BOOST_TEST((x == y));  // every counter, and the charged operation counts
  BOOST_TEST(x.cells_visited > 2 * x.processed);  // walks long enough to skip in
}

}  // namespace

BOOST_AUTO_TEST_CASE(skipping_walks_reproduce_the_cell_walk) {
  for (const char* name : {"tetra-s2", "balls-s1", "mount-s3", "rings-s2"}) {
    const scene::Scene sc = scene::read_nff_file(tb::spd_dir() + "/" + name + ".nff");
    for (render::Precision p : {render::Precision::single_, render::Precision::double_}) {
      BOOST_TEST_CONTEXT(name << (p == render::Precision::single_ ? " float" : " double")) {
        render::RenderSettings s = tb::small_settings(48, 40, p);
        s.grid_density = 40;  // a fine grid: many small and some large empty boxes
        check_same_with_and_without_skip(sc, s);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(skipping_from_an_eye_inside_the_grid) {
  // The eye inside the grid box, rays leaving in every direction, a shiny floor.
  const std::string nff =
      "v\nfrom 0.1 0.2 0.3\nat 1 0.5 0.2\nup 0 0 1\nangle 100\nhither 0.01\nresolution 40 40\n"
      "b 0.1 0.2 0.3\nl 0.5 0.5 2\nl -1 -1 1\n"
      "f 0.8 0.3 0.2 0.5 0.5 20 0 1\ns 2 0.5 0.2 0.3\ns -2 -1 0 0.5\ns 0 2 -0.5 0.2\n"
      "f 0.5 0.5 0.5 0.6 0.2 10 0.6 1.5\ns 0.7 -0.8 0.4 0.25\n"
      "p 4\n-4 -4 -1\n4 -4 -1\n4 4 -1\n-4 4 -1\n";
  const scene::Scene sc = scene::read_nff_string(nff, "inside.nff");
  for (render::Precision p : {render::Precision::single_, render::Precision::double_}) {
    render::RenderSettings s = tb::small_settings(40, 40, p);
    s.grid_density = 400;
    s.grid_no_globals = true;  // the floor in the grid too: its cells are not empty
    check_same_with_and_without_skip(sc, s);
  }
}
