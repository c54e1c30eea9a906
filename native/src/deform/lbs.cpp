#include "marionette/deform/lbs.h"

#include "skin_kernel.h"

namespace marionette {

template <typename T>
void lbs(const Eigen::Ref<const SkinRows<T>>& V, const Eigen::Ref<const SkinRows<T>>& N,
         const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W, Eigen::Ref<SkinRows<T>> U,
         Eigen::Ref<SkinRows<T>> NU) {
  using namespace skin_detail;
  skin<T>(kLbs, bones_from_matrices<T>(M, kLbs, "lbs"), "lbs", V, N, W, nullptr, U, NU);
}

template void lbs<float>(const Eigen::Ref<const SkinRows<float>>&, const Eigen::Ref<const SkinRows<float>>&,
                         const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&, Eigen::Ref<SkinRows<float>>,
                         Eigen::Ref<SkinRows<float>>);
template void lbs<double>(const Eigen::Ref<const SkinRows<double>>&, const Eigen::Ref<const SkinRows<double>>&,
                          const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&,
                          Eigen::Ref<SkinRows<double>>, Eigen::Ref<SkinRows<double>>);

}  // namespace marionette
