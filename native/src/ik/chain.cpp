#include "marionette/ik/chain.h"

#include <cmath>
#include <string>

#include "ik_detail.h"
#include "marionette/error.h"
#include "marionette/math/rotation_checks.h"

namespace marionette::ik {

namespace {

template <typename T>
Eigen::Matrix<T, 4, 4> matrix_of_row(const Eigen::Ref<const MatrixRows<T>>& rows, Eigen::Index i) {
  return Eigen::Map<const Eigen::Matrix<T, 4, 4, Eigen::RowMajor>>(rows.row(i).data());
}

// Throw unless rows[i] is finite and rigid (a rotation, a translation, last row 0 0 0 1).
template <typename T>
void require_rigid(const Eigen::Ref<const MatrixRows<T>>& rows, Eigen::Index i, const char* what) {
  const Eigen::Matrix<T, 4, 4> M = matrix_of_row(rows, i);
  const std::string name = std::string(what) + "[" + std::to_string(i) + "]";
  require(M.allFinite(), name + " contains NaN or infinite values");
  require(M.row(3).isApprox(Eigen::Matrix<T, 1, 4>(0, 0, 0, 1), rotation_tolerance<T>()) &&
              std::abs(M(3, 3) - T(1)) <= rotation_tolerance<T>(),
          name + ": the last row must be (0, 0, 0, 1)");
  require(rotation_defect(M.template topLeftCorner<3, 3>()) <= rotation_tolerance<T>(),
          name + " is not rigid: its 3x3 part must be a rotation (no scale or shear)");
}

template <typename T>
Chain<T> free_chain(const Eigen::Ref<const Vector<T>>& length) {
  const Eigen::Index n = length.size(), dofs = 3 * n;
  Chain<T> chain;
  chain.rest_rotation.resize(n);
  chain.rest_offset.resize(n);
  chain.length = length;
  chain.locked = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(dofs, false);
  chain.limited = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(dofs, false);
  chain.min = Vector<T>::Constant(dofs, -pi_v<T>);
  chain.max = Vector<T>::Constant(dofs, pi_v<T>);
  chain.stiffness = Vector<T>::Zero(dofs);
  return chain;
}

template <typename T>
void require_rest_sizes(const Eigen::Ref<const MatrixRows<T>>& rest, const Eigen::Ref<const Vector<T>>& length,
                        const char* what) {
  require(length.size() > 0, "ik chain: needs at least one bone");
  require(rest.rows() == length.size(), std::string("ik chain: ") + what + " has " +
                                            std::to_string(rest.rows()) + " matrices for " +
                                            std::to_string(length.size()) + " lengths");
  for (Eigen::Index i = 0; i < rest.rows(); ++i) require_rigid<T>(rest, i, what);
}

}  // namespace

template <typename T>
Chain<T> make_chain(const Eigen::Ref<const MatrixRows<T>>& rest, const Eigen::Ref<const Vector<T>>& length) {
  require_rest_sizes<T>(rest, length, "rest");
  Chain<T> chain = free_chain<T>(length);
  for (Eigen::Index i = 0; i < rest.rows(); ++i) {
    const Eigen::Matrix<T, 4, 4> M = matrix_of_row(rest, i);
    chain.rest_rotation[i] = M.template topLeftCorner<3, 3>();
    chain.rest_offset[i] = M.template topRightCorner<3, 1>();
  }
  validate_chain(chain);
  return chain;
}

template <typename T>
Chain<T> chain_from_rest_frames(const Eigen::Ref<const MatrixRows<T>>& frames,
                                const Eigen::Ref<const Vector<T>>& length) {
  require_rest_sizes<T>(frames, length, "frames");
  Chain<T> chain = free_chain<T>(length);
  Mat3<T> parent_rotation = Mat3<T>::Identity();
  Vec3<T> parent_tail = Vec3<T>::Zero();
  for (Eigen::Index i = 0; i < frames.rows(); ++i) {
    const Eigen::Matrix<T, 4, 4> M = matrix_of_row(frames, i);
    const Mat3<T> rotation = M.template topLeftCorner<3, 3>();
    const Vec3<T> head = M.template topRightCorner<3, 1>();
    // The parent's tail frame has the parent's rotation: rest_i = tail_{i-1}^-1 M_i.
    chain.rest_rotation[i] = parent_rotation.transpose() * rotation;
    chain.rest_offset[i] = parent_rotation.transpose() * (head - parent_tail);
    parent_rotation = rotation;
    parent_tail = head + rotation.col(1) * length(i);
  }
  validate_chain(chain);
  return chain;
}

template <typename T>
void validate_chain(const Chain<T>& chain) {
  const Eigen::Index n = chain.bones(), dofs = chain.dofs();
  require(n > 0, "ik chain: needs at least one bone");
  if (!(Eigen::Index(chain.rest_rotation.size()) == n && Eigen::Index(chain.rest_offset.size()) == n))
    throw invalid_input("ik chain: " + std::to_string(chain.rest_rotation.size()) + " rest rotations and " +
                        std::to_string(chain.rest_offset.size()) + " rest offsets for " + std::to_string(n) +
                        " bones");
  if (!(chain.locked.size() == dofs && chain.limited.size() == dofs && chain.min.size() == dofs &&
        chain.max.size() == dofs && chain.stiffness.size() == dofs))
    throw invalid_input("ik chain: locked, limited, min, max and stiffness must each have 3 entries per bone (" +
                        std::to_string(dofs) + ")");
  // Messages are built only on failure: solvers validate on every call.
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto bone = [i] { return "ik chain: bone " + std::to_string(i); };
    if (!(std::isfinite(chain.length(i)) && chain.length(i) > T(0)))
      throw invalid_input(bone() + " has length " + format_number(double(chain.length(i))) + ": lengths must be > 0");
    if (!chain.rest_offset[i].allFinite()) throw invalid_input(bone() + ": rest offset contains NaN or infinite values");
    if (!(rotation_defect(chain.rest_rotation[i]) <= rotation_tolerance<T>()))
      throw invalid_input(bone() + ": rest rotation is not a rotation matrix");
  }
  static const char* axis_names[] = {"x", "y", "z"};
  for (Eigen::Index k = 0; k < dofs; ++k) {
    const auto dof = [k] { return "ik chain: bone " + std::to_string(k / 3) + " axis " + axis_names[k % 3]; };
    if (!(std::isfinite(chain.min(k)) && std::isfinite(chain.max(k)))) throw invalid_input(dof() + ": limits must be finite");
    if (chain.limited(k) && !(chain.min(k) <= chain.max(k)))
      throw invalid_input(dof() + ": limit min " + format_number(double(chain.min(k))) + " exceeds max " +
                          format_number(double(chain.max(k))));
    if (!(chain.stiffness(k) >= T(0) && chain.stiffness(k) < T(1)))
      throw invalid_input(dof() + ": stiffness " + format_number(double(chain.stiffness(k))) + " is outside [0, 1)");
  }
}

template <typename T>
T reach(const Chain<T>& chain) {
  T total = chain.length.sum();
  for (Eigen::Index i = 1; i < chain.bones(); ++i) total += chain.rest_offset[i].norm();
  return total;
}

#define MARIONETTE_INSTANTIATE(T)                                                                     \
  template Chain<T> make_chain<T>(const Eigen::Ref<const MatrixRows<T>>&, const Eigen::Ref<const Vector<T>>&); \
  template Chain<T> chain_from_rest_frames<T>(const Eigen::Ref<const MatrixRows<T>>&,                \
                                              const Eigen::Ref<const Vector<T>>&);                   \
  template void validate_chain<T>(const Chain<T>&);                                                   \
  template T reach<T>(const Chain<T>&);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette::ik
