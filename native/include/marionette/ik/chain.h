#pragma once
// An IK chain: N bones from root to tip, each hinged on a ball joint with three
// revolute degrees of freedom (DOFs) and Blender's per-bone IK settings.
//
// Conventions (Blender's: column vectors, bones point along their local +Y):
//  - rest frame: bone i's rest head frame, rotation rest_rotation[i] and
//    translation rest_offset[i], is given in its parent's TAIL frame (bone 0's in
//    chain space, the space targets are given in). A bone's tail frame is its head
//    frame moved by (0, length, 0) along the bone's own Y, so a connected bone has
//    rest_offset = 0.
//  - pose: head_i = tail_{i-1} * rest_i * R_i, with R_i = joint_rotation(angles of
//    bone i) (joint_rotation.h): the rotation part of Blender's
//    pose_bone.matrix_basis, relative to the rest pose. The end effector is the
//    tail of the last bone.
//  - DOFs: DOF 3 i + a (a = 0, 1, 2 for X, Y, Z) is bone i's angle about its own
//    axis a; angle vectors hold #3N radians, (x, y, z) for each bone in turn.
//    Per DOF, as a pose bone's IK settings: locked (lock_ik_x/y/z: the DOF keeps
//    its starting value, limits do not apply), limited (use_ik_limit_x/y/z) to
//    [min, max] (ik_min_x..ik_max_z, radians, min <= max) and stiffness in [0, 1)
//    (ik_stiffness_x/y/z: the DOF moves by (1 - stiffness) of what it would).
//  - Blender's own solver limits X and Z on the swing and Y on the twist of a
//    swing-twist decomposition; here the limits apply to the three angles of
//    joint_rotation, whose Y angle is exactly the twist about the bone's own axis
//    (it applies first) and whose X, Z angles give the bone's direction. The two
//    agree to first order, and exactly when at most one of X and Z is free.
// From Blender's armature-space rest matrices (bone.matrix_local) use
// chain_from_rest_frames, which takes the head frames themselves.
#include <Eigen/Core>

#include <vector>

#include "marionette/math/rotation_types.h"
#include "marionette/rows.h"

namespace marionette::ik {

template <typename T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
// #rows by 16: one row-major 4x4 matrix per row (a C-contiguous (N, 4, 4) array).
template <typename T>
using MatrixRows = Eigen::Matrix<T, Eigen::Dynamic, 16, Eigen::RowMajor>;

template <typename T>
struct Chain {
  std::vector<Mat3<T>> rest_rotation;  // #N rest rotations (in the parent's tail frame)
  std::vector<Vec3<T>> rest_offset;    // #N rest head positions (in the parent's tail frame)
  Vector<T> length;                    // #N bone lengths (> 0), along each bone's +Y
  Eigen::Array<bool, Eigen::Dynamic, 1> locked;   // #3N
  Eigen::Array<bool, Eigen::Dynamic, 1> limited;  // #3N
  Vector<T> min, max;                  // #3N limits (radians), used where limited
  Vector<T> stiffness;                 // #3N in [0, 1)

  Eigen::Index bones() const { return length.size(); }
  Eigen::Index dofs() const { return 3 * length.size(); }
};

// A chain with free, unlimited, unstiff joints.
//   rest    #N by 16 parent-relative rest transforms (row-major 4x4: rotation, translation,
//           last row 0 0 0 1), each in its parent's tail frame, bone 0's in chain space
//   length  #N bone lengths
template <typename T>
Chain<T> make_chain(const Eigen::Ref<const MatrixRows<T>>& rest, const Eigen::Ref<const Vector<T>>& length);

// The same from rest head frames in chain space (Blender's bone.matrix_local when the
// chain space is armature space): rest_0 = M_0, rest_i = T(0, -l_{i-1}, 0) M_{i-1}^-1 M_i.
//   frames  #N by 16 rest head frames (rigid)
//   length  #N bone lengths
template <typename T>
Chain<T> chain_from_rest_frames(const Eigen::Ref<const MatrixRows<T>>& frames,
                                const Eigen::Ref<const Vector<T>>& length);

// Throw invalid_input unless the chain is usable: at least one bone, consistent sizes,
// finite values, rigid rest rotations, lengths > 0, min <= max, stiffness in [0, 1).
template <typename T>
void validate_chain(const Chain<T>& chain);

// The length of the straightened chain: the bone lengths and the rest offsets
// between bones (bone 0's offset only places the root). Solver options that are
// lengths scale with it.
template <typename T>
T reach(const Chain<T>& chain);

}  // namespace marionette::ik
