#include "marionette/mocap/take_world_positions.h"

#include <Eigen/Geometry>
#include <vector>

#include "marionette/error.h"
#include "marionette/parallel.h"
#include "take_pose.h"

namespace marionette {

void take_world_positions(const take& t, Eigen::Ref<take::Rows3d> out) {
  check_take(t);
  const Eigen::Index F = t.motion.rows(), J = Eigen::Index(t.names.size());
  require(out.rows() == F * J, "take_world_positions: out has " + std::to_string(out.rows()) + " rows, expected " +
                                   std::to_string(F * J) + " (frames * joints)");
  parallel_chunks(F, 64, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    std::vector<Eigen::Matrix3d> world(J);  // world rotations of this frame's joints
    for (std::ptrdiff_t f = begin; f < end; ++f) {
      const double* row = t.motion.data() + f * t.motion.cols();
      for (Eigen::Index j = 0; j < J; ++j) {
        const Eigen::Matrix3d R = mocap_detail::local_rotation(t, int(j), row).toRotationMatrix();
        const Eigen::Vector3d p = mocap_detail::local_translation(t, int(j), row);
        const int parent = t.parents[j];
        if (parent < 0) {
          world[j] = R;
          out.row(f * J + j) = p.transpose();
        } else {
          world[j] = world[parent] * R;
          out.row(f * J + j) = out.row(f * J + parent) + (world[parent] * p).transpose();
        }
      }
    }
  }, 64);
}

}  // namespace marionette
