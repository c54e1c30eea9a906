#include "marionette/ik/jacobian_ik.h"

// GCC 12 misreads Eigen's vectorised copy inside CompleteOrthogonalDecomposition::solve
// for a float 3-vector right-hand side as an out-of-bounds read.
#pragma GCC diagnostic ignored "-Warray-bounds"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ik_detail.h"
#include "marionette/ik/jacobian.h"
#include "marionette/math/rotation_checks.h"

namespace marionette::ik {

namespace {

// The rotation vector (axis times angle) of R.
template <typename T>
Vec3<T> rotation_vector(const Mat3<T>& R) {
  const Eigen::AngleAxis<T> aa(R);
  return aa.axis() * aa.angle();
}

// Solves of one chain with one set of options: all the buffers are sized here, and
// solves (run) allocate nothing but the result. K = 3 for a position target, 6 with a
// target rotation too.
template <typename T, int K>
class Solver {
 public:
  using Task = Eigen::Matrix<T, K, 1>;
  using TaskMatrix = Eigen::Matrix<T, K, K>;

  Solver(const Chain<T>& chain, const JacobianOptions<T>& options)
      : chain_(chain), o_(options), reach_(reach(chain)) {
    for (Eigen::Index k = 0; k < chain.dofs(); ++k)
      if (!chain.locked(k)) free_.push_back(k);
    const Eigen::Index m = Eigen::Index(free_.size());
    J_.resize(K, m);
    weight_.resize(m);
    for (Eigen::Index j = 0; j < m; ++j) weight_(j) = T(1) - chain.stiffness(free_[j]);
    stiff_ = (weight_.array() != T(1)).any();
    active_ = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(m, true);
    y_.resize(m);
    z_.resize(m);
    work_.resize(m);
    column_norm_.resize(m);
    if (o_.method == JacobianMethod::left_pinv) cod_.emplace(K, m);
    rest_ = o_.rest_angles.size() ? o_.rest_angles : Vector<T>::Zero(chain.dofs());
    kept_.resize(chain.dofs());
  }

  // angles: the (validated, clamped) start, then the solution.
  SolveResult<T> run(const Vec3<T>& target, const std::optional<Mat3<T>>& rotation, Vector<T> angles) {
    target_ = target;
    rotation_ = rotation;
    const bool pull = o_.rest_pull > T(0);
    T last_change = std::numeric_limits<T>::infinity();
    // Backtracking: a step that made the error worse is taken back and tried again with
    // half the target step |dx| it took (near singular poses, pinv and DLS overshoot and
    // oscillate otherwise); each success doubles the allowed step again, up to
    // max_target_step.
    const T longest = o_.max_target_step * reach_;
    T limit = longest, best = std::numeric_limits<T>::infinity(), taken = longest;
    kept_ = angles;
    int it = 0;
    for (;; ++it) {
      detail::pose_chain<T>(chain_, angles, pose_);
      residual(limit);
      const bool reached = error_ <= o_.tolerance && angle_error_ <= o_.orientation_tolerance;
      if (reached && (!pull || last_change < o_.rest_tolerance)) break;
      if (!reached && merit_ > best && limit > min_trust * longest) {
        angles = kept_;
        limit = std::min(limit, taken) / 2;
        detail::pose_chain<T>(chain_, angles, pose_);
        residual(limit);
      } else {
        limit = std::min(longest, 2 * limit);
        kept_ = angles;
        best = merit_;
      }
      if (it == o_.max_iterations || last_change == T(0) || free_.empty()) break;
      taken = dx_.norm();
      last_change = iterate(angles);
    }
    // pose_ is posed at the final angles.
    SolveResult<T> result = detail::finish(chain_, angles, target_, o_.tolerance, it, pose_, true);
    if (rotation_) {
      result.orientation_error = Eigen::AngleAxis<T>(*rotation_ * pose_.frames.back().transpose()).angle();
      result.converged = result.converged && result.orientation_error <= o_.orientation_tolerance;
    }
    return result;
  }

