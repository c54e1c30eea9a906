// FFD kernel against closed forms (identity, affine precision, corner
// interpolation, the falloff profile) and against an independent long-double
// reference: the classic Sederberg-Parry sum sum_ijk P_ijk B_i B_j B_k with the
// basis from the de Casteljau triangle, evaluated term by term, with the
// outside modes re-derived from their documentation. Every instruction-set path
// (AVX-512, AVX2 and baseline, via MARIONETTE_KERNEL_ISA) are checked.
#include "../math/bernstein_reference.h"
#include "marionette/deform/ffd.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "marionette/error.h"

namespace {

using marionette::FfdOutside;
using marionette::Rows3;
using LD = long double;
using Vec3L = Eigen::Matrix<LD, 3, 1>;
using Mat4L = Eigen::Matrix<LD, 4, 4>;

constexpr FfdOutside kModes[] = {FfdOutside::unaffected, FfdOutside::clamped,
                                 FfdOutside::extrapolated};

struct Lattice {
  Eigen::Matrix4d M;  // mesh -> lattice local
  Eigen::Array3i points;
  Eigen::Vector3d lo, hi;
  Rows3<double> P;
  Eigen::Vector3d extent() const { return hi - lo; }
};

double uniform(std::mt19937& gen, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(gen);
}

// Rotation, non-uniform scale, a little shear and a translation.
Eigen::Matrix4d random_affine(std::mt19937& gen) {
  const Eigen::Quaterniond r = Eigen::Quaterniond(uniform(gen, -1, 1), uniform(gen, -1, 1),
                                                  uniform(gen, -1, 1), uniform(gen, -1, 1))
                                   .normalized();
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = uniform(gen, -0.3, 0.3);
  const Eigen::Vector3d scale(uniform(gen, 0.3, 3), uniform(gen, 0.3, 3), uniform(gen, 0.3, 3));
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = r.toRotationMatrix() * shear * scale.asDiagonal();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(uniform(gen, -2, 2), uniform(gen, -2, 2), uniform(gen, -2, 2));
  return m;
}

// The rest grid (u fastest), optionally jittered by up to `jitter` of a cell.
Lattice make_lattice(std::mt19937& gen, Eigen::Array3i points, double jitter) {
  Lattice L;
  L.M = random_affine(gen);
  L.points = points;
  L.lo = Eigen::Vector3d(uniform(gen, -1, 0), uniform(gen, -1, 0), uniform(gen, -1, 0));
  L.hi = L.lo + Eigen::Vector3d(uniform(gen, 0.5, 2), uniform(gen, 0.5, 2), uniform(gen, 0.5, 2));
  L.P.resize(points.prod(), 3);
  const Eigen::Vector3d cell = L.extent().array() / (points - 1).cast<double>();
  for (int k = 0, p = 0; k < points[2]; ++k)
    for (int j = 0; j < points[1]; ++j)
      for (int i = 0; i < points[0]; ++i, ++p)
        for (int a = 0; a < 3; ++a)
          L.P(p, a) = L.lo[a] + (a == 0 ? i : a == 1 ? j : k) * cell[a] +
                      jitter * cell[a] * uniform(gen, -1, 1);
  return L;
}

// Mesh-space vertices at random normalised box coordinates in [a, b]^3.
Rows3<double> vertices(std::mt19937& gen, const Lattice& L, int n, double a, double b) {
  const Eigen::Matrix4d inv = L.M.inverse();
  Rows3<double> V(n, 3);
  for (int r = 0; r < n; ++r) {
    const Eigen::Vector3d x(uniform(gen, a, b), uniform(gen, a, b), uniform(gen, a, b));
    const Eigen::Vector3d q = L.lo + x.cwiseProduct(L.extent());
    V.row(r) = (inv * q.homogeneous()).head<3>().transpose();
  }
  return V;
}


// The documented semantics, in long double, one vertex at a time.
Eigen::Vector3d reference(const Lattice& L, const Eigen::Vector3d& v, FfdOutside mode, double falloff) {
  const Mat4L M = L.M.cast<LD>(), Minv = M.inverse();
  const Vec3L vl = v.cast<LD>(), lo = L.lo.cast<LD>(), ext = L.extent().cast<LD>();
  const Vec3L q = (M * vl.homogeneous()).head<3>();
  const Vec3L x = (q - lo).cwiseQuotient(ext);
  const Vec3L c = x.cwiseMax(LD(0)).cwiseMin(LD(1));
  const LD dist = (x - c).cwiseProduct(ext).norm();
  LD w = 1;
  if (mode == FfdOutside::unaffected) {
    if (x != c) return v;
  } else if (falloff > 0) {
    const LD t = std::min(dist / falloff, LD(1));
    w = 1 - t * t * (3 - 2 * t);  // 1 - smoothstep
  }
  if (w == 0) return v;
  const Vec3L at = mode == FfdOutside::extrapolated ? x : c;
  const auto bu = triangle_basis(L.points[0] - 1, at[0]), bv = triangle_basis(L.points[1] - 1, at[1]),
             bw = triangle_basis(L.points[2] - 1, at[2]);
  Vec3L X = Vec3L::Zero();
  for (int k = 0, p = 0; k < L.points[2]; ++k)
    for (int j = 0; j < L.points[1]; ++j)
      for (int i = 0; i < L.points[0]; ++i, ++p)
        X += bu[i] * bv[j] * bw[k] * L.P.row(p).transpose().cast<LD>();
  Vec3L out;
  if (at == x) {  // the classic FFD mapped back: M^-1 X(x)
    out = vl + w * ((Minv * X.homogeneous()).head<3>() - vl);
  } else {  // the displacement at the closest box point, taken to mesh space
    const Vec3L rest = lo + at.cwiseProduct(ext);
    out = vl + w * Minv.topLeftCorner<3, 3>() * (X - rest);
  }
  return out.cast<double>();
}

template <typename T>
Rows3<double> deform(const Lattice& L, const Rows3<double>& V, FfdOutside mode, double falloff) {
  const Rows3<T> Vt = V.cast<T>();
  Rows3<T> out(V.rows(), 3);
  marionette::ffd<T>(Vt, L.M, L.points, L.P, L.lo, L.hi, mode, falloff, out);
  return out.template cast<double>();
}

// The widest path this CPU has, from the kernel's own /proc/cpuinfo flags (not
// from the compiler's builtins the kernel dispatches with).
std::string widest_cpu_path() {
  std::ifstream info("/proc/cpuinfo");
  std::string line;
  while (std::getline(info, line)) {
    if (line.rfind("flags", 0) != 0) continue;
    std::istringstream words(line.substr(line.find(':') + 1));
    std::set<std::string> flags{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    const bool avx2 = flags.count("avx2") && flags.count("fma");
    if (avx2 && flags.count("avx512f") && flags.count("avx512vl")) return "avx512";
    return avx2 ? "avx2" : "portable";
  }
  return "portable";
}

// Run `body` on every kernel path: the widest the CPU has (AVX-512 where present),
// AVX2 and the baseline, checking each time that the path asked for is the one
// that runs (ffd_isa() is what ffd() dispatches on).
void on_every_path(const std::function<void(const char*)>& body) {
  const std::string widest = widest_cpu_path();
  unsetenv("MARIONETTE_KERNEL_ISA");
  ASSERT_EQ(marionette::ffd_isa(), widest) << "the widest path of this CPU did not run";
  body("widest path");
  setenv("MARIONETTE_KERNEL_ISA", "avx2", 1);
  ASSERT_EQ(marionette::ffd_isa(), std::string(widest == "portable" ? "portable" : "avx2"));
  body("avx2 path");
  setenv("MARIONETTE_KERNEL_ISA", "portable", 1);
  ASSERT_STREQ(marionette::ffd_isa(), "portable");
  body("baseline path");
  unsetenv("MARIONETTE_KERNEL_ISA");
}

TEST(ffd, reports_the_kernel_path_that_runs) {
  const std::string widest = widest_cpu_path();
  std::printf("ffd kernel path on this CPU: %s (widest it has: %s)\n", marionette::ffd_isa(), widest.c_str());
  RecordProperty("ffd_isa", marionette::ffd_isa());
  setenv("MARIONETTE_KERNEL_ISA", "avx512", 1);  // asking for AVX-512 gets it where the CPU has it
  EXPECT_EQ(marionette::ffd_isa(), widest);
  unsetenv("MARIONETTE_KERNEL_ISA");
  EXPECT_EQ(marionette::ffd_isa(), widest);
}

// Compare with the reference on the input rounded to T; tol is relative to 1 + |expected|.
template <typename T>
void expect_reference(const Lattice& L, const Rows3<double>& V, FfdOutside mode, double falloff,
                      double tol, const std::string& what) {
  const Rows3<double> Vt = V.cast<T>().template cast<double>();
  const Rows3<double> got = deform<T>(L, Vt, mode, falloff);
  for (Eigen::Index r = 0; r < V.rows(); ++r) {
    const Eigen::Vector3d want = reference(L, Vt.row(r).transpose(), mode, falloff);
    ASSERT_LE((got.row(r).transpose() - want).cwiseAbs().maxCoeff(), tol * (1 + want.cwiseAbs().maxCoeff()))
        << what << " row " << r << " mode " << int(mode) << " falloff " << falloff << " points "
        << L.points.transpose();
  }
}

TEST(ffd, unmoved_lattice_is_identity) {
  std::mt19937 gen(1);
  std::vector<Eigen::Array3i> res;
  for (int n = 2; n <= 11; ++n) res.emplace_back(n, n, n);
  for (auto r : {Eigen::Array3i(64, 64, 64), Eigen::Array3i(2, 7, 64), Eigen::Array3i(5, 3, 9)})
    res.push_back(r);
  for (const auto& points : res) {
    const Lattice L = make_lattice(gen, points, 0.0);
    const Rows3<double> V = vertices(gen, L, points.prod() > 10000 ? 40 : 300, -0.5, 1.5);
    for (FfdOutside mode : kModes)
      for (double falloff : {0.0, 0.3}) {
        EXPECT_LE((deform<double>(L, V, mode, falloff) - V).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LE((deform<float>(L, V, mode, falloff) - V.cast<float>().cast<double>()).cwiseAbs().maxCoeff(), 1e-6);
      }
  }
}

TEST(ffd, affine_lattice_moves_inside_vertices_affinely) {
  // Control points moved by T = M S M^-1 (S affine in mesh space): inside vertices
  // move by S exactly, at any degree (Bernstein polynomials reproduce linear functions).
  std::mt19937 gen(2);
  for (auto points : {Eigen::Array3i(2, 2, 2), Eigen::Array3i(3, 3, 3), Eigen::Array3i(4, 4, 4),
                      Eigen::Array3i(6, 2, 9), Eigen::Array3i(8, 8, 8), Eigen::Array3i(11, 11, 11),
                      Eigen::Array3i(64, 3, 2), Eigen::Array3i(2, 64, 5), Eigen::Array3i(4, 2, 64)}) {
    Lattice L = make_lattice(gen, points, 0.0);
    const Eigen::Matrix4d S = random_affine(gen), T = L.M * S * L.M.inverse();
    for (Eigen::Index p = 0; p < L.P.rows(); ++p)
      L.P.row(p) = (T * L.P.row(p).transpose().homogeneous()).head<3>().transpose();
    const Rows3<double> V = vertices(gen, L, 200, 0.0, 1.0);
    Rows3<double> want(V.rows(), 3);
    for (Eigen::Index r = 0; r < V.rows(); ++r)
      want.row(r) = (S * V.row(r).transpose().homogeneous()).head<3>().transpose();
    on_every_path([&](const char* path) {
      for (FfdOutside mode : kModes) {
        const double scale = 1 + want.cwiseAbs().maxCoeff();
        EXPECT_LE((deform<double>(L, V, mode, 0.0) - want).cwiseAbs().maxCoeff(), 1e-11 * scale)
            << path << " " << points.transpose();
        EXPECT_LE((deform<float>(L, V, mode, 0.0) - want).cwiseAbs().maxCoeff(), 2e-5 * scale)
            << path << " " << points.transpose();
      }
    });
  }
}

TEST(ffd, corner_vertices_follow_corner_points) {
  std::mt19937 gen(3);
  for (auto points : {Eigen::Array3i(2, 2, 2), Eigen::Array3i(4, 5, 3), Eigen::Array3i(12, 12, 12)}) {
    const Lattice L = make_lattice(gen, points, 0.4);
    const Eigen::Matrix4d inv = L.M.inverse();
    Rows3<double> V(8, 3), want(8, 3);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Array3i ijk((corner & 1) * (points[0] - 1), (corner >> 1 & 1) * (points[1] - 1),
                               (corner >> 2 & 1) * (points[2] - 1));
      const Eigen::Vector3d q = L.lo + (ijk.cast<double>() / (points - 1).cast<double>()).matrix().cwiseProduct(L.extent());
      V.row(corner) = (inv * q.homogeneous()).head<3>().transpose();
      const int p = ijk[0] + points[0] * (ijk[1] + points[1] * ijk[2]);
      want.row(corner) = (inv * L.P.row(p).transpose().homogeneous()).head<3>().transpose();
    }
    for (FfdOutside mode : kModes) {
      EXPECT_LE((deform<double>(L, V, mode, 0.0) - want).cwiseAbs().maxCoeff(), 1e-11);
      EXPECT_LE((deform<float>(L, V, mode, 0.0) - want).cwiseAbs().maxCoeff(), 2e-5);
    }
  }
}

TEST(ffd, matches_long_double_reference_inside) {
  std::mt19937 gen(4);
  on_every_path([&](const char* path) {
    // Cubes of 2, 3 and 4 points take the unrolled kernels, the others the general one.
    for (auto points : {Eigen::Array3i(2, 2, 2), Eigen::Array3i(3, 3, 3), Eigen::Array3i(4, 4, 4),
                        Eigen::Array3i(8, 8, 8), Eigen::Array3i(3, 5, 2), Eigen::Array3i(9, 9, 9),
                        Eigen::Array3i(17, 4, 6)}) {
      const Lattice L = make_lattice(gen, points, 0.3);
      const Rows3<double> V = vertices(gen, L, 50, 0.0, 1.0);
      expect_reference<double>(L, V, FfdOutside::clamped, 0.0, 1e-12, path);
      expect_reference<float>(L, V, FfdOutside::clamped, 0.0, 2e-5, path);
    }
  });
}

TEST(ffd, high_degree_stays_accurate) {
  // Degrees 40..63 (randomly perturbed lattices) against the long-double reference;
  // the monomial form would lose every digit here.
  std::mt19937 gen(5);
  on_every_path([&](const char* path) {
    for (auto points : {Eigen::Array3i(41, 3, 2), Eigen::Array3i(2, 50, 4), Eigen::Array3i(3, 2, 64),
                        Eigen::Array3i(64, 64, 2), Eigen::Array3i(41, 41, 41)}) {
      const Lattice L = make_lattice(gen, points, 0.5);
      const Rows3<double> V = vertices(gen, L, points.prod() > 5000 ? 12 : 40, 0.0, 1.0);
      expect_reference<double>(L, V, FfdOutside::unaffected, 0.0, 1e-12, path);
      expect_reference<float>(L, V, FfdOutside::unaffected, 0.0, 2e-6, path);
    }
  });
}

TEST(ffd, outside_modes_and_falloff_match_reference) {
  std::mt19937 gen(6);
  on_every_path([&](const char* path) {
    for (auto points : {Eigen::Array3i(2, 2, 2), Eigen::Array3i(4, 3, 5), Eigen::Array3i(3, 3, 3),
                        Eigen::Array3i(4, 4, 4)}) {
      const Lattice L = make_lattice(gen, points, 0.3);
      // Vertices well inside or well outside: the reference's inside test is exact.
      Rows3<double> V = vertices(gen, L, 400, -0.6, 1.6);
      for (FfdOutside mode : kModes)
        for (double falloff : {0.0, 0.25, 1.5}) {
          expect_reference<double>(L, V, mode, falloff, 1e-11, path);
          expect_reference<float>(L, V, mode, falloff, 5e-5, path);
        }
    }
  });
}

TEST(ffd, unaffected_leaves_outside_vertices_exactly_at_rest) {
  std::mt19937 gen(7);
  const Lattice L = make_lattice(gen, Eigen::Array3i(3, 4, 2), 0.4);
  const Rows3<double> V = vertices(gen, L, 200, 1.01, 3.0);
  EXPECT_EQ(deform<double>(L, V, FfdOutside::unaffected, 0.0), V);
  EXPECT_EQ(deform<double>(L, V, FfdOutside::unaffected, 5.0), V);  // falloff ignored
  EXPECT_GT((deform<double>(L, V, FfdOutside::clamped, 0.0) - V).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(ffd, falloff_profile_is_smoothstep_of_distance) {
  // A translated lattice displaces every point by the same delta (partition of
  // unity), so out = v + f(dist) A^-1 delta with f = 1 - smoothstep(dist / falloff).
  std::mt19937 gen(8);
  Lattice L = make_lattice(gen, Eigen::Array3i(5, 3, 4), 0.0);
  const Eigen::Vector3d delta(0.3, -0.2, 0.5);
  L.P.rowwise() += delta.transpose();
  const double falloff = 0.8;
  const Eigen::Matrix4d inv = L.M.inverse();
  const Eigen::Vector3d shift = inv.topLeftCorner<3, 3>() * delta;
  // Along +x from the middle of a face, and diagonally out of the (hi, hi, hi) corner.
  const Eigen::Vector3d face = Eigen::Vector3d(L.hi[0], (L.lo[1] + L.hi[1]) / 2, (L.lo[2] + L.hi[2]) / 2);
  for (double r : {0.0, 1e-9, 0.1, 0.4, 0.7, 0.8, 1.0, 3.0}) {
    const double t = std::min(r / falloff, 1.0), f = 1 - t * t * (3 - 2 * t);
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(face + Eigen::Vector3d(r, 0, 0)),
                                     Eigen::Vector3d(L.hi + Eigen::Vector3d::Constant(r / std::sqrt(3.0)))}) {
      Rows3<double> V(1, 3);
      V.row(0) = (inv * q.homogeneous()).head<3>().transpose();
      for (FfdOutside mode : {FfdOutside::clamped, FfdOutside::extrapolated}) {
        const Eigen::Vector3d got = deform<double>(L, V, mode, falloff).row(0).transpose();
        EXPECT_LE((got - V.row(0).transpose() - f * shift).norm(), 1e-12) << r << " " << int(mode);
      }
    }
  }
}

TEST(ffd, continuous_across_the_box_faces) {
  std::mt19937 gen(9);
  const Lattice L = make_lattice(gen, Eigen::Array3i(4, 4, 4), 0.4);
  const Eigen::Matrix4d inv = L.M.inverse();
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {0.0, 1.0}) {
      Eigen::Vector3d x(uniform(gen, 0.1, 0.9), uniform(gen, 0.1, 0.9), uniform(gen, 0.1, 0.9));
      Rows3<double> V(2, 3);
      for (int r = 0; r < 2; ++r) {
        x[axis] = side + (r ? 1e-9 : -1e-9) * (side ? 1 : -1);  // just inside, just outside
        const Eigen::Vector3d q = L.lo + x.cwiseProduct(L.extent());
        V.row(r) = (inv * q.homogeneous()).head<3>().transpose();
      }
      for (FfdOutside mode : {FfdOutside::clamped, FfdOutside::extrapolated})
        for (double falloff : {0.0, 0.5}) {
          const Rows3<double> out = deform<double>(L, V, mode, falloff);
          EXPECT_LE((out.row(0) - out.row(1)).norm(), 1e-7) << axis << " " << side;
        }
    }
}

TEST(ffd, any_length_strided_and_in_place) {
  std::mt19937 gen(10);
  const Lattice L = make_lattice(gen, Eigen::Array3i(3, 4, 5), 0.3);
  for (int n : {0, 1, 7, 15, 16, 17, 513, 1500}) {
    const Rows3<double> V = vertices(gen, L, n, -0.3, 1.3);
    const Rows3<double> want = deform<double>(L, V, FfdOutside::clamped, 0.2);
    for (Eigen::Index r = 0; r < n; r += 97)
      EXPECT_LE((want.row(r).transpose() - reference(L, V.row(r).transpose(), FfdOutside::clamped, 0.2)).norm(), 1e-11);
    Rows3<double> in_place = V;
    marionette::ffd<double>(in_place, L.M, L.points, L.P, L.lo, L.hi, FfdOutside::clamped, 0.2, in_place);
    EXPECT_EQ(in_place, want) << n;
    // Rows with a stride of 5 (a view into a wider array), in and out.
    Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor> wide_in(n, 5), wide_out(n, 5);
    wide_in.leftCols<3>() = V;
    wide_out.setZero();
    marionette::ffd<double>(wide_in.leftCols<3>(), L.M, L.points, L.P, L.lo, L.hi,
                            FfdOutside::clamped, 0.2, wide_out.leftCols<3>());
    EXPECT_EQ(Rows3<double>(wide_out.leftCols<3>()), want) << n;
    EXPECT_TRUE((wide_out.rightCols<2>().array() == 0).all());
  }
}

TEST(ffd, rejects_bad_input) {
  std::mt19937 gen(11);
  const Lattice L = make_lattice(gen, Eigen::Array3i(3, 3, 3), 0.2);
  const Rows3<double> V = vertices(gen, L, 10, 0, 1);
  Rows3<double> out(10, 3);
  auto call = [&](const Rows3<double>& v, const Eigen::Matrix4d& M, const Eigen::Array3i& points,
                  const Rows3<double>& P, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  double falloff, Rows3<double>& o) {
    marionette::ffd<double>(v, M, points, P, lo, hi, FfdOutside::clamped, falloff, o);
  };
  auto throws = [&](const std::function<void()>& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "no throw, expected: " << needle;
    } catch (const marionette::invalid_input& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(call(V, L.M, L.points, L.P, L.lo, L.hi, 0.0, out));
  Rows3<double> short_out(9, 3);
  throws([&] { call(V, L.M, L.points, L.P, L.lo, L.hi, 0, short_out); }, "rows");
  throws([&] { call(V, L.M, Eigen::Array3i(3, 1, 9), L.P, L.lo, L.hi, 0, out); }, "2..64");
  throws([&] { call(V, L.M, Eigen::Array3i(65, 3, 3), L.P, L.lo, L.hi, 0, out); }, "2..64");
  throws([&] { call(V, L.M, Eigen::Array3i(3, 3, 4), L.P, L.lo, L.hi, 0, out); }, "control points");
  Rows3<double> bad_P = L.P;
  bad_P(4, 1) = std::nan("");
  throws([&] { call(V, L.M, L.points, bad_P, L.lo, L.hi, 0, out); }, "NaN");
  throws([&] { call(V, L.M, L.points, L.P, L.hi, L.lo, 0, out); }, "grid_max");
  // Bad V rows are found in parallel above kDeformParallelMin: the first by index is named,
  // and out is not written.
  for (Eigen::Index n : {Eigen::Index(10), Eigen::Index(20000)}) {
    Rows3<double> bad_V = Rows3<double>::Zero(n, 3), big_out = Rows3<double>::Constant(n, 3, 5.0);
    bad_V(n - 1, 0) = std::nan("");
    bad_V(n / 2 + 1, 2) = INFINITY;
    throws([&] { call(bad_V, L.M, L.points, L.P, L.lo, L.hi, 0, big_out); },
           "V row " + std::to_string(n / 2 + 1) + " contains NaN");
    EXPECT_TRUE((big_out.array() == 5.0).all());
  }
  Eigen::Vector3d flat = L.hi;
  flat[2] = L.lo[2];
  throws([&] { call(V, L.M, L.points, L.P, L.lo, flat, 0, out); }, "grid_max");
  throws([&] { call(V, L.M, L.points, L.P, L.lo, Eigen::Vector3d::Constant(INFINITY), 0, out); }, "finite");
  Eigen::Matrix4d M = L.M;
  M(3, 0) = 0.5;
  throws([&] { call(V, M, L.points, L.P, L.lo, L.hi, 0, out); }, "affine");
  M = L.M;
  M.col(2).head<3>() = 2 * M.col(0).head<3>() - 1e-14 * M.col(1).head<3>();  // rank 2 to 1e-14
  throws([&] { call(V, M, L.points, L.P, L.lo, L.hi, 0, out); }, "singular");
  M = L.M;
  M(1, 3) = std::nan("");
  throws([&] { call(V, M, L.points, L.P, L.lo, L.hi, 0, out); }, "matrix");
  throws([&] { call(V, L.M, L.points, L.P, L.lo, L.hi, -1.0, out); }, "falloff");
  throws([&] { call(V, L.M, L.points, L.P, L.lo, L.hi, std::nan(""), out); }, "falloff");
  Rows3<double> buf(11, 3);
  buf.topRows(10) = V;
  throws([&] {
    marionette::ffd<double>(buf.topRows(10), L.M, L.points, L.P, L.lo, L.hi, FfdOutside::clamped, 0,
                            buf.bottomRows(10));
  }, "overlaps");
}

}  // namespace
