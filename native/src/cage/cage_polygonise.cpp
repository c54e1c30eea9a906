#include "marionette/cage/cage_polygonise.h"

#include "marionette/error.h"

namespace marionette::cage {

void cage_polygonise(const CageSurface& surface, int n, Rows3<double>& V, Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>& Q,
                     Params& UV, Eigen::VectorXi& faces) {
  require(n >= 1 && n <= 4096, "cage polygonise: subdivisions must be in 1..4096");
  const int nf = surface.family().num_faces(), s = n + 1;
  const Eigen::Index count = Eigen::Index(nf) * s * s;
  faces.resize(count);
  UV.resize(count, 2);
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) {
        const Eigen::Index r = (Eigen::Index(f) * s + i) * s + j;
        faces[r] = f;
        UV.row(r) << double(i) / n, double(j) / n;
      }
  Rows3<double> Du, Dv;
  surface.evaluate(faces, UV, V, Du, Dv);
  Q.resize(Eigen::Index(nf) * n * n, 4);
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int a = (f * s + i) * s + j;  // (u, v) -> (u+, v) -> (u+, v+) -> (u, v+): CCW about Du x Dv
        Q.row((Eigen::Index(f) * n + i) * n + j) << a, a + s, a + s + 1, a + 1;
      }
}

}  // namespace marionette::cage
