// Random scenes (random_scene.h).  The draws come from splitmix64 (splitmix64.h), never
// from <random>'s distributions, and every number is rounded to 9 digits (Builder): a
// seed gives the same file on every host.
#include "scene/random_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "scene/polygon_area.h"
#include "scene/scene_builder.h"
#include "scene/splitmix64.h"

namespace transray::scene {

namespace {

using detail::Builder;
using detail::q;

class Draw : public SplitMix64 {
 public:
  using SplitMix64::SplitMix64;
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  bool chance(double p) { return unit() < p; }
  template <class T, std::size_t N>
  T pick(const T (&v)[N]) { return v[below(static_cast<int>(N))]; }
};

// The lattice of quarter units in [-2, 2]: a uniform subdivision of a box with corners on
// it puts its planes on lattice points for 2, 4, 8 or 16 cells an axis, and the grids'
// cell planes often fall there too.  Three draws in five land on it.
double lattice(Draw& d) { return (d.below(17) - 8) * 0.25; }
double coordinate(Draw& d) { return d.chance(0.6) ? lattice(d) : q(d.uniform(-2, 2)); }
dvec3 point(Draw& d) { return {coordinate(d), coordinate(d), coordinate(d)}; }
dvec3 colour(Draw& d) { return q(dvec3(d.unit(), d.unit(), d.unit())); }

struct Drawn {
  Draw& d;
  Builder& b;
  double s;  // scale
  std::vector<std::uint32_t> materials;

  std::uint32_t material() { return materials[static_cast<std::size_t>(d.below(static_cast<int>(materials.size())))]; }

  void camera() {
    static const dvec3 axes[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
    dvec3 from, at{0, 0, 0};
    const int kind = d.below(10);
    if (kind < 3) {
      // The eye inside the scene box, often on a lattice point (a region corner).
      from = dvec3(lattice(d), lattice(d), lattice(d)) * 0.5;
      at = from + d.pick(axes) + dvec3(0.25 * d.below(3), 0, 0.25 * d.below(3));
    } else if (kind < 5) {
      // Along an axis: eye rays parallel to the boundary planes, the centre one on a
      // cell edge.
      from = d.pick(axes) * 6.0;
    } else {
      const dvec3 dir(d.uniform(-1, 1), d.uniform(-1, 1), d.uniform(0.1, 1));
      from = dir / std::sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z) * d.uniform(4, 8);
      at = dvec3(lattice(d), lattice(d), lattice(d)) * 0.25;
    }
    from = q(from);
    at = q(at);
    // An up that is not parallel to the view direction (the reader refuses one that is).
    const dvec3 v = at - from;
    dvec3 up = d.pick(axes);
    for (int i = 0; i < 3; ++i) {
      const dvec3 c(up.y * v.z - up.z * v.y, up.z * v.x - up.x * v.z, up.x * v.y - up.y * v.x);
      if (c.x * c.x + c.y * c.y + c.z * c.z > 0.01 * (v.x * v.x + v.y * v.y + v.z * v.z)) break;
      up = axes[i];
    }
    static const double angles[] = {30, 45, 60, 90, 120};
    static const double hithers[] = {0, 1e-3, 1e-2, 0.5};
    b.camera(from * s, at * s, up, d.pick(angles), q(d.pick(hithers) * s));
  }

  void lights() {
    static const int counts[] = {0, 1, 1, 2, 2, 3};
    const int n = d.pick(counts);
    for (int i = 0; i < n; ++i) {
      const dvec3 p = dvec3(d.uniform(-3, 3), d.uniform(-3, 3), d.uniform(-1, 4)) * s;
      if (d.chance(0.3))
        b.light(p, colour(d));
      else
        b.light(p);
    }
  }

  void make_materials() {
    const bool transparent = d.chance(0.35);
    const int n = 1 + d.below(4);
    static const double kds[] = {0, 0.3, 0.6, 0.9};
    static const double kss[] = {0, 0, 0.2, 0.5, 0.8};
    static const double shines[] = {0, 1, 5, 30, 100};
    static const double ts[] = {0.5, 0.9};
    static const double iors[] = {1, 1.33, 1.5, 2.4};
    for (int i = 0; i < n; ++i) {
      const double t = transparent && d.chance(0.6) ? d.pick(ts) : 0;
      materials.push_back(
          b.material(colour(d), d.pick(kds), d.pick(kss), d.pick(shines), t, d.pick(iors)));
    }
  }

  void sphere() {
    static const double radii[] = {0.25, 0.5, 1, 0.001};
    const double r = d.chance(0.6) ? d.pick(radii) : q(d.uniform(0.02, 1));
    b.sphere(point(d) * s, r * s, material());
  }

