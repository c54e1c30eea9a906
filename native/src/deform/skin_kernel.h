#pragma once
// Private to the skinning sources: the per-call bone data and the one-pass
// kernel behind lbs, dqs and skin_blend (see those headers for the formulas).
#include <Eigen/Core>
#include <vector>

#include "marionette/deform/skin_dual_quaternions.h"
#include "marionette/deform/skin_influences.h"

namespace marionette::skin_detail {

// Throw "<what> ..." unless every row of M is a finite affine 4x4 (bottom row
// (0, 0, 0, 1) to 1e-6).
void require_affine(const Eigen::Ref<const SkinTransforms>& M, const char* what);

// What the kernel reads per bone, in the kernel's precision T.
template <typename T>
struct Bones {
  int count = 0;
  std::vector<T> affine;   // #B * 12, the top 3x4 of each M_i, row-major (LBS)
  std::vector<T> dq;       // #B * 8, unit dual quaternions (DQS)
  std::vector<T> stretch;  // #B * 9, S_i - I row-major (DQS, read for non-rigid bones only)
  std::vector<unsigned char> nonrigid;  // #B, S_i != I
  bool any_nonrigid = false;
};

enum Mode : int { kLbs = 1, kDqs = 2, kBlend = kLbs | kDqs };

// The bone data `mode` needs, from checked skinning matrices (#B by 16).
template <typename T>
Bones<T> bones_from_matrices(const Eigen::Ref<const SkinTransforms>& M, Mode mode, const char* who);

// The bone data of DQS from dual quaternions (#B by 8) and stretch matrices
// (#B by 9, or 0 rows for all rigid), after checking them.
template <typename T>
Bones<T> bones_from_dual_quaternions(const Eigen::Ref<const DualQuatRows>& Q, const Eigen::Ref<const StretchRows>& S,
                                     const char* who);

// Check the sizes (against W and bones.count), finiteness and overlaps of the
// arrays, then skin every vertex. `b` is the #V blend factors (kBlend only,
// already checked) or null.
template <typename T>
void skin(Mode mode, const Bones<T>& bones, const char* who, const Eigen::Ref<const Rows3<T>>& V,
          const Eigen::Ref<const Rows3<T>>& N, const SkinInfluences& W, const T* b, Eigen::Ref<Rows3<T>> U,
          Eigen::Ref<Rows3<T>> NU);

}  // namespace marionette::skin_detail
