#include "marionette/deform/skin_influences.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette {
namespace {

void validate(const Eigen::Ref<const Eigen::VectorXi>& offsets, const Eigen::Ref<const Eigen::VectorXi>& bones,
              const Eigen::Ref<const Eigen::VectorXf>& weights, int bone_count) {
  require(bone_count >= 0, "skin_influences: bone_count must be >= 0, got " + std::to_string(bone_count));
  require(offsets.size() >= 1, "skin_influences: offsets needs #V+1 >= 1 entries");
  require(bones.size() == weights.size(), "skin_influences: " + std::to_string(bones.size()) + " bones but " +
                                              std::to_string(weights.size()) + " weights");
  require(offsets[0] == 0, "skin_influences: offsets[0] must be 0, got " + std::to_string(offsets[0]));
  const Eigen::Index n = offsets.size() - 1;
  require(offsets[n] == bones.size(), "skin_influences: offsets ends at " + std::to_string(offsets[n]) +
                                          ", expected #I = " + std::to_string(bones.size()));
  // Messages are built only on failure: these loops run over every influence.
  for (Eigen::Index v = 0; v < n; ++v)
    if (offsets[v + 1] < offsets[v])
      throw invalid_input("skin_influences: offsets decrease at vertex " + std::to_string(v));
  for (Eigen::Index i = 0; i < bones.size(); ++i) {
    if (bones[i] < 0 || bones[i] >= bone_count)
      throw invalid_input("skin_influences: bone index " + std::to_string(bones[i]) + " (influence " +
                          std::to_string(i) + ") is outside [0, " + std::to_string(bone_count) + ")");
    if (!std::isfinite(weights[i]))
      throw invalid_input("skin_influences: weight " + std::to_string(i) + " is NaN or infinite");
    if (weights[i] < 0) throw invalid_input("skin_influences: weight " + std::to_string(i) + " is negative");
  }
}

}  // namespace

SkinInfluences skin_influences(const Eigen::Ref<const Eigen::VectorXi>& offsets,
                               const Eigen::Ref<const Eigen::VectorXi>& bones,
                               const Eigen::Ref<const Eigen::VectorXf>& weights, int bone_count, bool normalize) {
  validate(offsets, bones, weights, bone_count);
  const Eigen::Index n = offsets.size() - 1;
  SkinInfluences out;
  out.bone_count_ = bone_count;
  out.normalized_ = normalize;
  out.offsets_.resize(n + 1);
  out.offsets_[0] = 0;
  // Pass 1: how many nonzero weights each vertex keeps (none if they sum to 0).
  for (Eigen::Index v = 0; v < n; ++v) {
    int kept = 0;
    for (int i = offsets[v]; i < offsets[v + 1]; ++i) kept += weights[i] > 0;
    out.offsets_[v + 1] = out.offsets_[v] + kept;
    out.max_influences_ = std::max(out.max_influences_, kept);
  }
  out.bones_.resize(out.offsets_[n]);
  out.weights_.resize(out.offsets_[n]);
  // Pass 2: copy, sort by decreasing weight (stable) and normalise.
  parallel_chunks(n, 4096, [&](Eigen::Index first, Eigen::Index last) {
    std::vector<std::pair<float, int>> row;
    for (Eigen::Index v = first; v < last; ++v) {
      row.clear();
      double total = 0;
      for (int i = offsets[v]; i < offsets[v + 1]; ++i)
        if (weights[i] > 0) {
          row.emplace_back(weights[i], bones[i]);
          total += weights[i];
        }
      std::stable_sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      const double scale = normalize ? 1.0 / total : 1.0;
      for (size_t k = 0; k < row.size(); ++k) {
        out.weights_[out.offsets_[v] + k] = static_cast<float>(row[k].first * scale);
        out.bones_[out.offsets_[v] + k] = row[k].second;
      }
    }
  });
  return out;
}

}  // namespace marionette
