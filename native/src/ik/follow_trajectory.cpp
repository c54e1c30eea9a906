#include "marionette/ik/follow_trajectory.h"

#include <cmath>
#include <optional>

#include "ik_detail.h"

namespace marionette::ik {

template <typename T>
TrajectoryResult<T> follow_trajectory(const Chain<T>& chain, const Eigen::Ref<const Rows3<T>>& targets,
                                      const Eigen::Ref<const Vector<T>>& angles0,
                                      const TrajectoryOptions<T>& options) {
  validate_chain(chain);
  require(targets.allFinite(), "follow_trajectory: targets contain NaN or infinite values");
  require(std::isfinite(options.max_step) && options.max_step > T(0), "follow_trajectory: max_step must be > 0");
  const Eigen::Index K = targets.rows(), P = options.poles.rows();
  const bool limb = options.solver == TrajectorySolver::limb;
  if (limb) {
    require(P == 0 || P == 1 || P == K, "follow_trajectory: poles must have 0, 1 or " + std::to_string(K) +
                                            " rows, got " + std::to_string(P));
    require(options.poles.allFinite(), "follow_trajectory: poles contain NaN or infinite values");
  }
  Vector<T> angles = detail::start_angles(chain, angles0);
  Pose<T> pose;
  detail::pose_chain<T>(chain, angles, pose);
  Vec3<T> from = pose.end();
  const T max_step = options.max_step * reach(chain);

  TrajectoryResult<T> out;
  out.angles.resize(K, chain.dofs());
  out.error.resize(K);
  out.iterations = Eigen::VectorXi::Zero(K);
  out.converged.resize(K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec3<T> to = targets.row(k).transpose();
    SolveResult<T> r;
    if (limb) {
      std::optional<Vec3<T>> pole;
      if (P) pole = Vec3<T>(options.poles.row(P == 1 ? 0 : k).transpose());
      r = limb_ik<T>(chain, to, pole, angles, options.limb);
    } else {
      const int steps = std::max(1, int(std::ceil((to - from).norm() / max_step)));
      for (int s = 1; s <= steps; ++s) {
        const Vec3<T> sub = s == steps ? to : Vec3<T>(from + (to - from) * (T(s) / T(steps)));
        r = options.solver == TrajectorySolver::ccd ? ccd<T>(chain, sub, angles, options.ccd)
                                                    : jacobian_ik<T>(chain, sub, angles, options.jacobian);
        angles = r.angles;
        out.iterations(k) += r.iterations;
      }
    }
    angles = r.angles;
    if (limb) out.iterations(k) = r.iterations;
    out.angles.row(k) = angles.transpose();
    out.error(k) = r.error;
    out.converged(k) = r.converged;
    detail::pose_chain<T>(chain, angles, pose);
    from = pose.end();
  }
  return out;
}

template TrajectoryResult<float> follow_trajectory<float>(const Chain<float>&, const Eigen::Ref<const Rows3<float>>&,
                                                          const Eigen::Ref<const Vector<float>>&,
                                                          const TrajectoryOptions<float>&);
template TrajectoryResult<double> follow_trajectory<double>(const Chain<double>&,
                                                            const Eigen::Ref<const Rows3<double>>&,
                                                            const Eigen::Ref<const Vector<double>>&,
                                                            const TrajectoryOptions<double>&);

}  // namespace marionette::ik
