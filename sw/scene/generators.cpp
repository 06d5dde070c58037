// Generators of the project's own scenes.  Each is a small construction of ours (no
// SPD code): a sphereflake on cube-corner directions, orientation markers, a glass ball
// over a checkerboard, a bare floor, a closed triangle mesh and boundary-aligned faces.
#include "scene/generators.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "scene/nff_writer.h"
#include "scene/random_scene.h"
#include "scene/scene_builder.h"

namespace transray::scene {

namespace {

using detail::Builder;
using detail::q;

constexpr double kPi = 3.14159265358979323846;

int res(const GenOptions& o, int fallback) { return o.resolution > 0 ? o.resolution : fallback; }

// Sphereflake on the eight cube-corner directions: every sphere carries 8 children of
// 0.4 its radius, touching it, except towards its own parent (7), so level L has
// 1 + 8 (7^L - 1) / 6 spheres (457 at level 3).  Neighbouring children are 70.5 degrees
// apart and cannot touch at this ratio.  The floor is tangent to the lowest sphere.
Scene flake(const GenOptions& o) {
  if (o.level < 0 || o.level > 6) throw std::invalid_argument("flake level must be 0..6");
  Builder b(res(o, 256));
  b.camera({4.2, -5.6, 3.0}, {0, 0, 0.1}, {0, 0, 1}, 45, 0.01);
  b.background({0.08, 0.2, 0.4});
  b.light({4, 3, 6});
  b.light({-5, -2, 5});
  b.light({1, -6, 3});
  const std::uint32_t floor_m = b.material({0.8, 0.75, 0.7}, 0.8, 0, 0, 0, 1);
  const std::uint32_t ball_m = b.material({0.95, 0.85, 0.6}, 0.5, 0.5, 40, 0, 1);
  std::vector<dvec3> dirs;
  for (int i = 0; i < 8; ++i)
    dirs.push_back(dvec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1) / std::sqrt(3.0));
  struct Item { dvec3 c; double r; int from; int level; };
  std::vector<Item> stack{{dvec3(0), 1.0, -1, o.level}};
  std::vector<Item> spheres;
  // Depth-first in a fixed order: the file order is part of determinism.
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    spheres.push_back(it);
    if (it.level == 0) continue;
    for (int i = 7; i >= 0; --i) {
      if (it.from >= 0 && i == (7 - it.from)) continue;  // 7 - i is the opposite corner
      const double r = it.r * 0.4;
      stack.push_back({it.c + dirs[i] * (it.r + r), r, i, it.level - 1});
    }
  }
  double zmin = 0;
  for (const Item& it : spheres) zmin = std::min(zmin, it.c.z - it.r);
  b.rect(2, q(zmin), -6, 6, -6, 6, +1, floor_m);
  for (const Item& it : spheres) b.sphere(it.c, it.r, ball_m);
  return b.take();
}

// Orientation markers seen down -z with +y up: image right is +x.  Red (large) right,
// green (large) top, blue (small) bottom-left, grey dot in the centre.
Scene handedness(const GenOptions& o) {
  Builder b(res(o, 128));
  b.camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 40, 0.01);
  b.background({0, 0, 0});
  b.light({3, 4, 10});
  b.sphere({2, 0, 0}, 0.8, b.material({1, 0, 0}, 0.9, 0, 0, 0, 1));
  b.sphere({0, 2, 0}, 0.8, b.material({0, 1, 0}, 0.9, 0, 0, 0, 1));
  b.sphere({-2, -2, 0}, 0.4, b.material({0, 0, 1}, 0.9, 0, 0, 0, 1));
  b.sphere({0, 0, 0}, 0.3, b.material({0.5, 0.5, 0.5}, 0.9, 0, 0, 0, 1));
  return b.take();
}

// A glass ball (T 0.9, ior 1.5) over an 8x8 checkerboard of unit squares: refraction,
// and total internal reflection for rays that reach the ball's rim from inside.
Scene glass(const GenOptions& o) {
  Builder b(res(o, 256));
  b.camera({0, -7, 3.5}, {0, 0, 0.8}, {0, 0, 1}, 45, 0.01);
  b.background({0.1, 0.1, 0.15});
  b.light({3, -4, 8});
  const std::uint32_t light_sq = b.material({0.9, 0.9, 0.9}, 0.9, 0, 0, 0, 1);
  const std::uint32_t dark_sq = b.material({0.8, 0.1, 0.1}, 0.9, 0, 0, 0, 1);
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i)
      b.rect(2, 0, i - 4, i - 3, j - 4, j - 3, +1, ((i + j) % 2) ? dark_sq : light_sq);
  b.sphere({0, 0, 1.2}, 1, b.material({1, 1, 1}, 0, 0.1, 200, 0.9, 1.5));
  return b.take();
}

