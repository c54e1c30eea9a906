#include "marionette/mocap/take_local_rotations.h"

#include "marionette/error.h"
#include "marionette/parallel.h"
#include "take_pose.h"

namespace marionette {

void take_local_rotations(const take& t, Eigen::Ref<take::Rows4d> out) {
  check_take(t);
  const Eigen::Index F = t.motion.rows(), J = Eigen::Index(t.names.size());
  require(out.rows() == F * J, "take_local_rotations: out has " + std::to_string(out.rows()) + " rows, expected " +
                                   std::to_string(F * J) + " (frames * joints)");
  parallel_for(F, 64, [&](std::ptrdiff_t f) {
    const double* row = t.motion.data() + f * t.motion.cols();
    for (Eigen::Index j = 0; j < J; ++j) {
      const Eigen::Quaterniond q = mocap_detail::local_rotation(t, int(j), row);
      out.row(f * J + j) << q.w(), q.x(), q.y(), q.z();
    }
  }, 64);
}

}  // namespace marionette
