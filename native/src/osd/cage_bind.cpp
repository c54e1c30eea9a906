#include "marionette/osd/cage_bind.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "marionette/error.h"

namespace marionette::osd {

namespace {

struct Sample {
  Eigen::Vector3d p;
  int face;
  double u, v;
};

// Uniform grid over surface samples, cells stored CSR-style.
class SampleGrid {
 public:
  explicit SampleGrid(std::vector<Sample> samples) : samples_(std::move(samples)) {
    lo_ = hi_ = samples_[0].p;
    for (const auto& s : samples_) {
      lo_ = lo_.cwiseMin(s.p);
      hi_ = hi_.cwiseMax(s.p);
    }
    const double n = double(samples_.size());
    const Eigen::Vector3d extent = (hi_ - lo_).cwiseMax(1e-9 * std::max(1.0, (hi_ - lo_).maxCoeff()));
    // About one sample per cell along a flat surface, but no more than 2 cells
    // per sample over the bounding box (a closed cage fills little of its box).
    h_ = std::max(extent.maxCoeff() / std::sqrt(n), std::cbrt(extent.prod() / (2.0 * n)));
    for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, int(std::ceil(extent[a] / h_)));
    std::vector<int> cell(samples_.size());
    start_.assign(size_t(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    for (size_t i = 0; i < samples_.size(); ++i) {
      cell[i] = index(coords(samples_[i].p));
      ++start_[cell[i] + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(samples_.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < samples_.size(); ++i) order_[fill[cell[i]]++] = int(i);
  }

  // The samples of the k distinct faces nearest to p (one sample per face).
  // Faces farther than the nearest sample plus `slack` are not wanted either.
  void nearest_faces(const Eigen::Vector3d& p, int k, double slack, std::vector<std::pair<double, int>>& best) const {
    best.clear();  // (squared distance, sample), sorted, distinct faces
    const auto c = coords(p);
    const int max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    for (int r = 0; r <= max_ring; ++r) {
      // Every cell of ring r is at least (r - 1) h from p (p may lie outside the grid).
      if (r >= 1 && !best.empty()) {
        const double reach = (r - 1) * h_;
        if (int(best.size()) == k && reach * reach > best.back().first) break;
        if (reach > std::sqrt(best.front().first) + slack) break;
      }
      for (int x = c[0] - r; x <= c[0] + r; ++x) {
        if (x < 0 || x >= dims_[0]) continue;
        for (int y = c[1] - r; y <= c[1] + r; ++y) {
          if (y < 0 || y >= dims_[1]) continue;
          const bool shell = std::abs(x - c[0]) == r || std::abs(y - c[1]) == r;
          for (int z = c[2] - r; z <= c[2] + r; z += (shell || r == 0) ? 1 : 2 * r) {
            if (z < 0 || z >= dims_[2]) continue;
            const int cell = index({x, y, z});
            for (int j = start_[cell]; j < start_[cell + 1]; ++j) offer(p, order_[j], k, best);
          }
        }
      }
    }
  }

  const Sample& sample(int i) const { return samples_[size_t(i)]; }

 private:
  std::array<int, 3> coords(const Eigen::Vector3d& p) const {
    std::array<int, 3> c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / h_)), 0, dims_[a] - 1);
    return c;
  }
  int index(const std::array<int, 3>& c) const { return (c[0] * dims_[1] + c[1]) * dims_[2] + c[2]; }

  void offer(const Eigen::Vector3d& p, int i, int k, std::vector<std::pair<double, int>>& best) const {
    const double d = (samples_[size_t(i)].p - p).squaredNorm();
    const int face = samples_[size_t(i)].face;
    auto same = std::find_if(best.begin(), best.end(), [&](const auto& b) { return sample(b.second).face == face; });
    if (same != best.end()) {
      if (d >= same->first) return;
      best.erase(same);
    } else if (int(best.size()) == k) {
      if (d >= best.back().first) return;
      best.pop_back();
    }
    best.insert(std::upper_bound(best.begin(), best.end(), std::make_pair(d, i)), {d, i});
  }

  std::vector<Sample> samples_;
  std::vector<int> start_, order_;
  Eigen::Vector3d lo_, hi_;
  double h_;
  std::array<int, 3> dims_;
};

// Newton on |S(u, v) - p|^2 / 2 within one face, (u, v) kept in [0, 1]^2 by
// projection, with step halving so the distance never grows. Falls back to the
// Gauss-Newton (first-order) Hessian where the full one is not positive definite.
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
    if (step < 1e-12) break;
  }
  return d;
}

}  // namespace

CageBinding cage_bind(const CageSurface& surface, const Eigen::Ref<const Points>& vertices,
                      const CageBindOptions& options) {
  require(options.grid >= 1 && options.candidates >= 1 && options.iterations >= 1,
          "cage bind: grid, candidates and iterations must be >= 1");
  require(vertices.allFinite(), "cage bind: vertices contain NaN or infinite values");
  const int nf = surface.family().num_faces(), g = options.grid;
  std::vector<Sample> samples(size_t(nf) * (g + 1) * (g + 1));
#pragma omp parallel for schedule(static)
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i <= g; ++i)
      for (int j = 0; j <= g; ++j) {
        Sample& s = samples[(size_t(f) * (g + 1) + i) * (g + 1) + j];
        Eigen::Vector3d Du, Dv;
        s.face = f;
        s.u = double(i) / g;
        s.v = double(j) / g;
        surface.evaluate(f, s.u, s.v, s.p, Du, Dv);
      }
  // Largest distance between neighbouring samples of a face: a face's closest
  // point lies within it of one of the face's samples.
  double gap = 0;
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i <= g; ++i)
      for (int j = 0; j <= g; ++j) {
        const auto& a = samples[(size_t(f) * (g + 1) + i) * (g + 1) + j].p;
        if (i < g) gap = std::max(gap, (samples[(size_t(f) * (g + 1) + i + 1) * (g + 1) + j].p - a).norm());
        if (j < g) gap = std::max(gap, (samples[(size_t(f) * (g + 1) + i) * (g + 1) + j + 1].p - a).norm());
      }
  const SampleGrid grid(std::move(samples));

  const Eigen::Index n = vertices.rows();
  CageBinding out;
  out.faces.resize(n);
  out.uv.resize(n, 2);
  out.offsets.resize(n, 3);
  const int k = std::min(options.candidates, nf);
#pragma omp parallel
  {
    std::vector<std::pair<double, int>> best;
#pragma omp for schedule(dynamic, 256)
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = vertices.row(i).transpose();
      grid.nearest_faces(p, k, gap, best);
      double d_best = std::numeric_limits<double>::infinity(), u_best = 0, v_best = 0;
      int f_best = 0;
      const double nearest = std::sqrt(best.front().first);
      for (const auto& cand : best) {
        // Its closest point is at least (sample distance - gap) away: no better.
        if (std::sqrt(cand.first) - gap > nearest) break;
        const Sample& s = grid.sample(cand.second);
        double u = s.u, v = s.v;
        const double d = closest_on_face(surface, s.face, p, options.iterations, u, v);
        if (d < d_best) {
          d_best = d;
          f_best = s.face;
          u_best = u;
          v_best = v;
        }
      }
      Eigen::Vector3d P, Du, Dv;
      surface.evaluate(f_best, u_best, v_best, P, Du, Dv);
      out.faces[i] = f_best;
      out.uv.row(i) << u_best, v_best;
      out.offsets.row(i) = (surface_frame(Du, Dv).transpose() * (p - P)).transpose();
    }
  }
  return out;
}

}  // namespace marionette::osd
