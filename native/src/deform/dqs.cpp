#include "marionette/deform/dqs.h"

#include "skin_kernel.h"

namespace marionette {

template <typename T>
void dqs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
         const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W, Eigen::Ref<Rows3<T>> U,
         Eigen::Ref<Rows3<T>> NU) {
  using namespace skin_detail;
  skin<T>(kDqs, bones_from_matrices<T>(M, kDqs, "dqs"), "dqs", V, N, W, nullptr, U, NU);
}

template <typename T>
void dqs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
         const Eigen::Ref<const DualQuatRows>& Q, const Eigen::Ref<const StretchRows>& S,
         const SkinInfluences& W, Eigen::Ref<Rows3<T>> U, Eigen::Ref<Rows3<T>> NU) {
  using namespace skin_detail;
  skin<T>(kDqs, bones_from_dual_quaternions<T>(Q, S, "dqs"), "dqs", V, N, W, nullptr, U, NU);
}

#define MARIONETTE_DQS_INSTANTIATE(T)                                                                              \
  template void dqs<T>(const Eigen::Ref<const Rows3<T>>&, const Eigen::Ref<const Rows3<T>>&,                \
                       const Eigen::Ref<const SkinTransforms>&, const SkinInfluences&, Eigen::Ref<Rows3<T>>,    \
                       Eigen::Ref<Rows3<T>>);                                                                  \
  template void dqs<T>(const Eigen::Ref<const Rows3<T>>&, const Eigen::Ref<const Rows3<T>>&,                \
                       const Eigen::Ref<const DualQuatRows>&, const Eigen::Ref<const StretchRows>&,                \
                       const SkinInfluences&, Eigen::Ref<Rows3<T>>, Eigen::Ref<Rows3<T>>);
MARIONETTE_DQS_INSTANTIATE(float)
MARIONETTE_DQS_INSTANTIATE(double)
#undef MARIONETTE_DQS_INSTANTIATE

}  // namespace marionette
