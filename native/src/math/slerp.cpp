#include "marionette/math/slerp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "marionette/error.h"
#include "marionette/parallel.h"

// The row loop is written to vectorise: CMakeLists.txt compiles this file with
// -fno-math-errno (sqrt of sums of squares needs no errno branch),
// -fno-trapping-math (selects are if-converted) and -ffp-contract=off (no FMA
// contraction: every ISA clone and every broadcast pattern rounds alike, so
// results are the same bits on any x86-64 CPU). It is cloned for x86-64-v3
// (AVX2, FMA) and x86-64-v4 (AVX-512) beside the baseline, chosen at load time
// (an ifunc): the package still runs on any x86-64.

namespace marionette {

template <typename T>
using QuaternionRows = Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>;

namespace {

// Branch-free atan, sin and cos in double (Cephes' rational and minimax
// polynomials, within an ulp or two on the ranges used here) so that the loop
// below vectorises: libm's scalar calls cost more than the rest of slerp.

// atan(y / x) for 0 <= y <= x, x > 0: atan(r) directly for r <= 0.66, else
// pi/4 + atan((y - x) / (y + x)), with one division either way.
inline double atan_ratio(double y, double x) {
  const bool far = y > 0.66 * x;
  // Operands chosen first, arithmetic after: only selects in the loop, so it
  // if-converts (GCC will not speculate a division under -ftrapping-math).
  const double diff = y - x, sum = y + x;
  const double r = (far ? diff : y) / (far ? sum : x);
  const double z = r * r;
  const double p = ((((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                      7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z -
                    6.485021904942025371773e1);
  const double q = (((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                      4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z +
                    1.945506571482613964425e2);
  const double a = r + r * (z * p / q);
  // pi/4 split in two: its low part restores the bits the sum would drop.
  const double shifted = 7.853981633974483096157e-1 + (a + 3.061616997868382943065e-17);
  return far ? shifted : a;
}

// Beyond this |x| the three-part reduction by pi/2 loses digits: libm takes over.
constexpr double kReduceLimit = 1 << 20;

// sin x and cos x for |x| <= kReduceLimit (larger x give finite garbage, fixed by the caller).
inline void sin_cos(double x, double& sin_x, double& cos_x) {
  const double xc = std::min(std::max(x, -kReduceLimit), kReduceLimit);
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double n = (xc * 6.36619772367581343076e-1 + kRound) - kRound;  // nearest multiple of pi/2
  // pi/2 in three parts (Cephes' DP1..3 doubled): n * part1 is exact.
  const double r = ((xc - n * 1.57079625129699707031e0) - n * 7.54978941586159635335e-8) -
                   n * 5.39030285815811905290e-15;  // |r| <= pi/4
  const double z = r * r;
  const double s = r + r * z *
                           (((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                               2.75573136213857245213e-6) * z - 1.98412698295895385996e-4) * z +
                             8.33333333332211858878e-3) * z - 1.66666666666666307295e-1);
  const double c = 1.0 - 0.5 * z +
                   z * z *
                       (((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                           2.75573141792967388112e-7) * z + 2.48015872888517045348e-5) * z -
                         1.38888888888730564116e-3) * z + 4.16666666666665929218e-2);
  // The quadrant n mod 4, in doubles and with one comparison per select (no int
  // or combined-mask lanes in the loop).
  const double m = n - 4.0 * ((n * 0.25 + kRound) - kRound);  // in {-2, ..., 2}
  const double q = m < 0.0 ? m + 4.0 : m;                     // in {0, 1, 2, 3}
  const bool swap = std::abs(q - 2.0) == 1.0, neg_sin = q > 1.5, neg_cos = std::abs(q - 1.5) < 1.0;
  const double ss = swap ? c : s, cc = swap ? s : c;
  const double nss = -ss, ncc = -cc;
  sin_x = neg_sin ? nss : ss;
  cos_x = neg_cos ? ncc : cc;
}

// Rows per block: the per-row loop runs branch-free over a block, then the rare
// rows it could not finish (huge |u Omega|, rejected norms) are looked at.
constexpr std::ptrdiff_t kBlock = 256;

}  // namespace

template <typename T>
void require_unit_quaternions(const Eigen::Ref<const QuaternionRows<T>>& Q, const std::string& what) {
  // Messages are built only on failure: this runs once per input row.
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const auto q = Q.row(i);
    if (!q.allFinite())
      throw invalid_input(what + ": row " + std::to_string(i) + " contains NaN or infinite values");
    const double norm = q.template cast<double>().norm();
    if (std::abs(norm - 1.0) > unit_quaternion_tolerance)
      throw invalid_input(what + ": row " + std::to_string(i) + " is not a unit quaternion (norm " +
                          std::to_string(norm) + ", tolerance " + std::to_string(unit_quaternion_tolerance) +
                          ")");
  }
}

namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MARIONETTE_ISA_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define MARIONETTE_ISA_CLONES
#endif

// Rows [begin, end) of slerp into q; SA, SB, SU are the row strides of a, b and
// u (0 broadcasts a single row), compile-time so that the loop vectorises.
// Computed in double whatever T: the polynomials are double, and float inputs
// lose nothing to the angle then. Returns false if a norm is off (or NaN).
template <int SA, int SB, int SU, typename T>
MARIONETTE_ISA_CLONES bool slerp_rows(const T* a_data, const T* b_data, const T* u_data, T* q_data, std::ptrdiff_t begin,
                std::ptrdiff_t end) {
  // Below this angle lerp's weights equal slerp's to within one ulp.
  const double small = std::sqrt(std::numeric_limits<T>::epsilon());
  constexpr double tolerance = unit_quaternion_tolerance;
  // u W and the norms' deviations per row, looked at after the loop: it stays
  // free of branches and reductions (an in-order sum would not vectorise).
  double x[kBlock], da[kBlock], db[kBlock];
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    const T* pa = a_data + i * SA;
    const T* pb = b_data + i * SB;
    const double a0 = pa[0], a1 = pa[1], a2 = pa[2], a3 = pa[3];
    const double b0 = pb[0], b1 = pb[1], b2 = pb[2], b3 = pb[3];
    const double la = std::sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3);
    const double lb = std::sqrt(b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3);
    const double ia = 1.0 / la;
    // The shorter arc: b and -b are the same rotation.
    const double ib = (a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3 < 0.0 ? -1.0 : 1.0) / lb;
    const double p0 = a0 * ia, p1 = a1 * ia, p2 = a2 * ia, p3 = a3 * ia;
    const double q0 = b0 * ib, q1 = b1 * ib, q2 = b2 * ib, q3 = b3 * ib;
    // |a - b| = 2 sin(W/2) and |a + b| = 2 cos(W/2) give W, sin W and cos W accurately at any angle.
    const double d = std::sqrt((p0 - q0) * (p0 - q0) + (p1 - q1) * (p1 - q1) + (p2 - q2) * (p2 - q2) +
                               (p3 - q3) * (p3 - q3));
    const double s = std::sqrt((p0 + q0) * (p0 + q0) + (p1 + q1) * (p1 + q1) + (p2 + q2) * (p2 + q2) +
                               (p3 + q3) * (p3 + q3));
    const double omega = 2.0 * atan_ratio(d, s);
    const double u = u_data[i * SU];
    const double ux = u * omega;
    double sin_u, cos_u;
    sin_cos(ux, sin_u, cos_u);
    const bool lerp = !(omega > small);
    const double ds = d * s * 0.5, cos_omega = (s - d) * (s + d) * 0.25;
    const double sin_omega = lerp ? 1.0 : ds;
    const double wb_slerp = sin_u / sin_omega;
    const double wa_slerp = cos_u - cos_omega * wb_slerp, wa_lerp = 1.0 - u;  // sin((1-u) W) / sin W
    const double wb = lerp ? u : wb_slerp;
    const double wa = lerp ? wa_lerp : wa_slerp;
    const double fa = wa * ia, fb = wb * ib;
    T* out = q_data + i * 4;
    out[0] = static_cast<T>(fa * a0 + fb * b0);
    out[1] = static_cast<T>(fa * a1 + fb * b1);
    out[2] = static_cast<T>(fa * a2 + fb * b2);
    out[3] = static_cast<T>(fa * a3 + fb * b3);
    x[i - begin] = ux;
    da[i - begin] = std::abs(la - 1.0);
    db[i - begin] = std::abs(lb - 1.0);
  }
  // Rows whose u W is beyond the polynomial reduction (u far outside [0, 1]): again with libm.
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    if (!(da[i - begin] <= tolerance && db[i - begin] <= tolerance)) return false;  // also NaN
    if (!(std::abs(x[i - begin]) > kReduceLimit)) continue;
    Eigen::Matrix<double, 1, 4> a, b;
    for (int c = 0; c < 4; ++c) a[c] = a_data[i * SA + c], b[c] = b_data[i * SB + c];
    a.normalize();
    b.normalize();
    if (a.dot(b) < 0.0) b = -b;
    const double d = (a - b).norm(), s = (a + b).norm(), omega = 2.0 * std::atan2(d, s);
    if (!(omega > small)) continue;  // lerp's weights, already right
    const double ux = static_cast<double>(u_data[i * SU]) * omega;
    const double wb = std::sin(ux) / (d * s * 0.5);
    const double wa = std::cos(ux) - (s - d) * (s + d) * 0.25 * wb;
    for (int c = 0; c < 4; ++c) q_data[i * 4 + c] = static_cast<T>(wa * a[c] + wb * b[c]);
  }
  return true;
}

}  // namespace

