#pragma once
// The Bezier -> monomial basis matrix of any degree.
#include "marionette/math/curve_types.h"

namespace marionette {

// degree: n in 0..bezier_max_degree
// M:      output, (n+1) by (n+1) upper triangular, with
//           f(u) = [b_0 ... b_n] M [1 u ... u^n]^T,
//         i.e. M(i, j) = (-1)^(j-i) C(n, j) C(j, i) is the u^j coefficient of
//         B_i^n, and the monomial coefficients (rows a_0..a_n) are M^T * points.
//         For n = 3 this is the course notes' [1 -3 3 -1; 0 3 -6 3; 0 0 3 -3; 0 0 0 1].
// The entries grow like 2^n 3^(n/2): evaluating high-degree curves in the
// monomial form loses digits; use bezier() for evaluation.
template <typename T>
void bezier_matrix(int degree, CurveRows<T>& M);

}  // namespace marionette