 private:
  using Jacobian = Eigen::Matrix<T, K, Eigen::Dynamic>;

  // dx = target - end, with the weighted rotation vector below it, clamped to length
  // limit; merit_ is |dx|^2 before the clamp.
  void residual(T limit) {
    dx_.template head<3>() = target_ - pose_.end();
    error_ = dx_.template head<3>().norm();
    angle_error_ = 0;
    if constexpr (K == 6) {
      const Vec3<T> r = rotation_vector<T>(*rotation_ * pose_.frames.back().transpose());
      angle_error_ = r.norm();
      dx_.template tail<3>() = r * (o_.orientation_weight * reach_);
    }
    merit_ = dx_.squaredNorm();
    const T norm = std::sqrt(merit_);
    if (norm > limit) dx_ *= limit / norm;
  }

  // The weighted Jacobian of the free DOFs.
  void build() {
    const Vec3<T> end = pose_.end();
    for (Eigen::Index j = 0; j < J_.cols(); ++j) {
      const Eigen::Index k = free_[j];
      const Vec3<T> a = pose_.axes.col(k);
      J_.col(j).template head<3>() = a.cross(end - pose_.joints.col(k / 3));
      if constexpr (K == 6) J_.col(j).template tail<3>() = a * (o_.orientation_weight * reach_);
      if (stiff_) J_.col(j) *= weight_(j);
    }
    active_.setConstant(true);
  }

  // One iteration with the clamping loop (Baerlocher & Boulic 2004): solve on the active
  // DOFs; every DOF the step would carry past a limit is moved onto the limit, its share
  // J_j dtheta_j taken off dx, and its column removed; then solve again for the rest.
  // Returns the largest change of any DOF.
  T iterate(Vector<T>& angles) {
    build();
    Task dx = dx_;
    T change = 0;
    for (Eigen::Index pass = 0; pass <= J_.cols(); ++pass) {
      solve(dx);
      if (o_.rest_pull > T(0)) add_rest_pull(angles);
      work_ = weight_.cwiseProduct(y_);
      const T biggest = work_.size() ? work_.cwiseAbs().maxCoeff() : T(0);
      if (!std::isfinite(biggest)) return change;
      if (biggest > o_.max_step_angle) work_ *= o_.max_step_angle / biggest;
      bool clamped = false;
      for (Eigen::Index j = 0; j < work_.size(); ++j) {
        const Eigen::Index k = free_[j];
        if (!active_(j) || !chain_.limited(k)) continue;
        const T next = angles(k) + work_(j);
        if (next >= chain_.min(k) && next <= chain_.max(k)) continue;
        const T limit = std::clamp(next, chain_.min(k), chain_.max(k)), moved = limit - angles(k);
        angles(k) = limit;
        change = std::max(change, std::abs(moved));
        dx -= J_.col(j) * (moved / weight_(j));
        J_.col(j).setZero();
        active_(j) = false;
        clamped = true;
      }
      if (clamped) continue;
      for (Eigen::Index j = 0; j < work_.size(); ++j) {
        if (!active_(j)) continue;
        angles(free_[j]) += work_(j);
        change = std::max(change, std::abs(work_(j)));
      }
      break;
    }
    return change;
  }