// One 200x200 diffuse square under one light (about 35 degrees up), seen at grazing
// angles towards the horizon: nothing occludes the floor, so any dark floor pixel is
// self-intersection acne.
Scene floor_scene(const GenOptions& o) {
  Builder b(res(o, 256));
  b.camera({0, -10, 1.5}, {0, 10, 0}, {0, 0, 1}, 60, 0.01);
  b.background({0.3, 0.5, 0.8});
  b.light({20, 30, 25});
  b.rect(2, 0, -100, 100, -100, 100, +1, b.material({0.9, 0.9, 0.9}, 1, 0, 0, 0, 1));
  return b.take();
}

// One small sphere in an otherwise empty view: almost every eye ray misses the scene box,
// so a machine's frame is the display collecting the image (scripts/bench-machine item 5,
// the seed's "1000 x 1000 pixels ... in less than 15 seconds").
Scene empty_view(const GenOptions& o) {
  Builder b(res(o, 1000));
  b.camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 30, 1);
  b.background({0.2, 0.3, 0.4});
  b.light({3, 4, 10});
  b.sphere({0, 0, 0}, 0.01, b.material({1, 0.5, 0.2}, 1, 0, 0, 0, 1));
  return b.take();
}

// Closed unit sphere of 2208 triangles (24 rings x 48 segments, pole fans), each vertex
// computed once and shared, so neighbouring triangles share edges bit for bit; faces
// counter-clockwise seen from outside.
Scene tess_sphere(const GenOptions& o) {
  Builder b(res(o, 128));
  b.camera({0, -4, 1.5}, {0, 0, 0}, {0, 0, 1}, 40, 0.01);
  b.background({0.05, 0.05, 0.1});
  b.light({3, -3, 5});
  const std::uint32_t m = b.material({0.9, 0.6, 0.3}, 0.8, 0, 0, 0, 1);
  constexpr int kRings = 24, kSegments = 48;
  const dvec3 north = q(dvec3(0, 0, 1)), south = q(dvec3(0, 0, -1));
  std::vector<std::vector<dvec3>> ring(kRings + 1);
  for (int i = 1; i < kRings; ++i) {
    const double th = kPi * i / kRings;
    for (int j = 0; j < kSegments; ++j) {
      const double ph = 2 * kPi * j / kSegments;
      ring[i].push_back(q(dvec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))));
    }
  }
  for (int j = 0; j < kSegments; ++j) {
    const int k = (j + 1) % kSegments;
    b.polygon({north, ring[1][j], ring[1][k]}, m);
    for (int i = 1; i + 1 < kRings; ++i) {
      b.polygon({ring[i][j], ring[i + 1][j], ring[i + 1][k]}, m);
      b.polygon({ring[i][j], ring[i + 1][k], ring[i][k]}, m);
    }
    b.polygon({south, ring[kRings - 1][k], ring[kRings - 1][j]}, m);
  }
  return b.take();
}

// Faces on the planes a uniform subdivision of the scene box [-4,4]x[-4,4]x[0,4] puts
// its boundaries on (every integer x, y, z, so halves, quarters and eighths): a floor on
// the box face, cubes and a wall on x = 0 / y = 0 / y = 2, a triangle in the plane x = 0,
// a square in z = 2, spheres tangent to cell planes or centred on a cell corner, and a
// cylinder whose axis is a cell edge and whose top reaches the box top.
Scene boundary(const GenOptions& o) {
  Builder b(res(o, 256));
  b.camera({7, -9, 7}, {0, 0, 1}, {0, 0, 1}, 45, 0.01);
  b.background({0.1, 0.1, 0.1});
  b.light({5, -3, 10});
  b.light({-6, -5, 6});
  const std::uint32_t grey = b.material({0.8, 0.8, 0.8}, 0.8, 0.2, 20, 0, 1);
  const std::uint32_t red = b.material({0.9, 0.2, 0.2}, 0.7, 0.3, 30, 0, 1);
  const std::uint32_t green = b.material({0.2, 0.8, 0.3}, 0.7, 0.3, 30, 0, 1);
  const std::uint32_t blue = b.material({0.2, 0.3, 0.9}, 0.7, 0.3, 30, 0, 1);
  const std::uint32_t yellow = b.material({0.9, 0.8, 0.2}, 0.8, 0, 0, 0, 1);
  b.rect(2, 0, -4, 4, -4, 4, +1, grey);                        // floor on the box's z = 0 face
  b.box({0, 0, 0}, {1, 1, 1}, red);                            // unit cell at the centre corner
  b.box({-2, -2, 0}, {0, 0, 2}, green);                        // 2x2x2 cube on x = 0, y = 0
  b.rect(1, 2, 0, 2, -4, -1, -1, blue);                        // wall in y = 2: z 0..2, x -4..-1
  b.polygon({{0, 2, 0}, {0, 4, 0}, {0, 3, 2}}, yellow);        // triangle in the plane x = 0
  b.rect(2, 2, 1, 3, -1, 1, +1, blue);                         // square in z = 2
  b.sphere({2, -2, 1}, 1, red);                                // centred on a cell corner, tangent to z = 0, 2
  b.sphere({2.5, 2.5, 0.5}, 0.5, green);                       // inscribed in one unit cell
  b.cone({-3, -3, 0}, 0.5, {-3, -3, 4}, 0.5, yellow);          // axis on a cell edge, top on z = 4
  return b.take();
}

