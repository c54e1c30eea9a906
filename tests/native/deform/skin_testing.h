#pragma once
// Shared by the skinning tests: random poses and influence tables, a two-bone
// cylinder, and reference LBS / DQS written independently of the kernels (per
// influence 4x4 products; Eigen::Quaternion algebra, the translation read off
// 2 qe q0*, and the polar decomposition from the eigenvectors of A^T A).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "marionette/deform/skin_influences.h"

namespace skin_testing {

using marionette::SkinInfluences;
using marionette::Rows3;
using marionette::SkinTransforms;
using Mat4 = Eigen::Matrix4d;
using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

inline double uniform(std::mt19937& gen, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(gen);
}

inline Eigen::Quaterniond random_rotation(std::mt19937& gen) {
  std::normal_distribution<double> normal;
  return Eigen::Quaterniond(normal(gen), normal(gen), normal(gen), normal(gen)).normalized();
}

inline Mat4 rigid(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

inline Mat4 random_rigid(std::mt19937& gen, double reach = 2) {
  return rigid(random_rotation(gen), Eigen::Vector3d(uniform(gen, -reach, reach), uniform(gen, -reach, reach),
                                                     uniform(gen, -reach, reach)));
}

// A rigid map with non-uniform scale (0.3..3, or `tiny` on one axis) and shear.
inline Mat4 random_affine(std::mt19937& gen, double tiny = 0) {
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = uniform(gen, -0.4, 0.4);
  shear(2, 0) = uniform(gen, -0.4, 0.4);
  Eigen::Vector3d scale(uniform(gen, 0.3, 3), uniform(gen, 0.3, 3), uniform(gen, 0.3, 3));
  if (tiny > 0) scale[2] = tiny;
  Mat4 m = random_rigid(gen);
  m.topLeftCorner<3, 3>() = m.topLeftCorner<3, 3>() * shear * scale.asDiagonal();
  return m;
}

inline SkinTransforms to_rows(const std::vector<Mat4>& mats) {
  SkinTransforms M(static_cast<Eigen::Index>(mats.size()), 16);
  for (size_t b = 0; b < mats.size(); ++b) Eigen::Map<RowMat4>(M.row(b).data()) = mats[b];
  return M;
}

inline Mat4 matrix(const SkinTransforms& M, Eigen::Index b) { return Eigen::Map<const RowMat4>(M.row(b).data()); }

// Raw CSR arrays, before skin_influences().
struct RawInfluences {
  Eigen::VectorXi offsets, bones;
  Eigen::VectorXf weights;
  SkinInfluences build(int bone_count, bool normalize = true) const {
    return marionette::skin_influences(offsets, bones, weights, bone_count, normalize);
  }
};

inline RawInfluences from_rows(const std::vector<std::vector<std::pair<int, float>>>& rows) {
  RawInfluences r;
  r.offsets.resize(static_cast<Eigen::Index>(rows.size()) + 1);
  r.offsets[0] = 0;
  std::vector<int> bones;
  std::vector<float> weights;
  for (size_t v = 0; v < rows.size(); ++v) {
    for (const auto& [b, w] : rows[v]) {
      bones.push_back(b);
      weights.push_back(w);
    }
    r.offsets[v + 1] = static_cast<int>(bones.size());
  }
  r.bones = Eigen::Map<Eigen::VectorXi>(bones.data(), bones.size());
  r.weights = Eigen::Map<Eigen::VectorXf>(weights.data(), weights.size());
  return r;
}

// n vertices, each with 1..max_k influences on distinct random bones, weights in (0.01, 1].
inline RawInfluences random_influences(std::mt19937& gen, Eigen::Index n, int bone_count, int max_k) {
  std::vector<std::vector<std::pair<int, float>>> rows(n);
  std::vector<int> all(bone_count);
  for (int b = 0; b < bone_count; ++b) all[b] = b;
  for (auto& row : rows) {
    std::shuffle(all.begin(), all.end(), gen);
    const int k = std::uniform_int_distribution<int>(1, std::min(max_k, bone_count))(gen);
    for (int i = 0; i < k; ++i) row.emplace_back(all[i], static_cast<float>(uniform(gen, 0.01, 1)));
  }
  return from_rows(rows);
}

template <typename T>
Rows3<T> random_points(std::mt19937& gen, Eigen::Index n, double reach = 2) {
  Rows3<T> V(n, 3);
  for (Eigen::Index r = 0; r < n; ++r)
    for (int c = 0; c < 3; ++c) V(r, c) = static_cast<T>(uniform(gen, -reach, reach));
  return V;
}

template <typename T>
Rows3<T> random_normals(std::mt19937& gen, Eigen::Index n) {
  Rows3<T> N = random_points<double>(gen, n, 1).rowwise().normalized().cast<T>();
  return N;
}

// A cylinder of radius r along x in [0, length], rings x segments vertices, and
// two bones: bone 0 owns x < length/4, bone 1 owns x > 3 length/4, with a smooth
// hand-over between (weight of bone 1 = smoothstep).
struct Cylinder {
  Rows3<double> V;
  RawInfluences raw;
  double radius, length;
};

inline Cylinder cylinder(double radius, double length, int rings, int segments) {
  Cylinder c{Rows3<double>(rings * segments, 3), {}, radius, length};
  std::vector<std::vector<std::pair<int, float>>> rows;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < rings; ++i) {
    const double x = length * i / (rings - 1);
    const double s = std::clamp((x / length - 0.25) / 0.5, 0.0, 1.0);
    const float w1 = static_cast<float>(s * s * (3 - 2 * s));
    for (int j = 0; j < segments; ++j) {
      const double a = 2 * pi * j / segments;
      c.V.row(i * segments + j) << x, radius * std::cos(a), radius * std::sin(a);
      std::vector<std::pair<int, float>> row;
      if (w1 < 1) row.emplace_back(0, 1 - w1);
      if (w1 > 0) row.emplace_back(1, w1);
      rows.push_back(row);
    }
  }
  c.raw = from_rows(rows);
  return c;
}

// Row v of X as a float64 column vector.
template <typename T>
Eigen::Vector3d row3(const Rows3<T>& X, Eigen::Index v) {
  return X.row(v).template cast<double>().transpose();
}

// The typed fixture of the kernel suites: tol() is the tolerance for positions
// of magnitude ~1..5, float32 or float64 rounding.
template <typename T>
struct KernelTest : ::testing::Test {
  static double tol() { return std::is_same_v<T, float> ? 2e-5 : 1e-12; }
};
using Scalars = ::testing::Types<float, double>;

// skin(V, M, W, U) into a new U.
template <typename T, typename Skin>
Rows3<T> skinned(Skin skin, const Rows3<T>& V, const SkinTransforms& M, const SkinInfluences& W) {
  Rows3<T> U(V.rows(), 3);
  skin(V, M, W, U);
  return U;
}

template <typename T>
double max_error(const Rows3<T>& U, const Rows3<double>& want) {
  return U.rows() ? (U.template cast<double>() - want).cwiseAbs().maxCoeff() : 0.0;
}

// Every row of V through the affine map m.
template <typename T>
Rows3<double> mapped(const Rows3<T>& V, const Mat4& m) {
  return (V.template cast<double>().rowwise().homogeneous() * m.transpose()).template leftCols<3>();
}

// Under random rigid bones, each vertex with a single influence keeps its
// distance to a point fixed in that bone. skin(V, M, W, U) is lbs or dqs.
template <typename T, typename Skin>
void expect_single_bone_distances_kept(Skin skin, unsigned seed, double tol) {
  std::mt19937 gen(seed);
  std::vector<Mat4> mats;
  for (int b = 0; b < 6; ++b) mats.push_back(random_rigid(gen));
  const SkinInfluences W = random_influences(gen, 400, 6, 6).build(6);
  const Rows3<T> V = random_points<T>(gen, 400);
  Rows3<T> U(400, 3);
  skin(V, to_rows(mats), W, U);
  const Eigen::Vector3d head(-0.4, 0.1, 0.7);
  int checked = 0;
  for (Eigen::Index v = 0; v < 400; ++v) {
    if (W.offsets()[v + 1] - W.offsets()[v] != 1) continue;
    const Mat4& m = mats[W.bones()[W.offsets()[v]]];
    const double rest = (row3<T>(V, v) - head).norm();
    const double posed = (row3<T>(U, v) - (m * head.homogeneous()).head<3>()).norm();
    EXPECT_NEAR(posed, rest, tol);
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

// ---- references -------------------------------------------------------------

// sum_i w_i (M_i [v; 1]) / sum_i w_i, from the table's (normalised) weights.
inline Eigen::Vector3d reference_lbs(const SkinInfluences& W, const SkinTransforms& M, Eigen::Index v,
                                     const Eigen::Vector3d& x) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (int i = W.offsets()[v]; i < W.offsets()[v + 1]; ++i)
    sum += double(W.weights()[i]) * (matrix(M, W.bones()[i]) * x.homogeneous());
  // sum[3] is the sum of the weights, 1 up to their float32 rounding.
  return W.offsets()[v] == W.offsets()[v + 1] ? x : Eigen::Vector3d(sum.head<3>() / sum[3]);
}

// The polar decomposition A = R S by another road: S = sqrt(A^T A) from its
// eigenvectors, R = A S^-1 (A well conditioned, det A > 0).
inline void reference_polar(const Eigen::Matrix3d& A, Eigen::Matrix3d& R, Eigen::Matrix3d& S) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A.transpose() * A);
  S = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  R = A * S.inverse();
}