  // J J^T = U diag(s2) U^T; pinv_(i) = 1 / s2(i) above the cut-off, else 0.
  // vectors: U too (else only the eigenvalues s2, and JJt_).
  void decompose(bool vectors = true) {
    // J J^T as a sum of outer products: for a 3-row J, Eigen's GEMM costs more than the sum.
    if constexpr (K == 3) {  // the 6 distinct entries, in scalars
      T xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
      const T* c = J_.data();
      for (Eigen::Index j = 0; j < J_.cols(); ++j, c += 3) {
        xx += c[0] * c[0], xy += c[0] * c[1], xz += c[0] * c[2];
        yy += c[1] * c[1], yz += c[1] * c[2], zz += c[2] * c[2];
      }
      JJt_ << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    } else {
      JJt_.setZero();
      for (Eigen::Index j = 0; j < J_.cols(); ++j) JJt_.noalias() += J_.col(j) * J_.col(j).transpose();
    }
    const int what = vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly;
    if constexpr (K == 3) eig_.computeDirect(JJt_, what);
    else eig_.compute(JJt_, what);
    s2_ = eig_.eigenvalues().cwiseMax(T(0));
    const T cut = (o_.rcond * o_.rcond) * s2_.maxCoeff();
    for (int i = 0; i < K; ++i) pinv_(i) = s2_(i) > cut && s2_(i) > T(0) ? T(1) / s2_(i) : T(0);
  }

  // out = J^T U diag(d) U^T b
  void apply(const Task& b, const Task& d, Vector<T>& out) {
    const Task c = eig_.eigenvectors() * d.cwiseProduct(eig_.eigenvectors().transpose() * b);
    out.noalias() = J_.transpose() * c;
  }

  void solve(const Task& dx) {
    const bool need_eig = o_.method != JacobianMethod::left_pinv || o_.rest_pull > T(0);
    // Plain DLS needs U only when some damped eigenvalue falls below the cut-off.
    const bool vectors = o_.method != JacobianMethod::dls || o_.rest_pull > T(0);
    if (need_eig) decompose(vectors);
    switch (o_.method) {
      case JacobianMethod::left_pinv:
        cod_->setThreshold(o_.rcond);
        cod_->compute(J_);
        y_ = cod_->solve(dx);
        break;
      case JacobianMethod::right_pinv:
        apply(dx, pinv_, y_);
        break;
      case JacobianMethod::dls: {
        const T lambda = o_.damping * reach_;
        T lambda2 = lambda * lambda;
        if (o_.adaptive_damping) {
          const T region = o_.singular_region * reach_;
          const T smin2 = s2_.minCoeff();
          lambda2 = smin2 < region * region ? lambda2 * (T(1) - smin2 / (region * region)) : T(0);
          // Error-based (Sugihara 2011, Levenberg-Marquardt): far from the target, and for
          // targets out of reach, the step turns toward the gradient and stops overshooting.
          lambda2 += o_.error_damping * o_.error_damping * dx.squaredNorm();
        }
        Task d;
        const T cut = (o_.rcond * o_.rcond) * s2_.maxCoeff();
        for (int i = 0; i < K; ++i) d(i) = s2_(i) + lambda2 > cut && s2_(i) + lambda2 > T(0) ? T(1) / (s2_(i) + lambda2) : T(0);
        if (!vectors && (d.array() > T(0)).all()) {
          // All kept: U diag(d) U^T = (J J^T + lambda^2 I)^-1, positive definite.
          const Task c = (JJt_ + lambda2 * TaskMatrix::Identity()).llt().solve(dx);
          y_.noalias() = J_.transpose() * c;
          break;
        }
        if (!vectors) decompose(true);
        apply(dx, d, y_);
        break;
      }
      case JacobianMethod::sdls:
        selectively_damped(dx);
        break;
    }
  }

