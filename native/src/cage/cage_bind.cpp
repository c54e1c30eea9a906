#include "marionette/cage/cage_bind.h"

#include <Eigen/Geometry>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

#include "marionette/error.h"
#include "../first_nonfinite.h"
#include "marionette/parallel.h"

namespace marionette::cage {

namespace {

// Newton on |S(u, v) - p|^2 / 2 within one face, (u, v) kept in [0, 1]^2 by
// projection, with step halving so the distance never grows. Falls back to the
// Gauss-Newton (first-order) Hessian where the full one is not positive definite.
// Returns the squared distance.
double closest_on_face(const CageSurface& surface, int face, const Eigen::Vector3d& p, int iterations,
                       double& u, double& v) {
  Eigen::Vector3d P, Du, Dv, Duu, Duv, Dvv;
  surface.evaluate(face, u, v, P, Du, Dv, Duu, Duv, Dvv);
  double d = (P - p).squaredNorm();
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d r = P - p;
    const double gu = Du.dot(r), gv = Dv.dot(r);
    double a = Du.dot(Du) + Duu.dot(r), b = Du.dot(Dv) + Duv.dot(r), c = Dv.dot(Dv) + Dvv.dot(r);
    if (!(a > 0 && a * c - b * b > 1e-14 * a * c)) a = Du.dot(Du), b = Du.dot(Dv), c = Dv.dot(Dv);
    const double det = a * c - b * b;
    double su, sv;
    if (det > 1e-14 * a * c && det > 0) {
      su = -(c * gu - b * gv) / det;
      sv = -(a * gv - b * gu) / det;
    } else {  // degenerate frame: a scaled gradient step
      su = a > 0 ? -gu / a : 0.0;
      sv = c > 0 ? -gv / c : 0.0;
    }
    bool accepted = false;
    double nu = u, nv = v;
    for (double t = 1; t > 1e-3 && !accepted; t *= 0.5) {
      nu = std::clamp(u + t * su, 0.0, 1.0);
      nv = std::clamp(v + t * sv, 0.0, 1.0);
      Eigen::Vector3d Q, Qu, Qv, Quu, Quv, Qvv;
      surface.evaluate(face, nu, nv, Q, Qu, Qv, Quu, Quv, Qvv);
      const double dn = (Q - p).squaredNorm();
      if (dn <= d) {
        accepted = true;
        d = dn;
        P = Q, Du = Qu, Dv = Qv, Duu = Quu, Duv = Quv, Dvv = Qvv;
      }
    }
    if (!accepted) break;
    const double step = std::abs(nu - u) + std::abs(nv - v);
    u = nu;
    v = nv;
    if (step < 1e-11) break;
  }
  return d;
}

double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
}

// Offsets in offset_frame() coordinates. Where the frame is singular (parallel
// or vanishing tangents, e.g. a collapsed Bezier edge) the point moves a little
// into the face, where it is not, so the offset can still be expressed exactly.
void attach(const CageSurface& surface, int face, double& u, double& v, const Eigen::Vector3d& p,
            Eigen::Ref<Eigen::RowVector3d> offset) {
  Eigen::Vector3d P, Du, Dv;
  for (int attempt = 0;; ++attempt) {
    surface.evaluate(face, u, v, P, Du, Dv);
    const double scale = 0.5 * (Du.squaredNorm() + Dv.squaredNorm());
    if (Du.cross(Dv).norm() > 1e-9 * scale || attempt == 8) break;
    u += (0.5 - u) * 1e-3 * (1 << attempt);
    v += (0.5 - v) * 1e-3 * (1 << attempt);
  }
  const Eigen::Matrix3d J = offset_frame(Du, Dv);
  offset = J.completeOrthogonalDecomposition().solve(p - P).transpose();
}

}  // namespace

CageLocator::CageLocator(const CageSurface& surface, const CageBindOptions& options)
    : surface_(surface), options_(options) {
  require(options.grid >= 1 && options.iterations >= 1, "cage bind: grid and iterations must be >= 1");
  const int nf = surface.family().num_faces(), g = options.grid, s = g + 1;
  samples_per_face_ = s * s;
  samples_.resize(Eigen::Index(nf) * s * s, 3);
  pad_.assign(size_t(nf), 0.0);
  lo_.resize(size_t(nf));
  hi_.resize(size_t(nf));
  parallel_for(nf, 2, [&](Eigen::Index f) {
    const Eigen::Index base = f * s * s;
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) {
        Eigen::Vector3d P, Du, Dv;
        surface.evaluate(f, double(i) / g, double(j) / g, P, Du, Dv);
        samples_.row(base + i * s + j) = P.transpose();
      }
    // Every point of a flat cell lies within half its longer diagonal of a
    // corner; the surface's bulge over the cell (at its centre, against the
    // corners' mean) is added with a safety factor.
    double pad = 0;
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j) {
        const auto a = samples_.row(base + i * s + j), b = samples_.row(base + (i + 1) * s + j + 1);
        const auto c = samples_.row(base + (i + 1) * s + j), d = samples_.row(base + i * s + j + 1);
        Eigen::Vector3d M, Du, Dv;
        surface.evaluate(f, (i + 0.5) / g, (j + 0.5) / g, M, Du, Dv);
        const double bulge = (M.transpose() - 0.25 * (a + b + c + d)).norm();
        pad = std::max(pad, 0.5 * std::max((a - b).norm(), (c - d).norm()) + 2 * bulge);
      }
    pad_[size_t(f)] = pad;
    const auto block = samples_.middleRows(base, s * s);
    lo_[size_t(f)] = block.colwise().minCoeff().transpose().array() - pad;
    hi_[size_t(f)] = block.colwise().maxCoeff().transpose().array() + pad;
  }, 1);
  order_.resize(size_t(nf));
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(size_t(2 * nf));
  build(0, nf);
}

