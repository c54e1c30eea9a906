#pragma once
// Shared by the IK tests: random chains with mixed joint kinds, random poses
// within the limits, and an independent forward kinematics (Eigen::Affine3d
// products of AngleAxis rotations) to check against.
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "curved_chain.h"
#include "marionette/ik/chain.h"
#include "marionette/ik/solve_result.h"

namespace marionette::ik_testing {

using Chain = ik::Chain<double>;
using Vector = ik::Vector<double>;
constexpr double pi = 3.14159265358979323846;

inline double uniform(std::mt19937& gen, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(gen);
}

inline Eigen::Matrix3d random_rotation(std::mt19937& gen, double max_angle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(uniform(gen, -1, 1), uniform(gen, -1, 1), uniform(gen, -1, 1));
  return Eigen::AngleAxisd(uniform(gen, -max_angle, max_angle), axis.normalized()).toRotationMatrix();
}

// What a random chain's joints may be.
enum class Joints {
  free,     // every joint a free ball joint
  limited,  // ball joints limited on every axis to ranges about 0 (x, z: +-[0.8, 2], y: +-[0.3, 1])
  mixed,    // free ball joints, hinges about X (Y, Z locked) limited mostly to one side like
            // knees, and limited ball joints with Y locked
};

inline const char* joint_kind(Joints j) {
  return j == Joints::free ? " free" : j == Joints::limited ? " limited" : " mixed";
}

// A chain of n bones, lengths in [0.5, 1.5], rest rotations within rest_angle of the
// identity, rest offsets up to `offset` long, root placed at random.
inline Chain random_chain(std::mt19937& gen, int n, Joints joints, double rest_angle = 0.3, double offset = 0.0) {
  Chain c;
  c.rest_rotation.resize(n);
  c.rest_offset.resize(n);
  c.length.resize(n);
  c.locked = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(3 * n, false);
  c.limited = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(3 * n, false);
  c.min = Vector::Constant(3 * n, -pi);
  c.max = Vector::Constant(3 * n, pi);
  c.stiffness = Vector::Zero(3 * n);
  for (int i = 0; i < n; ++i) {
    c.rest_rotation[i] = random_rotation(gen, rest_angle);
    c.rest_offset[i] = i == 0 ? Eigen::Vector3d(uniform(gen, -1, 1), uniform(gen, -1, 1), uniform(gen, -1, 1))
                              : Eigen::Vector3d(uniform(gen, -offset, offset), uniform(gen, -offset, offset),
                                                uniform(gen, -offset, offset));
    c.length(i) = uniform(gen, 0.5, 1.5);
    if (joints == Joints::free) continue;
    if (joints == Joints::limited) {
      for (int a = 0; a < 3; ++a) {
        const double lo = a == 1 ? 0.3 : 0.8, hi = a == 1 ? 1.0 : 2.0;
        c.limited(3 * i + a) = true;
        c.min(3 * i + a) = -uniform(gen, lo, hi);
        c.max(3 * i + a) = uniform(gen, lo, hi);
      }
      continue;
    }
    const double kind = uniform(gen, 0, 1);
    if (kind < 0.4) continue;  // free
    const int k = 3 * i;
    if (kind < 0.7) {  // a hinge about X, like a knee
      c.locked(k + 1) = c.locked(k + 2) = true;
      c.limited(k) = true;
      c.min(k) = -uniform(gen, 1.5, 2.8);
      c.max(k) = uniform(gen, 0.1, 0.5);
    } else {  // a limited swing without twist
      c.locked(k + 1) = true;
      for (int a : {0, 2}) {
        c.limited(k + a) = true;
        c.min(k + a) = -uniform(gen, 0.5, 1.5);
        c.max(k + a) = uniform(gen, 0.5, 1.5);
      }
    }
  }
  return c;
}

// The same chain in float32.
inline ik::Chain<float> float_chain(const Chain& c) {
  ik::Chain<float> f;
  for (Eigen::Index i = 0; i < c.bones(); ++i) {
    f.rest_rotation.push_back(c.rest_rotation[i].cast<float>());
    f.rest_offset.push_back(c.rest_offset[i].cast<float>());
  }
  f.length = c.length.cast<float>();
  f.locked = c.locked;
  f.limited = c.limited;
  f.min = c.min.cast<float>();
  f.max = c.max.cast<float>();
  f.stiffness = c.stiffness.cast<float>();
  return f;
}

// Random angles: within the limits where limited, in [-spread, spread] elsewhere, 0 where locked.
inline Vector random_angles(std::mt19937& gen, const Chain& c, double spread = 1.5) {
  Vector a(c.dofs());
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    if (c.locked(k)) a(k) = 0;
    else if (c.limited(k)) a(k) = uniform(gen, c.min(k), c.max(k));
    else a(k) = uniform(gen, -spread, spread);
  }
  return a;
}

