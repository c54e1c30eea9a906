#pragma once
// Evaluate C1 piecewise cubic Hermite curves (hermite_fit's output) at times t:
// on segment i, u = (t - k_i) / h_i,
//   y = H00(u) p_i + H10(u) h_i m_i + H01(u) p_{i+1} + H11(u) h_i m_{i+1};
// before the first knot or after the last the end value holds (Blender's
// constant extrapolation). Each segment is Blender's Bezier key pair with handles
// at 1/3 and 2/3 of it in time: (k_i + h/3, p_i + m_i h/3), (k_{i+1} - h/3,
// p_{i+1} - m_{i+1} h/3), whose x is linear in the Bezier parameter, so
// Blender's F-curve evaluation gives this same cubic.
#include <Eigen/Core>

namespace marionette {

// Inputs:
//   knots   #K >= 2 strictly increasing finite knot times
//   values  #K by #C values at the knots
//   slopes  #K by #C slopes (dy/dt) at the knots
//   t       #S evaluation times, finite (any order)
// Output:
//   Y       #S by #C values
// Throws marionette::invalid_input otherwise.
void hermite_evaluate(const Eigen::Ref<const Eigen::VectorXd>& knots,
                      const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& values,
                      const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& slopes,
                      const Eigen::Ref<const Eigen::VectorXd>& t,
                      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& Y);

}  // namespace marionette
