#pragma once
// Cage fixtures shared by the cage tests.
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "marionette/cage/osd/catmull_clark_family.h"

namespace marionette::cage::testing {

using osd::CatmullClarkFamily;

struct PolygonCage {
  std::vector<int> sizes, verts;
  Rows3<double> points;
  std::shared_ptr<CatmullClarkFamily> family(const std::vector<std::array<int, 2>>& creases = {},
                                             const std::vector<double>& sharpness = {}) const {
    return std::make_shared<CatmullClarkFamily>(int(points.rows()), sizes, verts, creases, sharpness);
  }
};

// Closed quad torus, every vertex of valence 4: vertex (i, j) is row i nj + j,
// face (i, j) is (i, j), (i+1, j), (i+1, j+1), (i, j+1) and face row i nj + j.
inline PolygonCage torus(int ni, int nj, double noise = 0.0, unsigned seed = 1) {
  PolygonCage c;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> jitter(-noise, noise);
  c.points.resize(ni * nj, 3);
  const double pi = std::acos(-1.0);
  for (int i = 0; i < ni; ++i)
    for (int j = 0; j < nj; ++j) {
      const double a = 2 * pi * i / ni, b = 2 * pi * j / nj;
      c.points.row(i * nj + j) << (2 + 0.7 * std::cos(b)) * std::cos(a) + jitter(gen),
          (2 + 0.7 * std::cos(b)) * std::sin(a) + jitter(gen), 0.7 * std::sin(b) + jitter(gen);
    }
  for (int i = 0; i < ni; ++i)
    for (int j = 0; j < nj; ++j) {
      const int i1 = (i + 1) % ni, j1 = (j + 1) % nj;
      c.sizes.push_back(4);
      c.verts.insert(c.verts.end(), {i * nj + j, i1 * nj + j, i1 * nj + j1, i * nj + j1});
    }
  return c;
}

// The unit cube [-1, 1]^3 as 6 outward-facing quads (valence-3 corners).
inline PolygonCage cube() {
  PolygonCage c;
  c.points.resize(8, 3);
  for (int k = 0; k < 8; ++k) c.points.row(k) << (k & 1 ? 1 : -1), (k & 2 ? 1 : -1), (k & 4 ? 1 : -1);
  c.sizes.assign(6, 4);
  c.verts = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  return c;
}

// An open, bumpy 4 x 3 vertex sheet: a hexagon (two quads merged), two
// triangles (a quad split) and two quads.
inline PolygonCage mixed_sheet() {
  PolygonCage c;
  c.points.resize(12, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) c.points.row(j * 4 + i) << i, j, 0.3 * std::sin(1.7 * i + 0.9 * j);
  c.sizes = {6, 3, 3, 4, 4};
  c.verts = {0, 1, 2, 6, 5, 4, /**/ 2, 3, 7, /**/ 2, 7, 6, /**/ 4, 5, 9, 8, /**/ 5, 6, 10, 9};
  // Quad (6, 7, 11, 10) keeps the last row connected.
  c.sizes.push_back(4);
  c.verts.insert(c.verts.end(), {6, 7, 11, 10});
  return c;
}

inline Eigen::Matrix3d random_rotation(std::mt19937& gen) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(gen), g(gen), g(gen), g(gen)).normalized().toRotationMatrix();
}

// Points scattered within `spread` of random surface points of `surface`.
inline Rows3<double> points_near(const CageSurface& surface, int count, double spread, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> unit(0, 1), off(-spread, spread);
  Rows3<double> out(count, 3);
  for (int k = 0; k < count; ++k) {
    Eigen::Vector3d P, Du, Dv;
    surface.evaluate(int(unit(gen) * surface.family().num_faces()) % surface.family().num_faces(), unit(gen),
                     unit(gen), P, Du, Dv);
    out.row(k) = (P + Eigen::Vector3d(off(gen), off(gen), off(gen))).transpose();
  }
  return out;
}

}  // namespace marionette::cage::testing
