#include "marionette/deform/ffd.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "marionette/math/bernstein.h"
#include "marionette/error.h"
#include "marionette/parallel.h"
#include "../first_nonfinite.h"

namespace marionette {
namespace {

using marionette::bernstein_basis;
constexpr int kMaxPoints = bernstein_max_degree + 1;

// What the per-vertex work needs, in the accumulation precision A.
template <typename A>
struct Lattice {
  int points[3];
  A to_box[3][4];   // mesh space -> normalised box coordinates x (3 by 4 affine)
  A extent[3];      // grid_max - grid_min, to measure distances in lattice units
  A inv_falloff;    // 1 / falloff, or 0 for no falloff
  FfdOutside outside;
  std::vector<A> disp;  // #P by 3 displacements A^-1 (P - G) in mesh space, u fastest
};

template <typename A>
Lattice<A> prepare(const Eigen::Matrix4d& M, const Eigen::Array3i& points,
                   const Eigen::Ref<const Rows3<double>>& P, const Eigen::Vector3d& grid_min,
                   const Eigen::Vector3d& grid_max, FfdOutside outside, double falloff) {
  Lattice<A> L;
  const Eigen::Matrix3d lin = M.topLeftCorner<3, 3>();
  const Eigen::Matrix3d lin_inv = lin.inverse();
  const Eigen::Vector3d extent = grid_max - grid_min;
  for (int a = 0; a < 3; ++a) {
    L.points[a] = points[a];
    L.extent[a] = static_cast<A>(extent[a]);
    for (int b = 0; b < 3; ++b) L.to_box[a][b] = static_cast<A>(lin(a, b) / extent[a]);
    L.to_box[a][3] = static_cast<A>((M(a, 3) - grid_min[a]) / extent[a]);
  }
  L.inv_falloff = falloff > 0 ? static_cast<A>(1.0 / falloff) : A(0);
  L.outside = outside;
  L.disp.resize(static_cast<size_t>(P.rows()) * 3);
  const Eigen::Vector3d step = extent.array() / (points - 1).cast<double>();
  Eigen::Index p = 0;
  for (int k = 0; k < points[2]; ++k)
    for (int j = 0; j < points[1]; ++j)
      for (int i = 0; i < points[0]; ++i, ++p) {
        const Eigen::Vector3d rest = grid_min + Eigen::Vector3d(i, j, k).cwiseProduct(step);
        const Eigen::Vector3d d = lin_inv * (P.row(p).transpose() - rest);
        for (int c = 0; c < 3; ++c) L.disp[3 * p + c] = static_cast<A>(d[c]);
      }
  return L;
}

// The kernel three times: for baseline x86-64 (SSE2), for AVX2+FMA and for
// AVX-512, chosen at run time, so the shipped module is portable yet uses the
// wide units where present. AVX-512's 32 registers hold a whole tricubic step
// without spilling: on this machine's Zen 4 cores (whose 512-bit units are
// 256 bits wide) 10k vertices took 65 us on one core against 104 us for AVX2.
namespace portable {
constexpr int kVecBytes = 16;
#include "ffd_kernel.inl"
}
#if defined(__GNUC__) && defined(__x86_64__)
#define MARIONETTE_FFD_X86 1
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace avx2 {
constexpr int kVecBytes = 32;
#include "ffd_kernel.inl"
}
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx2,fma")
namespace avx512 {
constexpr int kVecBytes = 64;
#include "ffd_kernel.inl"
}
#pragma GCC pop_options
#endif

enum class Isa { portable, avx2, avx512 };

// The kernel this CPU runs: the widest it has, capped by MARIONETTE_KERNEL_ISA
// ("portable" or "avx2"; the tests use it to cover every path; "avx512" or unset:
// the widest). Read on every call, so the path ffd_isa() reports is the one run.
Isa chosen_isa() {
#ifdef MARIONETTE_FFD_X86
  const char* cap = std::getenv("MARIONETTE_KERNEL_ISA");
  const std::string limit = cap ? cap : "";
  if (limit == "portable") return Isa::portable;
  if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))) return Isa::portable;
  if (limit != "avx2" && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl")) return Isa::avx512;
  return Isa::avx2;
#else
  return Isa::portable;
#endif
}

template <typename A, typename T>
auto range_for(Isa isa) {
#ifdef MARIONETTE_FFD_X86
  if (isa == Isa::avx512) return &avx512::deform_range<A, T>;
  if (isa == Isa::avx2) return &avx2::deform_range<A, T>;
#endif
  (void)isa;
  return &portable::deform_range<A, T>;
}

template <typename A, typename T>
void run(const Lattice<A>& L, const Eigen::Ref<const Rows3<T>>& V, Eigen::Ref<Rows3<T>> out) {
  const auto range = range_for<A, T>(chosen_isa());
  // Chunks of 512 vertices (a multiple of every step width): enough to amortise
  // the call, fine enough to balance the threads.
  constexpr Eigen::Index chunk = 512;
  const Eigen::Index n = V.rows(), chunks = (n + chunk - 1) / chunk;
  const Eigen::Index vs = V.outerStride(), os = out.outerStride();
  const T* v = V.data();
  T* o = out.data();
  parallel_for(chunks, (kDeformParallelMin + chunk - 1) / chunk, [&](Eigen::Index c) {
    const Eigen::Index first = c * chunk;
    range(L, v + first * vs, vs, o + first * os, os, std::min(chunk, n - first));
  }, 1);
}

