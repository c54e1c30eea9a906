#include "marionette/math/quaternion_spline.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "marionette/error.h"
#include "marionette/math/slerp.h"
#include "marionette/parallel.h"

namespace marionette {
namespace {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;

// exp of the pure quaternion (0, v): a rotation by 2|v| about v.
template <typename T>
Eigen::Quaternion<T> exp_pure(const Vector3<T>& v) {
  const T angle = v.norm();
  if (angle == T(0)) return Eigen::Quaternion<T>::Identity();
  const Vector3<T> im = v * (std::sin(angle) / angle);
  return Eigen::Quaternion<T>(std::cos(angle), im.x(), im.y(), im.z());
}

// log of a unit quaternion: the v with exp_pure(v) = q, |v| in [0, pi].
template <typename T>
Vector3<T> log_unit(const Eigen::Quaternion<T>& q) {
  const T sine = q.vec().norm();
  if (sine == T(0))  // q = +-1: for -1 any axis will do
    return q.w() >= T(0) ? Vector3<T>::Zero() : Vector3<T>(T(EIGEN_PI), T(0), T(0));
  return q.vec() * (std::atan2(sine, q.w()) / sine);
}

template <typename T>
Eigen::Quaternion<T> quaternion_of(const Eigen::Ref<const typename QuaternionSpline<T>::Quaternions>& Q,
                                   Eigen::Index i) {
  return Eigen::Quaternion<T>(Q(i, 0), Q(i, 1), Q(i, 2), Q(i, 3));
}

}  // namespace

template <typename T>
QuaternionSpline<T>::QuaternionSpline(const Eigen::Ref<const Quaternions>& keys,
                                      const Eigen::Ref<const Times>& times) {
  const Eigen::Index K = keys.rows();
  require(K >= 2, "QuaternionSpline: needs at least 2 keys, got " + std::to_string(K));
  require(times.size() == 0 || times.size() == K,
          "QuaternionSpline: " + std::to_string(K) + " keys but " + std::to_string(times.size()) + " times");
  require_unit_quaternions<T>(keys, "QuaternionSpline: keys");
  if (times.size() == 0) {
    times_ = Times::LinSpaced(K, T(0), T(K - 1));
  } else {
    require(times.allFinite(), "QuaternionSpline: times contain NaN or infinite values");
    for (Eigen::Index i = 1; i < K; ++i)
      if (!(times(i) > times(i - 1)))
        throw invalid_input("QuaternionSpline: times must be strictly increasing (times[" +
                            std::to_string(i) + "] <= times[" + std::to_string(i - 1) + "])");
    times_ = times;
  }

  // Sign continuity: each key on the same side as its predecessor.
  keys_ = keys.rowwise().normalized();
  for (Eigen::Index i = 1; i < K; ++i)
    if (keys_.row(i).dot(keys_.row(i - 1)) < T(0)) keys_.row(i) *= T(-1);

  // d[i] = log(q_i^-1 q_{i+1}): body-frame half-angle from key i to key i+1.
  std::vector<Vector3<T>> d(K - 1);
  for (Eigen::Index i = 0; i + 1 < K; ++i)
    d[i] = log_unit<T>(quaternion_of<T>(keys_, i).conjugate() * quaternion_of<T>(keys_, i + 1));
  // Catmull-Rom tangents, one-sided at the ends.
  std::vector<Vector3<T>> v(K);
  v[0] = d[0] / (times_(1) - times_(0));
  v[K - 1] = d[K - 2] / (times_(K - 1) - times_(K - 2));
  for (Eigen::Index i = 1; i + 1 < K; ++i) v[i] = (d[i - 1] + d[i]) / (times_(i + 1) - times_(i - 1));

  segments_.resize(K - 1);
  for (Eigen::Index i = 0; i + 1 < K; ++i) {
    const T h = times_(i + 1) - times_(i);
    Segment& seg = segments_[i];
    seg.start = quaternion_of<T>(keys_, i);
    seg.omega[0] = v[i] * (h / T(3));
    seg.omega[2] = v[i + 1] * (h / T(3));
    // p1^-1 p2 with p1 = q_i exp(w1), p2 = q_{i+1} exp(-w3).
    seg.omega[1] = log_unit<T>(exp_pure<T>(-seg.omega[0]) * seg.start.conjugate() *
                               quaternion_of<T>(keys_, i + 1) * exp_pure<T>(-seg.omega[2]));
  }
}

template <typename T>
Eigen::Index QuaternionSpline<T>::locate(T t, T& s) const {
  const Eigen::Index last = times_.size() - 1;
  const T* begin = times_.data();
  // The segment k with t_k <= t < t_{k+1}; the last segment also owns t_last and beyond.
  const Eigen::Index k =
      std::clamp<Eigen::Index>(std::upper_bound(begin, begin + last + 1, t) - begin - 1, 0, last - 1);
  s = std::clamp((t - times_(k)) / (times_(k + 1) - times_(k)), T(0), T(1));
  return k;
}

template <typename T>
Eigen::Quaternion<T> QuaternionSpline<T>::point(const Segment& seg, T s, Vector3<T>* rate) {
  const T b[3] = {T(1) - (T(1) - s) * (T(1) - s) * (T(1) - s), s * s * (T(3) - T(2) * s), s * s * s};
  const T db[3] = {T(3) * (T(1) - s) * (T(1) - s), T(6) * s * (T(1) - s), T(3) * s * s};
  // Product rule: exp(w_j B_j) commutes with w_j, so each factor's derivative is
  // P_j w_j B_j' (rest), with P_j = q_i exp(w1 B1) ... exp(wj Bj).
  Eigen::Quaternion<T> q = seg.start;
  if (rate) rate->setZero();
  for (int j = 0; j < 3; ++j) {
    q = q * exp_pure<T>(seg.omega[j] * b[j]);
    if (rate) *rate += db[j] * q._transformVector(seg.omega[j]);
  }
  return q;
}

template <typename T>
void QuaternionSpline<T>::evaluate(const Eigen::Ref<const Times>& t, Eigen::Ref<Quaternions> Q) const {
  require(Q.rows() == t.size(), "QuaternionSpline::evaluate: output has the wrong number of rows");
  require(t.allFinite(), "QuaternionSpline: t contains NaN or infinite values");
  parallel_for(t.size(), 4096, [&](Eigen::Index n) {
    T s = T(0);
    const Eigen::Index k = locate(t(n), s);
    const Eigen::Quaternion<T> q = point(segments_[k], s, nullptr);
    Q.row(n) << q.w(), q.x(), q.y(), q.z();
  });
}

template <typename T>
void QuaternionSpline<T>::angular_velocity(const Eigen::Ref<const Times>& t, Eigen::Ref<Vectors> W) const {
  require(W.rows() == t.size(), "QuaternionSpline::angular_velocity: output has the wrong number of rows");
  require(t.allFinite(), "QuaternionSpline: t contains NaN or infinite values");
  const T first = times_(0), last = times_(times_.size() - 1);
  parallel_for(t.size(), 4096, [&](Eigen::Index n) {
    if (t(n) < first || t(n) > last) {  // the held end keys
      W.row(n).setZero();
      return;
    }
    T s = T(0);
    const Eigen::Index k = locate(t(n), s);
    Vector3<T> rate;
    point(segments_[k], s, &rate);
    W.row(n) = (rate * (T(2) / (times_(k + 1) - times_(k)))).transpose();
  });
}

template class QuaternionSpline<float>;
template class QuaternionSpline<double>;

}  // namespace marionette
