#pragma once
// The points of a design-space sweep (`transray sweep`): the cartesian product of the
// --vary axes, in command-line order with the LAST axis varying fastest, and the
// `transray render` command line of each point.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace transray::app::sweep {

// One --vary NAME=V1,V2,...: NAME is a `transray render` option without its dashes
// (grid, link-rate, spp, ...; passed as --NAME V), `scene` (the scene file itself, in
// place of the SCENE argument), or any machine field (passed as --set NAME=V, which the
// machine's configuration checks).
struct Axis {
  std::string name;
  std::vector<std::string> values;
  bool render_option = false;  // --NAME V rather than --set NAME=V
  // Axes of one group change together (parse_vary: one --vary naming several settings):
  // the k-th point of the group takes each axis's k-th value.  -1: a group of its own.
  int group = -1;
};

// Parses "NAME=V1,V2,..."; throws std::invalid_argument naming what was expected.  A
// value START:STOP:STEP stands for START, START + STEP, ... up to STOP, and
// START:STOP:xFACTOR for START, START x FACTOR, ... (numbers; STOP included when a step
// lands on it; not on the scene axis, whose file names may hold a colon).
Axis parse_axis(const std::string& spec);

// One --vary: "NAME=V1,V2,..." is one axis; several such parts separated by spaces
// ("link=os,ds link-rate=20e6,100e6") are linked axes, one group, which must have as many
// values each (a part without '=' belongs to the one before: a file name with a space).
// Every axis returned gets `group`.  Throws std::invalid_argument naming what was expected.
std::vector<Axis> parse_vary(const std::string& spec, int group);

// A value xFACTOR or *FACTOR (x0.5, x2: no colon, so not a range) stands for FACTOR
// times the value the machine file gives the axis's field, which `base` returns (nullopt
// if it has none that is a number); a whole-number field stays whole, rounded to the
// nearest.  has_relative_values says whether any axis has one; resolve_relative_values
// replaces them all, and throws std::invalid_argument naming the axis for a setting that
// is not one machine field (grid, spp), a field without a numeric base, or a factor
// that is not a positive number.
struct BaseValue {
  double value;
  bool whole;  // an integer field (its JSON value is an integer)
};
bool has_relative_values(const std::vector<Axis>& axes);
void resolve_relative_values(std::vector<Axis>& axes,
                             const std::function<std::optional<BaseValue>(const std::string& field)>& base);

// Names that are `transray render` options rather than machine fields.
bool is_render_option(const std::string& name);

// The axis that varies the scene file (--vary scene=a.nff,b.nff), or -1.
int scene_axis(const std::vector<Axis>& axes);

struct Point {
  std::vector<std::string> values;  // one per axis; "" (one at a time): the axis is left at its default
};

// The settings an axis sets: a machine field, or the fields a render shorthand stands
// for (grid: grid.rows and grid.cols; routers: routers_per_worker; link-rate: link.rate).
std::vector<std::string> fields_of(const Axis& a);

// Every combination, the last axis fastest; linked axes (one group) move as one, at the
// place of the group's first axis.  Throws if there are none or too many, or if two axes
// set one setting (fields_of).
std::vector<Point> expand(const std::vector<Axis>& axes, std::size_t max_points = 10000);

// One factor at a time (`sweep --one-at-a-time`): first the base point, which sets no
// axis (the machine file's and the renderer's defaults), then each factor's values in
// turn with every other axis at its default; a factor is an axis or a group of linked
// axes.  The same checks as expand; a scene axis is refused (the base needs one scene).
std::vector<Point> expand_one_at_a_time(const std::vector<Axis>& axes, std::size_t max_points = 10000);

// The first axis a one-at-a-time point sets (its factor's first axis), or the number of
// axes for the base point, which sets none.
std::size_t first_set_axis(const Point& p);

// What in the fixed render options (after --) sets a setting an axis varies, which would
// run every point with the fixed value; "" if nothing does.
std::string fixed_option_conflict(const std::vector<Axis>& axes, const std::vector<std::string>& fixed);

// The render arguments of one point (after `transray render SCENE`; a scene axis is the
// SCENE, point_scene, not an argument).
std::vector<std::string> point_arguments(const std::vector<Axis>& axes, const Point& p);
// The scene file a point renders: its scene axis's value, else `scene`.
std::string point_scene(const std::vector<Axis>& axes, const Point& p, const std::string& scene);

// The arguments of the native render of the same image: `args` (a point's render
// arguments) without the machine's options (platform/machine_options.h, --arch and
// --progress, each with its value), with --native.
std::vector<std::string> native_arguments(const std::vector<std::string>& args);

// --out or --stats among the fixed render options (the sweep writes those per point): a
// message saying so, else "".
std::string fixed_output_refusal(const std::vector<std::string>& fixed);
// The fixed render options with each output file a point writes (--vcd, --timeline,
// --timeline-svg, --timeline-links, --network-svg) replaced by that point's own,
// file("vcd"), file("timeline.csv"), file("timeline.svg"), file("timeline-links.csv"),
// file("network.svg"): the points run at once and would write one file.
std::vector<std::string> with_point_outputs(const std::vector<std::string>& fixed,
                                            const std::function<std::string(const char* ext)>& file);

// "grid=2x2 link-rate=10e6": how a point is named in progress lines and errors (the
// axes it sets; "base" for a one-at-a-time sweep's base point).
std::string point_label(const std::vector<Axis>& axes, const Point& p);

}  // namespace transray::app::sweep
