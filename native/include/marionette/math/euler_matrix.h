#pragma once
// Euler angles <-> rotation matrix in the six orders, with mathutils'
// conventions: Euler((x, y, z), order).to_matrix() and Matrix.to_euler(order).
//
// Angles are always (about X, about Y, about Z) in radians; for the order's axes
// (i, j, k) = (first, middle, last) the matrix is R = R_k(e_k) R_j(e_j) R_i(e_i).
//
// The inverse has two solutions for every rotation:
//   first:  middle angle e_j in [-pi/2, pi/2],
//   second: (e_i + pi, pi - e_j, e_k + pi), the same matrix,
// each angle wrapped to (-pi, pi]. At gimbal lock (|cos e_j| below
// gimbal_tolerance) only e_i -+ e_k is determined: the last angle e_k is set to 0
// (as mathutils does; the compatible variant keeps the previous e_k instead) and
// e_i takes the whole rotation. Elsewhere e_i is computed from e_k rather than on
// its own (Shoemake; M. Day, "Converting a rotation matrix to Euler angles and
// back"), so R is reproduced to rounding even within 1e-7 of the lock, where e_i
// and e_k separately are ill-conditioned.
//
// The batch kernels run the same formulas with vectorised sin/cos and atan2
// (rotation_trig.h): they agree with the single-item functions to a few ulp.
#include <Eigen/Core>

#include <cmath>

#include "marionette/math/euler_order.h"
#include "marionette/math/rotation_types.h"

