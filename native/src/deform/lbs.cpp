#include "marionette/deform/lbs.h"

#include "skin_kernel.h"

namespace marionette {

template <typename T>
void lbs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
         const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W, Eigen::Ref<Rows3<T>> U,
         Eigen::Ref<Rows3<T>> NU) {
  using namespace skin_detail;
  skin<T>(kLbs, bones_from_matrices<T>(M, kLbs, "lbs"), "lbs", V, N, W, nullptr, U, NU);
}

template void lbs<float>(const Eigen::Ref<const Rows3<float>>&, const Eigen::Ref<const Rows3<float>>&,
                         const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&, Eigen::Ref<Rows3<float>>,
                         Eigen::Ref<Rows3<float>>);
template void lbs<double>(const Eigen::Ref<const Rows3<double>>&, const Eigen::Ref<const Rows3<double>>&,
                          const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&,
                          Eigen::Ref<Rows3<double>>, Eigen::Ref<Rows3<double>>);

}  // namespace marionette