// DQS with Eigen::Quaternion: each bone's rigid part as (q, qe = 1/2 t q), signs
// against the largest-weight bone (found here, not taken from the table order),
// the blend normalised, the point moved by R(q) x + 2 (qe q*).vec(), after the
// weighted mean of the stretches. `stretch` false takes the bones as rigid (R = A).
inline Eigen::Vector3d reference_dqs(const SkinInfluences& W, const SkinTransforms& M, Eigen::Index v,
                                     const Eigen::Vector3d& x, bool stretch) {
  const int begin = W.offsets()[v], end = W.offsets()[v + 1];
  if (begin == end) return x;
  int pivot = begin;
  for (int i = begin; i < end; ++i)
    if (W.weights()[i] > W.weights()[pivot]) pivot = i;
  Eigen::Quaterniond qp;
  Eigen::Vector4d real = Eigen::Vector4d::Zero(), dual = Eigen::Vector4d::Zero();
  Eigen::Matrix3d S_sum = Eigen::Matrix3d::Zero();
  double total = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int i = begin; i < end; ++i) {
      if ((pass == 0) != (i == pivot)) continue;  // the pivot first
      const Mat4 m = matrix(M, W.bones()[i]);
      Eigen::Matrix3d R = m.topLeftCorner<3, 3>(), S = Eigen::Matrix3d::Identity();
      if (stretch) reference_polar(m.topLeftCorner<3, 3>(), R, S);
      const Eigen::Quaterniond q(R);
      const Eigen::Vector3d t = m.topRightCorner<3, 1>();
      const Eigen::Quaterniond qe = Eigen::Quaterniond(0, t.x(), t.y(), t.z()) * q;
      if (pass == 0) qp = q;
      const double w = W.weights()[i] * (q.coeffs().dot(qp.coeffs()) < 0 ? -1.0 : 1.0);
      real += w * q.coeffs();
      dual += 0.5 * w * qe.coeffs();
      S_sum += W.weights()[i] * S;
      total += W.weights()[i];
    }
  const double len = real.norm();
  const Eigen::Quaterniond q(Eigen::Vector4d(real / len)), qe(Eigen::Vector4d(dual / len));
  const Eigen::Vector3d t = 2 * (qe * q.conjugate()).vec();
  return q.toRotationMatrix() * (S_sum / total * x) + t;
}

}  // namespace skin_testing