void validate(Eigen::Index rows, Eigen::Index out_rows, const Eigen::Matrix4d& M,
              const Eigen::Array3i& points, const Eigen::Ref<const Rows3<double>>& P,
              const Eigen::Vector3d& grid_min, const Eigen::Vector3d& grid_max, double falloff) {
  require(out_rows == rows, "ffd: out has " + std::to_string(out_rows) + " rows, V has " +
                                std::to_string(rows));
  require((points >= 2).all() && (points <= kMaxPoints).all(),
          "ffd: points per axis must be in 2..64, got (" + std::to_string(points[0]) + ", " +
              std::to_string(points[1]) + ", " + std::to_string(points[2]) + ")");
  const Eigen::Index want = Eigen::Index(points[0]) * points[1] * points[2];
  require(P.rows() == want, "ffd: expected " + std::to_string(want) + " control points for " +
                                std::to_string(points[0]) + "x" + std::to_string(points[1]) +
                                "x" + std::to_string(points[2]) + ", got " +
                                std::to_string(P.rows()));
  require(P.allFinite(), "ffd: control points contain NaN or infinite values");
  require(grid_min.allFinite() && grid_max.allFinite(), "ffd: grid bounds must be finite");
  require((grid_max.array() > grid_min.array()).all(),
          "ffd: grid_max must exceed grid_min on every axis");
  require(M.allFinite(), "ffd: matrix contains NaN or infinite values");
  require(M.row(3).head<3>().cwiseAbs().maxCoeff() <= 1e-6 && std::abs(M(3, 3) - 1) <= 1e-6,
          "ffd: matrix must be affine (bottom row (0, 0, 0, 1))");
  const Eigen::Vector3d sigma = M.topLeftCorner<3, 3>().jacobiSvd().singularValues();
  require(sigma[2] > 1e-12 * sigma[0], "ffd: matrix is singular (its 3x3 part is not invertible)");
  require(std::isfinite(falloff) && falloff >= 0, "ffd: falloff must be finite and >= 0");
}

// In-place (same rows) is fine, as each step reads its rows before writing them;
// any other overlap would read rows already overwritten.
template <typename T>
void require_no_partial_overlap(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<Rows3<T>>& out) {
  if (V.rows() == 0 || (V.data() == out.data() && V.outerStride() == out.outerStride())) return;
  const auto begin = [](const T* p) { return reinterpret_cast<std::uintptr_t>(p); };
  const auto end = [&](const T* p, Eigen::Index stride) {
    return begin(p + (V.rows() - 1) * stride + 3);
  };
  require(end(V.data(), V.outerStride()) <= begin(out.data()) ||
              end(out.data(), out.outerStride()) <= begin(V.data()),
          "ffd: out overlaps V without being V itself");
}

}  // namespace

template <typename T>
void ffd(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Matrix4d& M,
         const Eigen::Array3i& points, const Eigen::Ref<const Rows3<double>>& P,
         const Eigen::Vector3d& grid_min, const Eigen::Vector3d& grid_max, FfdOutside outside,
         double falloff, Eigen::Ref<Rows3<T>> out) {
  validate(V.rows(), out.rows(), M, points, P, grid_min, grid_max, falloff);
  require_no_partial_overlap<T>(V, out);
  // Before any row is written, so a bad V leaves out (which may be V) untouched.
  detail::require_finite_rows(V, "ffd", "V");
  // float32 accumulation is accurate enough for low degrees and twice as wide in SIMD.
  if constexpr (std::is_same_v<T, float>) {
    if (points.maxCoeff() <= 8) {
      run(prepare<float>(M, points, P, grid_min, grid_max, outside, falloff), V, out);
      return;
    }
  }
  run(prepare<double>(M, points, P, grid_min, grid_max, outside, falloff), V, out);
}

const char* ffd_isa() {
  switch (chosen_isa()) {
    case Isa::avx512: return "avx512";
    case Isa::avx2: return "avx2";
    default: return "portable";
  }
}

template void ffd<float>(const Eigen::Ref<const Rows3<float>>&, const Eigen::Matrix4d&,
                         const Eigen::Array3i&, const Eigen::Ref<const Rows3<double>>&,
                         const Eigen::Vector3d&, const Eigen::Vector3d&, FfdOutside, double,
                         Eigen::Ref<Rows3<float>>);
template void ffd<double>(const Eigen::Ref<const Rows3<double>>&, const Eigen::Matrix4d&,
                          const Eigen::Array3i&, const Eigen::Ref<const Rows3<double>>&,
                          const Eigen::Vector3d&, const Eigen::Vector3d&, FfdOutside, double,
                          Eigen::Ref<Rows3<double>>);

}  // namespace marionette
