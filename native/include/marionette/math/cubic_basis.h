#pragma once
// 4x4 basis matrices of cubic segments and conversion between their forms.
//
// Every form writes one cubic segment as f(u) = G^T M [1 u u^2 u^3]^T, u in [0, 1],
// where G is 4 by d (one geometry vector per row) and M the form's basis matrix
// (rows: geometry vectors, columns: powers of u), as in the course notes:
//   monomial: G = [a0; a1; a2; a3] (f = a0 + a1 u + a2 u^2 + a3 u^3), M = I
//   bezier:   G = [b0; b1; b2; b3]                      M = bezier_matrix(3)
//   hermite:  G = [p0; p1; p0'; p1'] (p' = df/du)        M = [1 0 -3 2; 0 0 3 -2; 0 1 -2 1; 0 0 -1 1]
//   bspline:  G = [c0; c1; c2; c3] (uniform cubic)        M = 1/6 [1 -3 3 -1; 4 0 -6 3; 1 3 3 -3; 0 0 0 1]
// so the monomial coefficients of any form are M^T G.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

enum class CubicBasis { monomial, bezier, hermite, bspline };

// The 4 by 4 basis matrix M of `basis` (see above).
template <typename T>
Eigen::Matrix<T, 4, 4> cubic_basis_matrix(CubicBasis basis);

// coeffs: #4S by d, S segments' geometry in form `from` (segment s in rows 4s..4s+3)
// out:    output #4S by d, the same segments in form `to`:
//         G_to = (M_to^T)^-1 M_from^T G_from (equal monomial coefficients).
template <typename T>
void convert_cubic_basis(const Eigen::Ref<const CurveRows<T>>& coeffs, CubicBasis from, CubicBasis to,
                         CurveRows<T>& out);

}  // namespace marionette