  // Buss & Kim 2005, with the end effector's position and rotation rows as two "effectors".
  void selectively_damped(const Task& dx) {
    constexpr int blocks = K / 3;
    for (Eigen::Index j = 0; j < J_.cols(); ++j) {
      column_norm_(j) = 0;
      for (int l = 0; l < blocks; ++l) column_norm_(j) += J_.col(j).template segment<3>(3 * l).norm();
    }
    const T gamma_max = o_.sdls_max_angle;
    const T cut = o_.rcond * std::sqrt(s2_.maxCoeff());
    y_.setZero();
    for (int i = 0; i < K; ++i) {
      const T sigma = std::sqrt(s2_(i));
      if (!(sigma > cut) || sigma <= T(0)) continue;
      const Task u = eig_.eigenvectors().col(i);
      work_.noalias() = J_.transpose() * (u / sigma);  // v_i
      T N = 0;
      for (int l = 0; l < blocks; ++l) N += u.template segment<3>(3 * l).norm();
      const T M = work_.cwiseAbs().dot(column_norm_) / sigma;
      const T gamma = M > T(0) ? std::min(T(1), N / M) * gamma_max : gamma_max;
      work_ *= u.dot(dx) / sigma;  // phi_i
      clamp_max_abs(work_, gamma);
      y_ += work_;
    }
    clamp_max_abs(y_, gamma_max);
  }

  static void clamp_max_abs(Vector<T>& w, T bound) {
    const T biggest = w.size() ? w.cwiseAbs().maxCoeff() : T(0);
    if (biggest > bound) w *= bound / biggest;
  }

  // y += (I - J^+ J) z, z = rest_pull (theta0 - theta) on the active DOFs.
  void add_rest_pull(const Vector<T>& angles) {
    for (Eigen::Index j = 0; j < z_.size(); ++j)
      z_(j) = active_(j) ? o_.rest_pull * (rest_(free_[j]) - angles(free_[j])) : T(0);
    const Task Jz = J_ * z_;
    apply(Jz, pinv_, work_);
    y_ += z_ - work_;
  }

