#include "marionette/deform/skin_blend.h"

#include <string>

#include "marionette/error.h"
#include "skin_kernel.h"

namespace marionette {

template <typename T>
void skin_blend(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
                const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W,
                const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& b, Eigen::Ref<Rows3<T>> U,
                Eigen::Ref<Rows3<T>> NU) {
  using namespace skin_detail;
  require(b.size() == V.rows(), "skin_blend: b has " + std::to_string(b.size()) + " entries, V has " +
                                    std::to_string(V.rows()) + " rows");
  // Written so that NaN fails too.
  require(((b.array() >= T(0)) && (b.array() <= T(1))).all(), "skin_blend: b must be in [0, 1] (and not NaN)");
  skin<T>(kBlend, bones_from_matrices<T>(M, kBlend, "skin_blend"), "skin_blend", V, N, W, b.data(), U, NU);
}

template void skin_blend<float>(const Eigen::Ref<const Rows3<float>>&, const Eigen::Ref<const Rows3<float>>&,
                                const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&,
                                const Eigen::Ref<const Eigen::Matrix<float, Eigen::Dynamic, 1>>&,
                                Eigen::Ref<Rows3<float>>, Eigen::Ref<Rows3<float>>);
template void skin_blend<double>(const Eigen::Ref<const Rows3<double>>&, const Eigen::Ref<const Rows3<double>>&,
                                 const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&,
                                 const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 1>>&,
                                 Eigen::Ref<Rows3<double>>, Eigen::Ref<Rows3<double>>);

}  // namespace marionette
