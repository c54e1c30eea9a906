#include "marionette/ik/jacobian_ik.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;
using Method = ik::JacobianMethod;

namespace {

const char* name(Method m) {
  switch (m) {
    case Method::left_pinv: return "left_pinv";
    case Method::right_pinv: return "right_pinv";
    case Method::dls: return "dls";
    case Method::sdls: return "sdls";
  }
  return "?";
}

SweepStats run_sweep(Method method, int bones, Joints joints, int cases, bool bent, int seed, int iterations) {
  std::mt19937 gen(seed);
  const Chain c = random_chain(gen, bones, joints);
  ik::JacobianOptions<double> o;
  o.method = method;
  o.max_iterations = iterations;
  return sweep(gen, c, cases, bent, std::string("jacobian ") + name(method) + (joints == Joints::free ? " free" : " mixed"),
               [&](const Eigen::Vector3d& target, const Vector& start, double tolerance) {
                 o.tolerance = tolerance;
                 return ik::jacobian_ik<double>(c, target, start, o);
               });
}

}  // namespace

constexpr Method methods[] = {Method::dls, Method::right_pinv, Method::left_pinv, Method::sdls};

// 1000 reachable targets per chain and start; the tolerance is 1e-4 of the reach.
TEST(ik_jacobian_ik, converges_on_random_reachable_targets) {
  for (Method m : methods)
    for (int bones : {3, 10})
      for (Joints joints : {Joints::free, Joints::limited})
        for (bool bent : {false, true}) {
          if (bones == 3 && joints == Joints::limited) continue;  // see below
          const SweepStats s = run_sweep(m, bones, joints, 1000, bent, 10 * bones + bent, 300);
          EXPECT_GE(s.rate(), 0.99) << name(m) << " " << bones << " bones";
          EXPECT_TRUE(s.limits_ok);
        }
}

// Local minima against limits (see ik_ccd.short_or_hinged_limited_chains).
TEST(ik_jacobian_ik, short_or_hinged_limited_chains) {
  for (Method m : methods)
    for (auto [bones, joints] : {std::pair{3, Joints::limited}, {3, Joints::mixed}, {10, Joints::mixed}})
      for (bool bent : {false, true}) {
        const SweepStats s = run_sweep(m, bones, joints, 1000, bent, 10 * bones + bent, 300);
        EXPECT_GE(s.rate(), 0.9) << name(m) << " " << bones << " bones";
        EXPECT_TRUE(s.limits_ok);
      }
}

TEST(ik_jacobian_ik, converges_on_long_chains) {
  // 50 joints, 200 targets per start and chain kind.
  for (Method m : methods)
    for (Joints joints : {Joints::free, Joints::limited, Joints::mixed})
      for (bool bent : {false, true}) {
        const SweepStats s = run_sweep(m, 50, joints, 200, bent, 500 + bent, 300);
        EXPECT_GE(s.rate(), 0.99) << name(m);
        EXPECT_TRUE(s.limits_ok);
      }
}
