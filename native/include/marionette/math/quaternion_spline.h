#pragma once
// A C1 cubic spline through key rotations: a Bezier quaternion curve per
// segment, in the cumulative form of Kim, Kim & Shin ("A general construction
// scheme for unit quaternion curves with simple high order derivatives",
// SIGGRAPH 1995). For a segment from key q_i at t_i to q_{i+1} at t_{i+1},
// h = t_{i+1} - t_i and s = (t - t_i) / h,
//
//   q(s) = q_i exp(w1 B1(s)) exp(w2 B2(s)) exp(w3 B3(s)),
//   B1 = 1 - (1-s)^3,  B2 = 3 s^2 - 2 s^3,  B3 = s^3  (cumulative cubic Bernstein),
//
// where w_j = log(p_{j-1}^-1 p_j) for the Bezier control quaternions
// p0 = q_i, p1, p2, p3 = q_{i+1} (Shoemake's four per segment). Like the
// spherical de Casteljau curve, it interpolates q_i and q_{i+1} with end
// derivatives 3 q_i w1 / h and 3 q_{i+1} w3 / h; unlike it, its derivative has a
// closed form, so angular velocity is exact rather than differenced.
//
// Control points: each key gets a body-frame tangent v_i (half-angle per unit
// time), the Catmull-Rom choice on the sphere for non-uniform times:
//   v_i = (log(q_{i-1}^-1 q_i) + log(q_i^-1 q_{i+1})) / (t_{i+1} - t_{i-1}),
//   v_0 and v_last = the one adjacent segment's log over its duration,
// and p1 = q_i exp(h v_i / 3), p2 = q_{i+1} exp(-h v_{i+1} / 3). The same v_i on
// both sides of key i, scaled by each side's own h, makes dq/dt continuous at the
// keys: C1 in time, for any key spacing. With uniform times v_i is Shoemake's
// squad tangent; with two keys, or keys on one great circle at angles
// proportional to time, the curve is exactly slerp (constant angular velocity).
//
// Keys are first made sign-continuous (q_{i+1} negated when q_i . q_{i+1} < 0),
// so each segment takes the shorter way between its keys; keys() returns them.
// Outside [t_0, t_last] the spline holds its end keys (zero angular velocity).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace marionette {

template <typename T>
class QuaternionSpline {
 public:
  using Quaternions = Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>;  // rows (w, x, y, z)
  using Vectors = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using Times = Eigen::Matrix<T, Eigen::Dynamic, 1>;

  //   keys   #K by 4 unit quaternions (w, x, y, z), K >= 2 (see unit_quaternion_tolerance)
  //   times  #K strictly increasing key times, or empty for 0, 1, ..., K-1
  QuaternionSpline(const Eigen::Ref<const Quaternions>& keys, const Eigen::Ref<const Times>& times);

  // Rotation at each time.
  //   t  #N times
  //   Q  #N by 4 unit quaternions (sized by the caller)
  void evaluate(const Eigen::Ref<const Times>& t, Eigen::Ref<Quaternions> Q) const;

  // World-frame angular velocity omega = 2 q'(t) q(t)^-1, radians per unit time
  // (dR/dt = [omega]x R). At a key the two one-sided values agree (C1).
  //   t  #N times
  //   W  #N by 3 angular velocities (sized by the caller)
  void angular_velocity(const Eigen::Ref<const Times>& t, Eigen::Ref<Vectors> W) const;

  const Quaternions& keys() const { return keys_; }  // sign-continuous, normalised
  const Times& times() const { return times_; }

 private:
  struct Segment {
    Eigen::Quaternion<T> start;       // q_i
    Eigen::Matrix<T, 3, 1> omega[3];  // w1, w2, w3: logs between successive control points
  };
  // The segment holding t and the local parameter s in [0, 1] (t clamped to the keys).
  Eigen::Index locate(T t, T& s) const;
  // The rotation at s in `seg`; with `rate`, also sum_j B_j'(s) P_j w_j P_j^-1 = h q' q^-1 / 2.
  static Eigen::Quaternion<T> point(const Segment& seg, T s, Eigen::Matrix<T, 3, 1>* rate);

  Quaternions keys_;
  Times times_;
  std::vector<Segment> segments_;
};

}  // namespace marionette
