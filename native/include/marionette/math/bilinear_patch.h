#pragma once
// Bilinear patch through four corners, evaluated at many (u, v):
//
//   f(u, v) = p00 (1-u)(1-v) + p01 (1-u) v + p10 u (1-v) + p11 u v
//           = sum_{i,j in {0,1}} p_ij B_i^1(u) B_j^1(v),
//
// the degree (1, 1) Bezier patch: these forward to bezier_patch, and share its
// extension outside [0, 1]^2 and its normals (du x dv normalised; at a collapsed
// edge the limit from inside; zero where undefined). Its derivatives are
//   df/du = (1-v)(p10 - p00) + v (p11 - p01),  df/dv = (1-u)(p01 - p00) + u (p11 - p10),
//   d2f/dudv = p00 - p01 - p10 + p11 (constant).
#include <string>

#include "marionette/error.h"
#include "marionette/math/bezier_patch.h"

namespace marionette {

// Positions only.
//   corners  4 by 3: rows p00, p01, p10, p11 (the 2 x 2 grid p_ij, i along u, row-major;
//            NOT the perimeter order p00, p10, p11, p01)
//   UV       #P by 2 parameters (u, v)
//   P        #P by 3 positions (sized by the caller)
template <typename T>
void bilinear_patch(const Eigen::Ref<const PatchPoints<T>>& corners,
                    const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>> P) {
  require(corners.rows() == 4, "bilinear_patch: needs 4 corners, got " + std::to_string(corners.rows()));
  bezier_patch<T>(corners, 1, 1, UV, P);
}

// Positions, first derivatives, twist and unit normal.
//   Du, Dv, Duv  #P by 3 df/du, df/dv and d2f/dudv (sized by the caller)
//   N            #P by 3 unit normals, or zero rows where undefined
template <typename T>
void bilinear_patch(const Eigen::Ref<const PatchPoints<T>>& corners,
                    const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>> P,
                    Eigen::Ref<PatchPoints<T>> Du, Eigen::Ref<PatchPoints<T>> Dv,
                    Eigen::Ref<PatchPoints<T>> Duv, Eigen::Ref<PatchPoints<T>> N) {
  require(corners.rows() == 4, "bilinear_patch: needs 4 corners, got " + std::to_string(corners.rows()));
  bezier_patch<T>(corners, 1, 1, UV, P, Du, Dv, Duv, N);
}

}  // namespace marionette
