#define BOOST_TEST_MODULE rt_kernel_costs
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <sstream>

#include "rt/bounds.h"
#include "rt/counted.h"
#include "rt/intersect.h"
#include "rt/kernel_costs.h"
#include "rt/spawn.h"
#include "test_util.h"

// The hand-counted static costs of rt/kernel_costs.h against the operations the kernels
// really perform: each kernel runs on Counted<float> and Counted<double> along the path
// its table entry describes, and the FP classes must match exactly.  (Branches, loads
// and integer work cannot be observed through the real type; they are hand counts.)

using namespace transray::rt;

namespace {

using counted_reals = std::tuple<Counted<float>, Counted<double>>;

constexpr Op fp_ops[] = {Op::fp_add, Op::fp_mul, Op::fp_div, Op::fp_sqrt, Op::fp_cmp};

std::string show(const OpCounts& c) {
  std::ostringstream s;
  for (const Op op : fp_ops) s << op_name(op) << "=" << c[op] << " ";
  return s.str();
}

// Runs f, returns the FP ops it performed.
template <class F>
OpCounts measure(F&& f) {
  OpCounter::reset();
  f();
  return OpCounter::counts();
}

void check(const char* what, const OpCounts& measured, const OpCounts& table) {
  bool same = true;
  for (const Op op : fp_ops) same = same && measured[op] == table[op];
  BOOST_TEST(same, what << ": measured " << show(measured) << " table " << show(table));
}

template <class R>
Vec3<R> v3(double x, double y, double z) { return Vec3<R>(R(x), R(y), R(z)); }

}  // namespace