  const Chain<T>& chain_;
  Vec3<T> target_;
  std::optional<Mat3<T>> rotation_;
  const JacobianOptions<T>& o_;
  const T reach_;
  std::vector<Eigen::Index> free_;  // the unlocked DOFs, J's columns
  Vector<T> weight_, y_, z_, work_, column_norm_, rest_, kept_;
  Eigen::Array<bool, Eigen::Dynamic, 1> active_;
  bool stiff_ = false;  // some weight is not 1
  Jacobian J_;
  Task dx_;
  T error_ = 0, angle_error_ = 0, merit_ = 0;
  static constexpr T min_trust = T(1) / T(1 << 20);
  Pose<T> pose_;
  TaskMatrix JJt_;
  Eigen::SelfAdjointEigenSolver<TaskMatrix> eig_;
  Task s2_, pinv_;
  std::optional<Eigen::CompleteOrthogonalDecomposition<Jacobian>> cod_;  // left_pinv only
};

template <typename T>
void require_options(const Chain<T>& chain, const JacobianOptions<T>& o) {
  const auto finite_at_least = [](T x, T low) { return std::isfinite(x) && x >= low; };
  require(o.max_iterations >= 0, "jacobian_ik: max_iterations must be >= 0");
  require(finite_at_least(o.tolerance, 0), "jacobian_ik: tolerance must be >= 0");
  require(finite_at_least(o.damping, 0), "jacobian_ik: damping must be >= 0");
  require(finite_at_least(o.error_damping, 0), "jacobian_ik: error_damping must be >= 0");
  require(finite_at_least(o.singular_region, 0), "jacobian_ik: singular_region must be >= 0");
  require(finite_at_least(o.rcond, 0), "jacobian_ik: rcond must be >= 0");
  require(std::isfinite(o.sdls_max_angle) && o.sdls_max_angle > 0, "jacobian_ik: sdls_max_angle must be > 0");
  require(std::isfinite(o.max_step_angle) && o.max_step_angle > 0, "jacobian_ik: max_step_angle must be > 0");
  require(std::isfinite(o.max_target_step) && o.max_target_step > 0, "jacobian_ik: max_target_step must be > 0");
  require(finite_at_least(o.rest_pull, 0) && o.rest_pull <= 1, "jacobian_ik: rest_pull must be in [0, 1]");
  require(finite_at_least(o.rest_tolerance, 0), "jacobian_ik: rest_tolerance must be >= 0");
  require(finite_at_least(o.orientation_weight, 0), "jacobian_ik: orientation_weight must be >= 0");
  require(finite_at_least(o.orientation_tolerance, 0), "jacobian_ik: orientation_tolerance must be >= 0");
  if (o.rest_angles.size()) detail::require_angles<T>(chain, o.rest_angles, "jacobian_ik: rest_angles");
}

// The solve once chain and options are validated: solvers are made on first use.
template <typename T>
SolveResult<T> solve_checked(const Chain<T>& chain, const JacobianOptions<T>& options, const Vec3<T>& target,
                             const Eigen::Ref<const Vector<T>>& angles0, const std::optional<Mat3<T>>& target_rotation,
                             std::optional<Solver<T, 3>>& position, std::optional<Solver<T, 6>>& full) {
  detail::require_point(target, "jacobian_ik: target");
  if (target_rotation)
    require(rotation_defect(*target_rotation) <= rotation_tolerance<T>(),
            "jacobian_ik: target_rotation is not a rotation matrix");
  Vector<T> angles = detail::start_angles(chain, angles0);
  if (target_rotation) {
    if (!full) full.emplace(chain, options);
    return full->run(target, target_rotation, std::move(angles));
  }
  if (!position) position.emplace(chain, options);
  return position->run(target, target_rotation, std::move(angles));
}

}  // namespace

template <typename T>
SolveResult<T> jacobian_ik(const Chain<T>& chain, const Vec3<T>& target, const Eigen::Ref<const Vector<T>>& angles0,
                           const JacobianOptions<T>& options, const std::optional<Mat3<T>>& target_rotation) {
  validate_chain(chain);
  require_options(chain, options);
  std::optional<Solver<T, 3>> position;
  std::optional<Solver<T, 6>> full;
  return solve_checked(chain, options, target, angles0, target_rotation, position, full);
}

template <typename T>
struct JacobianSolver<T>::Impl {
  Chain<T> chain;
  JacobianOptions<T> options;
  std::optional<Solver<T, 3>> position;  // they refer to chain and options: Impl never moves
  std::optional<Solver<T, 6>> full;
};

template <typename T>
JacobianSolver<T>::JacobianSolver(Chain<T> chain, JacobianOptions<T> options)
    : impl_(new Impl{std::move(chain), std::move(options), std::nullopt, std::nullopt}) {
  validate_chain(impl_->chain);
  require_options(impl_->chain, impl_->options);
}

template <typename T>
JacobianSolver<T>::JacobianSolver(JacobianSolver&&) noexcept = default;
template <typename T>
JacobianSolver<T>& JacobianSolver<T>::operator=(JacobianSolver&&) noexcept = default;
template <typename T>
JacobianSolver<T>::~JacobianSolver() = default;

template <typename T>
const Chain<T>& JacobianSolver<T>::chain() const {
  return impl_->chain;
}

template <typename T>
const JacobianOptions<T>& JacobianSolver<T>::options() const {
  return impl_->options;
}

template <typename T>
SolveResult<T> JacobianSolver<T>::solve(const Vec3<T>& target, const Eigen::Ref<const Vector<T>>& angles0,
                                        const std::optional<Mat3<T>>& target_rotation) {
  return solve_checked(impl_->chain, impl_->options, target, angles0, target_rotation, impl_->position, impl_->full);
}

template class JacobianSolver<float>;
template class JacobianSolver<double>;

template SolveResult<float> jacobian_ik<float>(const Chain<float>&, const Vec3<float>&,
                                               const Eigen::Ref<const Vector<float>>&, const JacobianOptions<float>&,
                                               const std::optional<Mat3<float>>&);
template SolveResult<double> jacobian_ik<double>(const Chain<double>&, const Vec3<double>&,
                                                 const Eigen::Ref<const Vector<double>>&,
                                                 const JacobianOptions<double>&, const std::optional<Mat3<double>>&);

}  // namespace marionette::ik
