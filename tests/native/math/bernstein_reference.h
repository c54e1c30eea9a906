#pragma once
// The test oracle for Bernstein values: the de Casteljau triangle in long
// double, independent of the closed form the kernel uses.
#include <vector>

inline std::vector<long double> triangle_basis(int n, long double s) {
  std::vector<long double> b(n + 1, 0);
  b[0] = 1;
  for (int r = 1; r <= n; ++r) {
    for (int i = r; i >= 1; --i) b[i] = (1 - s) * b[i] + s * b[i - 1];
    b[0] *= 1 - s;
  }
  return b;
}