namespace marionette {

// The matrix R_k R_j R_i from the cosines c and sines s of the angles about
// X, Y, Z (the single and the batch kernels share it).
template <typename T>
Mat3<T> euler_matrix_from_sincos(const Vec3<T>& c, const Vec3<T>& s, EulerOrder order) {
  const EulerAxes a = euler_axes(order);
  // An odd order is the even formula with every angle negated: its axes (i, j, k)
  // form a left-handed triple, in which each rotation turns the other way.
  const T sign = a.odd ? T(-1) : T(1);
  const T ci = c(a.i), si = sign * s(a.i);
  const T cj = c(a.j), sj = sign * s(a.j);
  const T ck = c(a.k), sk = sign * s(a.k);
  Mat3<T> R;
  R(a.i, a.i) = cj * ck;
  R(a.i, a.j) = sj * si * ck - ci * sk;
  R(a.i, a.k) = sj * ci * ck + si * sk;
  R(a.j, a.i) = cj * sk;
  R(a.j, a.j) = sj * si * sk + ci * ck;
  R(a.j, a.k) = sj * ci * sk - si * ck;
  R(a.k, a.i) = -sj;
  R(a.k, a.j) = cj * si;
  R(a.k, a.k) = cj * ci;
  return R;
}

// The rotation matrix of one set of Euler angles.
//   angles  3 angles about X, Y, Z (radians)
template <typename D>
Mat3<typename D::Scalar> euler_to_matrix(const Eigen::MatrixBase<D>& angles, EulerOrder order) {
  using T = typename D::Scalar;
  Vec3<T> c, s;
  for (int m = 0; m < 3; ++m) {
    c(m) = std::cos(angles(m));
    s(m) = std::sin(angles(m));
  }
  return euler_matrix_from_sincos(c, s, order);
}

// The first Euler solution of R as three atan2 problems: row r holds (y, x) with
// atan2(y, x) the angle about the order's first, middle and last axis (for an
// odd order, negated). Split out so that the batch kernel can run the atan2s
// vectorised; euler_from_atan2 turns the results into angles.
//   R          3 by 3 rotation matrix (not checked here)
//   lock_last  the last angle e_k to use at gimbal lock
template <typename D>
Eigen::Matrix<typename D::Scalar, 3, 2> euler_atan2_arguments(const Eigen::MatrixBase<D>& R, EulerOrder order,
                                                              typename D::Scalar lock_last = 0) {
  using T = typename D::Scalar;
  const EulerAxes a = euler_axes(order);
  // |cos e_j| from the column of the first axis, whose k-row entry is -+sin e_j.
  const T cj = std::sqrt(R(a.i, a.i) * R(a.i, a.i) + R(a.j, a.i) * R(a.j, a.i));
  // (sin e_k, cos e_k), up to the positive factor cj away from the lock.
  T yk = R(a.j, a.i), xk = R(a.i, a.i);
  if (!(cj > gimbal_tolerance<T>())) {
    const T tk = (a.odd ? T(-1) : T(1)) * T(std::remainder(lock_last, 2 * pi_v<T>));
    yk = std::sin(tk);
    xk = std::cos(tk);
  }
  Eigen::Matrix<T, 3, 2> args;
  // Undo R_k(e_k): row j of R_k(-e_k) R = R_j R_i holds (0, cos e_i, -sin e_i) in (i, j, k).
  args << yk * R(a.i, a.k) - xk * R(a.j, a.k), xk * R(a.j, a.j) - yk * R(a.i, a.j),
          -R(a.k, a.i), cj,
          yk, xk;
  return args;
}

// The Euler angles (about X, Y, Z) from the atan2s of euler_atan2_arguments.
template <typename T>
Vec3<T> euler_from_atan2(T first, T middle, T last, EulerOrder order) {
  const EulerAxes a = euler_axes(order);
  const T s = a.odd ? T(-1) : T(1);
  Vec3<T> e;
  e(a.i) = wrap_angle(s * first);
  e(a.j) = s * middle;
  e(a.k) = wrap_angle(s * last);
  return e;
}

// The first Euler solution of rotation R (middle angle in [-pi/2, pi/2]).
//   R          3 by 3 rotation matrix (not checked here)
//   lock_last  the last angle e_k to use at gimbal lock
template <typename D>
Vec3<typename D::Scalar> matrix_to_euler(const Eigen::MatrixBase<D>& R, EulerOrder order,
                                         typename D::Scalar lock_last = 0) {
  const auto args = euler_atan2_arguments(R, order, lock_last);
  return euler_from_atan2(std::atan2(args(0, 0), args(0, 1)), std::atan2(args(1, 0), args(1, 1)),
                          std::atan2(args(2, 0), args(2, 1)), order);
}

// The other solution of the same matrix: (e_i + pi, pi - e_j, e_k + pi), wrapped.
//   angles  3 angles about X, Y, Z, each in (-pi, pi]
template <typename D>
Vec3<typename D::Scalar> other_euler_solution(const Eigen::MatrixBase<D>& angles, EulerOrder order) {
  using T = typename D::Scalar;
  const EulerAxes a = euler_axes(order);
  Vec3<T> e;
  e(a.i) = wrap_angle(angles(a.i) + pi_v<T>);
  e(a.j) = wrap_angle(pi_v<T> - angles(a.j));
  e(a.k) = wrap_angle(angles(a.k) + pi_v<T>);
  return e;
}

// The Euler angles of R closest to `previous`, for continuity of animation
// (mathutils' Matrix.to_euler(order, compat)): of the two solutions, each angle
// shifted by a multiple of 2 pi to within pi of previous, the one with the
// smaller sum of |e - previous|; at gimbal lock the last angle stays previous's.
// With previous = 0 this is the solution Matrix.to_euler(order) returns.
//   R         3 by 3 rotation matrix (not checked here)
//   previous  3 angles about X, Y, Z (any range)
template <typename D, typename E>
Vec3<typename D::Scalar> matrix_to_euler_compatible(const Eigen::MatrixBase<D>& R, EulerOrder order,
                                                    const Eigen::MatrixBase<E>& previous) {
  using T = typename D::Scalar;
  const Vec3<T> p = previous.template cast<T>();
  Vec3<T> first = matrix_to_euler(R, order, p(euler_axes(order).k));
  Vec3<T> second = other_euler_solution(first, order);
  const auto approach = [&p](Vec3<T>& e) {
    T distance = 0;
    for (int m = 0; m < 3; ++m) {
      e(m) += 2 * pi_v<T> * std::round((p(m) - e(m)) / (2 * pi_v<T>));
      distance += std::abs(e(m) - p(m));
    }
    return distance;
  };
  const T d_first = approach(first);
  const T d_second = approach(second);
  return d_second < d_first ? second : first;
}

// ---- batches (validated: every input must be finite, every R a rotation) ------

// R.row(n) = euler_to_matrix(angles.row(n)) as a row-major 3x3.
//   angles  #N by 3 angles about X, Y, Z
//   R       #N by 9 output (sized by the caller)
template <typename T>
void euler_to_matrix(const Eigen::Ref<const RotationRows<T>>& angles, EulerOrder order,
                     Eigen::Ref<RotationRows<T>> R);

// Which inverse solution(s) a batch matrix_to_euler returns.
enum class EulerSolution { first, second, both };

//   R       #N by 9 rotation matrices (row-major 3x3 per row)
//   angles  #N by 3 output (#N by 6 for both: first then second)
template <typename T>
void matrix_to_euler(const Eigen::Ref<const RotationRows<T>>& R, EulerOrder order,
                     EulerSolution solution, Eigen::Ref<RotationRows<T>> angles);

//   R           #N by 9 rotation matrices
//   previous    #N (or 1, used for all) by 3 angles to stay close to
//   sequential  make item n compatible with the result for item n-1 (item 0 with
//               previous, which must then be one row): a baked angle track
//               without 2 pi jumps or branch flips. Runs serially.
//   angles      #N by 3 output
template <typename T>
void matrix_to_euler_compatible(const Eigen::Ref<const RotationRows<T>>& R, EulerOrder order,
                                const Eigen::Ref<const RotationRows<T>>& previous, bool sequential,
                                Eigen::Ref<RotationRows<T>> angles);

}  // namespace marionette