// The posed frames as products of Affine3d: rest * Rx(x) * Rz(z) * Ry(y), then (0, l, 0).
// Returns the joints (N+1 by 3) and, in last_frame, the last bone's posed head frame.
inline Rows3<double> reference_joints(const Chain& c, const Vector& angles,
                                           Eigen::Affine3d* last_frame = nullptr) {
  Rows3<double> P(c.bones() + 1, 3);
  Eigen::Affine3d M = Eigen::Affine3d::Identity();
  for (Eigen::Index i = 0; i < c.bones(); ++i) {
    Eigen::Affine3d rest = Eigen::Affine3d::Identity();
    rest.linear() = c.rest_rotation[i];
    rest.translation() = c.rest_offset[i];
    M = M * rest * Eigen::AngleAxisd(angles(3 * i), Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(angles(3 * i + 2), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(angles(3 * i + 1), Eigen::Vector3d::UnitY());
    P.row(i) = M.translation().transpose();
    if (last_frame) *last_frame = M;
    M = M * Eigen::Translation3d(0, c.length(i), 0);
  }
  P.row(c.bones()) = M.translation().transpose();
  return P;
}

inline Eigen::Vector3d reference_end(const Chain& c, const Vector& angles) {
  return reference_joints(c, angles).bottomRows<1>().transpose();
}

// True when every DOF is within its limits (locked ones where they started).
inline bool within_limits(const Chain& c, const Vector& angles, const Vector& start, double slack = 1e-12) {
  for (Eigen::Index k = 0; k < angles.size(); ++k) {
    if (c.locked(k) && angles(k) != start(k)) return false;
    if (!c.locked(k) && c.limited(k) && (angles(k) < c.min(k) - slack || angles(k) > c.max(k) + slack)) return false;
  }
  return true;
}


struct SweepStats {
  int cases = 0, converged = 0, max_iterations = 0;
  double mean_iterations = 0, worst_error = 0;  // worst_error relative to the reach
  bool limits_ok = true;
  double rate() const { return cases ? double(converged) / cases : 0.0; }
};

// Solve `cases` random reachable targets (forward kinematics of random angles
// within the limits) from the rest pose (bent_start false) or from random bent
// poses; solve(target, start, tolerance) returns a SolveResult. Checks that every
// result stays within the limits and reports the iteration statistics.
template <typename Solve>
SweepStats sweep(std::mt19937& gen, const Chain& c, int cases, bool bent_start, const std::string& label,
                 Solve&& solve) {
  const double L = ik::reach(c), tolerance = 1e-4 * L;
  SweepStats s;
  long total = 0;
  for (int n = 0; n < cases; ++n) {
    const Eigen::Vector3d target = reference_end(c, random_angles(gen, c));
    const Vector start = bent_start ? random_angles(gen, c) : Vector::Zero(c.dofs());
    const ik::SolveResult<double> r = solve(target, start, tolerance);
    ++s.cases;
    const double error = (reference_end(c, r.angles) - target).norm();  // not the solver's own claim
    if (r.converged && error <= tolerance * 1.0000001) ++s.converged;
    s.worst_error = std::max(s.worst_error, error / L);
    s.max_iterations = std::max(s.max_iterations, r.iterations);
    total += r.iterations;
    s.limits_ok = s.limits_ok && within_limits(c, r.angles, start);
  }
  s.mean_iterations = double(total) / std::max(1, s.cases);
  std::printf("[ stats    ] %-34s %4d bones, %s start: %5.1f%% converged, iterations mean %.1f max %d, "
              "worst error %.2g x reach\n",
              label.c_str(), int(c.bones()), bent_start ? "bent    " : "straight", 100 * s.rate(),
              s.mean_iterations, s.max_iterations, s.worst_error);
  ::testing::Test::RecordProperty(label + "_" + std::to_string(c.bones()) + (bent_start ? "_bent" : "_straight"),
                                  std::to_string(s.rate()));
  return s;
}

}  // namespace marionette::ik_testing
