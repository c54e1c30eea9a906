#pragma once
// Tensor-product Bezier patch of degree (m, n), evaluated at many (u, v):
//
//   f(u, v) = sum_{i=0..m} sum_{j=0..n} b_ij B_i^m(u) B_j^n(v)
//
// (m = n = 3 is the bicubic patch of 16 control points). It interpolates its
// corners, f(i, j) = b_{im, jn} for i, j in {0, 1}, and its corner tangents and
// twists are differences of the corner control points, e.g. for the bicubic
//   df/du(0,0) = 3 (b10 - b00),   df/dv(0,0) = 3 (b01 - b00),
//   d2f/dudv(0,0) = 9 (b00 - b01 - b10 + b11),  d2f/dudv(1,1) = 9 (b22 - b23 - b32 + b33).
// Outside [0, 1]^2 the polynomial simply extends; nothing is rejected.
//
// Normals are du x dv / |du x dv|. Where that cross product vanishes because a
// tangent does (a collapsed edge: how a patch makes a triangle or a pole) the
// normal is the limit from inside the patch, which the twist gives: on an edge
// where du = 0, du(u, v + e) ~ e duv, so n ~ +-(duv x dv), the sign pointing the
// same way as the normals nearby. Where no such limit exists (parallel non-zero
// tangents, or du = dv = 0 to first order) the normal row is zero, never NaN.
#include <Eigen/Core>

namespace marionette {

// #P by 3 points (control points, positions, derivatives, normals), one per row.
template <typename T>
using PatchPoints = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;
// #P by 2 parameters (u, v), one per row.
template <typename T>
using PatchParams = Eigen::Matrix<T, Eigen::Dynamic, 2, Eigen::RowMajor>;

// Positions only.
//   control  (m+1)(n+1) by 3 control points; row i (n+1) + j holds b_ij (i along u)
//   m, n     degrees in u and v, 1..bezier_max_degree (40)
//   UV       #P by 2 parameters (u, v)
//   P        #P by 3 positions (sized by the caller)
template <typename T>
void bezier_patch(const Eigen::Ref<const PatchPoints<T>>& control, int m, int n,
                  const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>> P);

// Positions, first derivatives, twist and unit normal.
//   Du, Dv, Duv  #P by 3 df/du, df/dv and d2f/dudv (sized by the caller)
//   N            #P by 3 unit normals, or zero rows where undefined (see above)
template <typename T>
void bezier_patch(const Eigen::Ref<const PatchPoints<T>>& control, int m, int n,
                  const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>> P,
                  Eigen::Ref<PatchPoints<T>> Du, Eigen::Ref<PatchPoints<T>> Dv,
                  Eigen::Ref<PatchPoints<T>> Duv, Eigen::Ref<PatchPoints<T>> N);

}  // namespace marionette