// Median split along the longest axis of the face boxes' centres; leaves of <= 4 faces.
int CageLocator::build(int first, int count) {
  const int id = int(nodes_.size());
  nodes_.push_back({});
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Eigen::Vector3d clo = lo, chi = hi;
  for (int k = first; k < first + count; ++k) {
    const size_t f = size_t(order_[size_t(k)]);
    lo = lo.cwiseMin(lo_[f]);
    hi = hi.cwiseMax(hi_[f]);
    const Eigen::Vector3d c = 0.5 * (lo_[f] + hi_[f]);
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  int left = -1, right = -1;
  if (count > 4) {
    int axis;
    (chi - clo).maxCoeff(&axis);
    const auto mid = order_.begin() + first + count / 2;
    std::nth_element(order_.begin() + first, mid, order_.begin() + first + count, [&](int a, int b) {
      return lo_[size_t(a)][axis] + hi_[size_t(a)][axis] < lo_[size_t(b)][axis] + hi_[size_t(b)][axis];
    });
    left = build(first, count / 2);
    right = build(first + count / 2, count - count / 2);
  }
  nodes_[size_t(id)] = {lo, hi, first, count, left, right};
  return id;
}

double CageLocator::closest(const Eigen::Vector3d& p, int& face, double& u, double& v) const {
  double best = std::numeric_limits<double>::infinity();
  // A warm start: the caller's face and (u, v) (the previous vertex's closest
  // point: mesh vertices come in spatially coherent order), so the search
  // below starts with a tight bound and prunes most faces untried.
  const int seed = face;
  if (seed >= 0) {
    best = closest_on_face(surface_, seed, p, options_.iterations, u, v);
  }
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  queue.emplace(box_distance2(p, nodes_[0].lo, nodes_[0].hi), 0);
  const int s = options_.grid + 1;
  while (!queue.empty()) {
    const auto [d2, id] = queue.top();
    queue.pop();
    if (d2 >= best) break;
    const Node& node = nodes_[size_t(id)];
    if (node.left >= 0) {
      for (int child : {node.left, node.right}) {
        const double c2 = box_distance2(p, nodes_[size_t(child)].lo, nodes_[size_t(child)].hi);
        if (c2 < best) queue.emplace(c2, child);
      }
      continue;
    }
    for (int k = node.first; k < node.first + node.count; ++k) {
      const int f = order_[size_t(k)];
      if (f == seed || box_distance2(p, lo_[size_t(f)], hi_[size_t(f)]) >= best) continue;
      const Eigen::Index base = Eigen::Index(f) * samples_per_face_;
      Eigen::Index nearest;
      const double s2 = (samples_.middleRows(base, samples_per_face_).rowwise() - p.transpose())
                            .rowwise().squaredNorm().minCoeff(&nearest);
      const double lower = std::max(0.0, std::sqrt(s2) - pad_[size_t(f)]);
      if (lower * lower >= best) continue;
      double fu = double(nearest / s) / options_.grid, fv = double(nearest % s) / options_.grid;
      const double d = closest_on_face(surface_, f, p, options_.iterations, fu, fv);
      if (d < best) best = d, face = f, u = fu, v = fv;
    }
  }
  return best;
}

CageBinding CageLocator::bind(const Eigen::Ref<const Rows3<double>>& vertices) const {
  detail::require_finite_rows(vertices, "cage bind", "vertices");
  const Eigen::Index n = vertices.rows();
  CageBinding out;
  out.faces.resize(n);
  out.uv.resize(n, 2);
  out.offsets.resize(n, 3);
  out.distances.resize(n);
  // Chunks of 256 vertices: neighbours warm-start each other's search.
  parallel_chunks(n, 2, [&](Eigen::Index first, Eigen::Index last) {
    int f = -1;  // no warm start for a chunk's first vertex
    double u = 0.5, v = 0.5;
    for (Eigen::Index i = first; i < last; ++i) {
      const Eigen::Vector3d p = vertices.row(i).transpose();
      out.distances[i] = std::sqrt(closest(p, f, u, v));
      double au = u, av = v;
      attach(surface_, f, au, av, p, out.offsets.row(i));
      out.faces[i] = f;
      out.uv.row(i) << au, av;
    }
  }, 256);
  return out;
}

CageBinding cage_bind(const CageSurface& surface, const Eigen::Ref<const Rows3<double>>& vertices,
                      const CageBindOptions& options) {
  return CageLocator(surface, options).bind(vertices);
}

}  // namespace marionette::cage