template <typename T>
void slerp(const Eigen::Ref<const QuaternionRows<T>>& A, const Eigen::Ref<const QuaternionRows<T>>& B,
           const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& U, Eigen::Ref<QuaternionRows<T>> Q) {
  const Eigen::Index n = Q.rows();
  auto fits = [n](Eigen::Index rows) { return rows == n || rows == 1; };
  require(fits(A.rows()) && fits(B.rows()) && fits(U.rows()),
          "slerp: a, b and u must have " + std::to_string(n) + " rows or a single one (got " +
              std::to_string(A.rows()) + ", " + std::to_string(B.rows()) + ", " + std::to_string(U.rows()) +
              ")");
  require(U.allFinite(), "slerp: u contains NaN or infinite values");
  if (n == 0) return;
  // The kernel reads and writes packed rows; strided views (rare) go through a copy.
  const bool packed = (A.rows() == 1 || A.outerStride() == 4) && (B.rows() == 1 || B.outerStride() == 4) &&
                      (U.rows() == 1 || U.innerStride() == 1) && Q.outerStride() == 4;
  if (!packed) {
    const QuaternionRows<T> a = A, b = B;
    const Eigen::Matrix<T, Eigen::Dynamic, 1> u = U;
    QuaternionRows<T> q(n, 4);
    slerp<T>(a, b, u, q);
    Q = q;
    return;
  }
  using Rows = bool (*)(const T*, const T*, const T*, T*, std::ptrdiff_t, std::ptrdiff_t);
  static constexpr Rows kernels[8] = {slerp_rows<4, 4, 1, T>, slerp_rows<4, 4, 0, T>, slerp_rows<4, 0, 1, T>,
                                      slerp_rows<4, 0, 0, T>, slerp_rows<0, 4, 1, T>, slerp_rows<0, 4, 0, T>,
                                      slerp_rows<0, 0, 1, T>, slerp_rows<0, 0, 0, T>};
  const Rows rows = kernels[(A.rows() == 1) * 4 + (B.rows() == 1) * 2 + (U.rows() == 1)];
  const T *a = A.data(), *b = B.data(), *u = U.data();
  T* q = Q.data();
  // Blocks go to TBB only for large batches: below this one core finishes
  // before a second joins (measured with bench_interpolation's rows).
  constexpr std::ptrdiff_t kSerialBelow = 65536;
  const std::ptrdiff_t blocks = (n + kBlock - 1) / kBlock;
  const std::ptrdiff_t bad = parallel_first_failure(
      blocks, kSerialBelow / kBlock,
      [&](std::ptrdiff_t k) { return rows(a, b, u, q, k * kBlock, std::min<std::ptrdiff_t>(n, (k + 1) * kBlock)); },
      16);
  if (bad >= 0) {
    require_unit_quaternions<T>(A, "slerp: a");
    require_unit_quaternions<T>(B, "slerp: b");
    throw invalid_input("slerp: a or b is not a unit quaternion");  // a borderline norm, rounded apart
  }
}

#define MARIONETTE_INSTANTIATE(T)                                                                            \
  template void require_unit_quaternions<T>(const Eigen::Ref<const QuaternionRows<T>>&, const std::string&); \
  template void slerp<T>(                                                                                    \
      const Eigen::Ref<const QuaternionRows<T>>&, const Eigen::Ref<const QuaternionRows<T>>&,                \
      const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>&, Eigen::Ref<QuaternionRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE
#undef MARIONETTE_ISA_CLONES

}  // namespace marionette