  void cone() {
    const dvec3 base = point(d);
    dvec3 apex;
    if (d.chance(0.5)) {
      // Axis along a lattice line (a cell edge when the base is a lattice point).
      apex = base;
      apex[d.below(3)] += (1 + d.below(8)) * 0.25 * (d.chance(0.5) ? 1 : -1);
    } else {
      do apex = point(d);
      while (apex == base);
    }
    static const double radii[] = {0, 0.25, 0.5, 0.1};
    double rb = d.pick(radii), ra = d.pick(radii);
    if (rb == 0 && ra == 0) ra = 0.25;
    if (d.chance(0.3)) ra = rb == 0 ? 0.25 : rb;  // a cylinder
    b.cone(base * s, rb * s, apex * s, ra * s, material());
  }

  // A polygon in an axis plane on the lattice: a rectangle, a concave L-shaped hexagon
  // or a triangle, facing either way.
  void axis_polygon() {
    const int a = d.below(3), ua = (a + 1) % 3, va = (a + 2) % 3;
    const double at = lattice(d);
    auto pt = [&](double u, double v) {
      dvec3 p;
      p[a] = at;
      p[ua] = u;
      p[va] = v;
      return p * s;
    };
    auto ordered = [&](int n) {
      std::vector<double> c;
      while (static_cast<int>(c.size()) < n) {
        const double x = lattice(d);
        if (std::find(c.begin(), c.end(), x) == c.end()) c.push_back(x);
      }
      std::sort(c.begin(), c.end());
      return c;
    };
    std::vector<dvec3> v;
    const int shape = d.below(3);
    if (shape == 0) {
      const auto u = ordered(2), w = ordered(2);
      v = {pt(u[0], w[0]), pt(u[1], w[0]), pt(u[1], w[1]), pt(u[0], w[1])};
    } else if (shape == 1) {
      const auto u = ordered(3), w = ordered(3);
      v = {pt(u[0], w[0]), pt(u[2], w[0]), pt(u[2], w[1]), pt(u[1], w[1]), pt(u[1], w[2]), pt(u[0], w[2])};
    } else {
      const auto u = ordered(2), w = ordered(2);
      v = {pt(u[0], w[0]), pt(u[1], w[0]), pt(lattice(d), w[1])};
    }
    if (d.chance(0.5)) std::reverse(v.begin(), v.end());
    b.polygon(std::move(v), material());
  }

  // A triangle anywhere; one in seven has its middle vertex on the line of the other two
  // (zero area: legal NFF, counted and dropped by the renderer).
  void triangle() {
    const dvec3 p0 = point(d), p2 = point(d);
    const dvec3 p1 = d.chance(1.0 / 7) ? (p0 + p2) * 0.5 : point(d);
    b.polygon({p0 * s, p1 * s, p2 * s}, material());
  }

  void patch() {
    std::vector<dvec3> v{point(d) * s, point(d) * s, point(d) * s}, n;
    for (int i = 0; i < 3; ++i) {
      dvec3 nv(d.uniform(-1, 1), d.uniform(-1, 1), d.uniform(-1, 1));
      if (q(nv) == dvec3(0)) nv = {0, 0, 1};
      n.push_back(nv);
    }
    b.patch(std::move(v), std::move(n), material());
  }

  // A floor far larger than the rest (the renderer keeps such primitives out of its grid).
  void big_floor() {
    const double z = lattice(d) * s, e = 50 * s;
    b.polygon({{-e, -e, z}, {e, -e, z}, {e, e, z}, {-e, e, z}}, material());
  }
};

}  // namespace

Scene random_scene(const RandomSceneOptions& o) {
  if (o.primitives < 1 || o.primitives > 100000)
    throw std::invalid_argument("random scene: primitives must be 1..100000, got " + std::to_string(o.primitives));
  if (!(o.scale >= 1e-6 && o.scale <= 1e6))
    throw std::invalid_argument("random scene: scale must be 1e-6..1e6");
  if (o.resolution < 1 || o.resolution > 65536)
    throw std::invalid_argument("random scene: resolution must be 1..65536");
  Draw d(o.seed);
  Builder b(o.resolution);
  Drawn g{d, b, o.scale, {}};
  g.camera();
  b.background(colour(d));
  g.lights();
  g.make_materials();
  if (d.chance(0.2)) g.big_floor();
  for (int i = static_cast<int>(b.scene().primitive_count()); i < o.primitives; ++i) {
    const double k = d.unit();
    if (k < 0.3)
      g.sphere();
    else if (k < 0.45)
      g.cone();
    else if (k < 0.75)
      g.axis_polygon();
    else if (k < 0.87)
      g.triangle();
    else
      g.patch();
  }
  Scene sc = b.take();
  for (const Polygon& p : sc.polygons) sc.degenerate_polygons += polygon_is_degenerate(p.vertices);
  return sc;
}

}  // namespace transray::scene