BOOST_AUTO_TEST_CASE_TEMPLATE(sphere_costs, R, counted_reals) {
  const Sphere<R> s{v3<R>(0.5, 0.25, -6), R(1)};
  const Ray<R> hit_ray{v3<R>(0, 0, 0), v3<R>(0.1, 0.05, -1)};
  const Ray<R> miss_ray{v3<R>(0, 0, 0), v3<R>(1, 0.2, -1)};
  const Ray<R> inside{v3<R>(0.5, 0.25, -6.2), v3<R>(0.3, 0.2, 1)};
  const R big(1e30);
  PreparedRay<R> ph, pm, pi;
  check("prepare_ray", measure([&] { pi = prepare_ray(inside); }), cost::prepare_ray);
  ph = prepare_ray(hit_ray);
  pm = prepare_ray(miss_ray);
  R t(0);
  bool r = false;
  check("sphere_miss", measure([&] { r = intersect(s, pm, big, t); }), cost::sphere_miss);
  BOOST_TEST(!r);
  check("sphere_hit", measure([&] { r = intersect(s, ph, big, t); }), cost::sphere_hit);
  BOOST_TEST(r);
  check("sphere_exit", measure([&] { r = intersect(s, pi, big, t); }), cost::sphere_exit);
  BOOST_TEST(r);
  check("sphere_hit via Ray", measure([&] { r = intersect(s, hit_ray, big, t); }),
        cost::sphere_hit + cost::sphere_ray_setup);
  Vec3<R> p, n;
  check("sphere_hit_point", measure([&] { p = sphere_hit_point(s, hit_ray, t); }), cost::sphere_hit_point);
  check("sphere_normal", measure([&] { n = sphere_normal(s, p); }), cost::sphere_normal);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(triangle_costs, R, counted_reals) {
  const Triangle<R> tri{v3<R>(-1, -1, -3), v3<R>(1, -1, -3), v3<R>(0, 1, -3)};
  const PreparedRay<R> hit = prepare_ray(Ray<R>{v3<R>(0.1, 0.2, 0), v3<R>(0.05, 0.03, -1)});
  const PreparedRay<R> miss = prepare_ray(Ray<R>{v3<R>(0.1, 0.2, 0), v3<R>(0.9, 0.03, -1)});
  TriangleHit<R> h{};
  bool r = false;
  const R big(1e30);
  check("triangle_miss", measure([&] { r = intersect(tri, miss, big, h); }), cost::triangle_miss);
  BOOST_TEST(!r);
  check("triangle_hit", measure([&] { r = intersect(tri, hit, big, h); }), cost::triangle_hit);
  BOOST_TEST(r);
  Vec3<R> p, n;
  check("triangle_hit_point", measure([&] { p = triangle_hit_point(tri, h); }), cost::triangle_hit_point);
  check("triangle_normal", measure([&] { n = triangle_normal(tri); }), cost::triangle_normal);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(cone_costs, R, counted_reals) {
  const Cone<R> c{v3<R>(0, -1, -5), v3<R>(0, 1, 0), R(2), R(1), R(0.5)};
  const Ray<R> hit{v3<R>(0.1, 0, 0), v3<R>(0, 0.02, -1)};   // in through the side, out the other
  const PreparedRay<R> phit = prepare_ray(hit);
  const PreparedRay<R> far = prepare_ray(Ray<R>{v3<R>(3, 0, 0), v3<R>(0, 0.02, -1)});
  const PreparedRay<R> near = prepare_ray(Ray<R>{v3<R>(1.1, 0, 0), v3<R>(0, 0.02, -1)});
  bool r = false;
  R t(0);
  const R big(1e30);
  check("cone_cull", measure([&] { r = intersect(c, far, big, t); }), cost::cone_cull);
  BOOST_TEST(!r);
  check("cone_miss", measure([&] { r = intersect(c, near, big, t); }), cost::cone_miss);
  BOOST_TEST(!r);
  check("cone_hit", measure([&] { r = intersect(c, phit, big, t); }), cost::cone_hit);
  BOOST_TEST(r);
  check("cone_hit via Ray", measure([&] { r = intersect(c, hit, big, t); }),
        cost::cone_hit + cost::cone_ray_setup);
  BOOST_TEST(r);
  const Vec3<R> p = hit.origin + t * hit.direction;
  Vec3<R> n;
  check("cone_normal", measure([&] { n = cone_normal(c, p); }), cost::cone_normal);
}

BOOST_AUTO_TEST_CASE_TEMPLATE(box_costs, R, counted_reals) {
  const Bounds3<R> b{v3<R>(-1, -1, -6), v3<R>(1, 1, -4)};
  const Ray<R> ray{v3<R>(0.1, 0.2, 0), v3<R>(0.01, 0.02, -1)};
  R tn(0), tf(0);
  bool r = false;
  check("box_hit", measure([&] { r = intersect_bounds(b, ray, R(1e30), tn, tf); }), cost::box_hit);
  BOOST_TEST(r);
}

// The table is usable as data: per-class totals of a made-up ray budget.
BOOST_AUTO_TEST_CASE(table_arithmetic) {
  const OpCounts ray = cost::prepare_ray + cost::triangle_miss * 10 + cost::triangle_hit;
  BOOST_TEST(ray[Op::fp_mul] == cost::prepare_ray[Op::fp_mul] + 10 * cost::triangle_miss[Op::fp_mul] +
                                    cost::triangle_hit[Op::fp_mul]);
  BOOST_TEST(cost::offset_origin[Op::fp_sqrt] == 1u);
}

// The spawn normal, normalised once per hit (render/kernel.h shade); its FP ops plus
// offset_origin_unit's are offset_origin's.
BOOST_AUTO_TEST_CASE_TEMPLATE(offset_unit_costs, R, counted_reals) {
  const Vec3<R> n = v3<R>(0.3, -0.4, 1.2);
  Vec3<R> u;
  check("offset_unit", measure([&] { u = offset_unit(n); }), cost::offset_unit);
  for (const Op op : fp_ops)
    BOOST_TEST(cost::offset_unit[op] + cost::offset_origin_unit[op] == cost::offset_origin[op]);
  BOOST_TEST(static_cast<double>(u.z.v) > 0.0);
}