Scene random(const GenOptions& o) {
  RandomSceneOptions r;
  r.seed = o.seed;
  r.primitives = o.primitives;
  r.scale = o.scale;
  r.resolution = res(o, 16);
  return random_scene(r);
}

struct Kind {
  const char* name;
  const char* summary;
  Scene (*make)(const GenOptions&);
};
const Kind kKinds[] = {
    {"flake", "sphereflake (8 cube-corner children, ratio 0.4) on a floor, 3 lights, reflective", &flake},
    {"handedness", "orientation markers: red right, green top, small blue bottom-left", &handedness},
    {"glass", "glass ball (T 0.9, ior 1.5) over a checkerboard, 1 light: refraction and TIR", &glass},
    {"floor", "one large diffuse square under one light, grazing view: shadow acne", &floor_scene},
    {"tess-sphere", "closed sphere of 2208 triangles sharing edges exactly: leak tests", &tess_sphere},
    {"boundary", "faces, spheres and a cylinder on typical region / cell boundary planes", &boundary},
    {"empty-view", "one tiny sphere in an empty view: the display path's throughput", &empty_view},
    {"random", "random scene (--seed, --primitives, --scale): faces on boundary planes, eye inside, axis views", &random},
};

const Kind& find_kind(const std::string& name) {
  for (const Kind& k : kKinds)
    if (name == k.name) return k;
  std::string all;
  for (const Kind& k : kKinds) all += std::string(all.empty() ? "" : ", ") + k.name;
  throw std::invalid_argument("unknown scene kind '" + name + "' (expected one of " + all + ")");
}

}  // namespace

const std::vector<std::string>& generated_scene_kinds() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Kind& k : kKinds) v.push_back(k.name);
    return v;
  }();
  return names;
}

std::string generated_scene_summary(const std::string& kind) { return find_kind(kind).summary; }

Scene generate_scene(const std::string& kind, const GenOptions& options) {
  const Kind& k = find_kind(kind);
  if (options.resolution < 0 || options.resolution > 65536)
    throw std::invalid_argument("resolution must be 1..65536");
  Scene s = k.make(options);
  s.source = "gen-scene " + kind;
  return s;
}

std::string generated_scene_comment(const std::string& kind, const GenOptions& options) {
  const Kind& k = find_kind(kind);
  std::string cmd = "transray gen-scene " + kind;
  if (kind == "flake") cmd += " --level " + std::to_string(options.level);
  if (kind == "random") {
    char scale[32];
    std::snprintf(scale, sizeof scale, "%.9g", options.scale);
    cmd += " --seed " + std::to_string(options.seed) + " --primitives " + std::to_string(options.primitives) +
           " --scale " + scale;
  }
  if (options.resolution > 0) cmd += " --resolution " + std::to_string(options.resolution);
  return std::string(k.name) + ": " + k.summary + "\nGenerated by `" + cmd +
         "` (transray project, sw/scene/generators.cpp); do not edit by hand.";
}

std::string generated_scene_text(const std::string& kind, const GenOptions& options) {
  return nff_string(generate_scene(kind, options), generated_scene_comment(kind, options));
}

const std::vector<ShippedScene>& shipped_scenes() {
  static const std::vector<ShippedScene> list = {
      {"flake3.nff", "flake", {3, 0}},         {"flake1.nff", "flake", {1, 0}},
      {"handedness.nff", "handedness", {}},    {"glass.nff", "glass", {}},
      {"floor.nff", "floor", {}},              {"tess-sphere.nff", "tess-sphere", {}},
      {"boundary.nff", "boundary", {}},        {"empty_view.nff", "empty-view", {}},
  };
  return list;
}

}  // namespace transray::scene
