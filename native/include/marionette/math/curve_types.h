#pragma once
// Array types and constants shared by the curve headers (Bezier, Catmull-Rom,
// Hermite, B-spline, arc length).
//
// Curve points are stored one per row (#P by d), row-major, so a C-contiguous
// numpy array of shape (P, d) is viewed without a copy.
#include <Eigen/Core>

namespace marionette {

// #rows by d points, one per row.
template <typename T>
using CurveRows = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// A column of parameters (u or t values) or one d-vector.
template <typename T>
using CurveVector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// Highest Bezier degree accepted. Bernstein and de Casteljau evaluation stay
// accurate far beyond this; the limit keeps binomial tables exact in double
// (C(40, 20) < 2^53) and flags input that is almost surely a mistake.
constexpr int bezier_max_degree = 40;

// End conditions of the C2 interpolating cubics (Hermite spline, B-spline
// interpolation): natural = zero second derivative at both ends, clamped =
// given first derivatives at both ends.
enum class SplineEnds { natural, clamped };

}  // namespace marionette
