// Bindings for blendshapes: marionette.native.SparseDeltas (float32) /
// SparseDeltasF64, sparse_deltas, blendshape_mix, blendshape_mix_normals,
// BlendshapeSolver / BlendshapeFit, pca / PcaBasis, lipsync_read.
#include <memory>
#include <string>
#include <utility>

#include "arrays.h"
#include "marionette/blendshape/blendshape_mix.h"
#include "marionette/blendshape/blendshape_solver.h"
#include "marionette/blendshape/lipsync_read.h"
#include "marionette/blendshape/pca.h"
#include "marionette/blendshape/sparse_deltas.h"

namespace py = pybind11;
namespace bind = marionette::bind;
using marionette::BlendshapeFit;
using marionette::BlendshapeSolver;
using marionette::invalid_input;
using marionette::PcaBasis;
using marionette::Rows3;
using marionette::SparseDeltas;

namespace {

template <typename T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
using Matrix = BlendshapeSolver::RowMatrix;

// (V, 3) rows of dtype T, viewed in place when they already are T and C-contiguous
// (the kernels check them for NaN, in parallel).
template <typename T>
bind::Batch<T> shape_rows(const py::handle& obj, const char* name) {
  return bind::points<T>(obj, name);
}

// A 1-d vector (number sequence or array) of T.
template <typename T>
Vec<T> vector_of(const py::handle& obj, const char* name) {
  const auto b = bind::batch<T>(obj, {}, name);
  if (b.single) throw invalid_input(std::string(name) + ": expected a 1-d array");
  return Eigen::Map<const Vec<T>>(b.array.data(), b.size());
}

// A 2-d float64 array as a row-major matrix view.
Eigen::Map<const Matrix> matrix_of(const bind::Batch<double>& b) { return {b.array.data(), b.size(), b.rows.cols()}; }
bind::Batch<double> matrix_batch(const py::handle& obj, const char* name) {
  auto b = bind::batch<double>(obj, {-1}, name);
  if (b.single) throw invalid_input(std::string(name) + ": expected a 2-d array");
  return b;
}

template <typename T>
py::array view_of(const std::vector<T>& v, py::handle owner, std::vector<py::ssize_t> shape) {
  std::vector<py::ssize_t> strides(shape.size(), sizeof(T));
  for (int i = int(shape.size()) - 2; i >= 0; --i) strides[i] = strides[i + 1] * shape[i + 1];
  py::array a(py::dtype::of<T>(), shape, strides, v.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// A mixing kernel (positions or normals) on Python arrays, GIL released.
template <typename T, typename Kernel>
py::array_t<T> mix(Kernel kernel, py::handle base, const SparseDeltas<T>& deltas, py::handle weights,
                   py::handle out, const char* base_name, bool in_place) {
  const auto b = shape_rows<T>(base, base_name);
  const Vec<T> w = vector_of<T>(weights, "weights");
  py::array_t<T> o = bind::out_array<T>(out, bind::shape_of(b), {{b.array, base_name, in_place}});
  const auto bm = bind::rows3(b);
  auto om = bind::rows3(o, b.size());
  {
    py::gil_scoped_release release;
    kernel(bm, deltas, w, om);
  }
  return o;
}

template <typename T>
void add_target(SparseDeltas<T>& D, py::handle base, py::handle target, double threshold, py::handle weights) {
  const auto b = shape_rows<T>(base, "base"), t = shape_rows<T>(target, "target");
  const Vec<T> g = weights.is_none() ? Vec<T>() : vector_of<T>(weights, "weights");
  const auto bm = bind::rows3(b), tm = bind::rows3(t);
  py::gil_scoped_release release;
  D.add(bm, tm, static_cast<T>(threshold), g);
}

template <typename T>
void bind_deltas(py::module_& m, const char* name, const char* dtype) {
  using D = SparseDeltas<T>;
  py::class_<D>(m, name, (std::string("Sparse blendshape deltas (") + dtype + R"doc(): per target the vertex indices it moves and
their deltas, in ascending vertex order (CSR). Build with sparse_deltas() or add().)doc").c_str())
      .def(py::init<Eigen::Index>(), py::arg("vertex_count"))
      .def("add", &add_target<T>, py::arg("base"), py::arg("target"), py::arg("threshold") = 0.0,
           py::arg("weights") = py::none(),
           "Append target - base ((V, 3) each) times per-vertex weights (V,) if given; rows whose largest\n"
           "|component| is <= threshold are dropped (0 keeps every row that moves).")
      .def(
          "add_deltas",
          [](D& self, py::handle deltas, double threshold) {
            const auto d = shape_rows<T>(deltas, "deltas");
            const auto dm = bind::rows3(d);
            py::gil_scoped_release release;
            self.add_deltas(dm, static_cast<T>(threshold));
          },
          py::arg("deltas"), py::arg("threshold") = 0.0, "Append (V, 3) deltas directly.")
      .def("dense", [](const D& self, int i) {
            py::array_t<T> out = bind::output<T>(self.vertex_count(), {3}, false);
            Eigen::Map<Rows3<T>>(out.mutable_data(), self.vertex_count(), 3) = self.dense(i);
            return out;
          }, py::arg("i"), "Target i as dense (V, 3) deltas.")
      .def_property_readonly("vertex_count", &D::vertex_count)
      .def_property_readonly("count", &D::count, "number of targets")
      .def_property_readonly("nonzeros", &D::nonzeros, "stored rows over all targets")
      .def_property_readonly("density", &D::density, "stored rows / (V * targets)")
      .def_property_readonly("offsets", [](py::object self) {
            const auto& o = self.cast<const D&>().offsets();
            return view_of(o, self, {py::ssize_t(o.size())});
          }, "(K + 1,) int64 entry starts per target")
      .def_property_readonly("indices", [](py::object self) {
            const auto& i = self.cast<const D&>().indices();
            return view_of(i, self, {py::ssize_t(i.size())});
          }, "(nnz,) int32 vertex indices")
      .def_property_readonly("deltas", [](py::object self) {
            const auto& d = self.cast<const D&>().deltas();
            return view_of(d, self, {py::ssize_t(d.size() / 3), 3});
          }, "(nnz, 3) deltas")
      .def("__repr__", [name](const D& d) {
        return "<" + std::string(name) + " " + std::to_string(d.count()) + " targets over " +
               std::to_string(d.vertex_count()) + " vertices, density " + std::to_string(d.density()) + ">";
      });

  m.def(
      "blendshape_mix",
      [](py::handle base, const D& deltas, py::handle weights, py::handle out) {
        return mix<T>([](const auto&... a) { marionette::blendshape_mix<T>(a...); }, base, deltas, weights, out, "base",
                      true);
      },
      py::arg("base"), py::arg("deltas"), py::arg("weights"), py::arg("out") = py::none(),
      R"doc(v* = base + sum_i w_i delta_i (the LERP blendshape formula), multithreaded, GIL released.

base     (V, 3) base positions, the deltas' dtype (viewed without copying)
deltas   SparseDeltas (float32) or SparseDeltasF64 over V vertices
weights  (K,) weights
out      optional C-contiguous (V, 3) array of that dtype (may be base)
Returns the (V, 3) mixed positions.)doc");
  m.def(
      "blendshape_mix_normals",
      [](py::handle base_normals, const D& normal_deltas, py::handle weights, py::handle out) {
        // Not in place: the base normals are the fallback of rows that cancel.
        return mix<T>([](const auto&... a) { marionette::blendshape_mix_normals<T>(a...); }, base_normals,
                      normal_deltas, weights, out, "base_normals", false);
      },
      py::arg("base_normals"), py::arg("normal_deltas"), py::arg("weights"), py::arg("out") = py::none(),
      "Normals mixed as blendshape_mix (deltas of the targets' normals), then renormalised;\n"
      "rows that cancel keep the base normal. out may not be base_normals.");
}

template <typename T>
py::object make_deltas(py::handle base, py::handle targets, double threshold, py::handle weights) {
  const auto b = shape_rows<T>(base, "base");
  const auto t = bind::batch<T>(targets, {b.size(), 3}, "targets");
  if (t.single) throw invalid_input("targets: expected shape (K, V, 3)");
  std::vector<Vec<T>> g;
  if (!weights.is_none()) {
    const auto wb = bind::batch<T>(weights, {b.size()}, "weights");
    if (wb.single || wb.size() != t.size()) throw invalid_input("weights: expected shape (K, V) or None");
    for (py::ssize_t i = 0; i < wb.size(); ++i) g.push_back(wb.rows.row(i).transpose());
  }
  SparseDeltas<T> D(b.size());
  {
    py::gil_scoped_release release;
    const auto bm = bind::rows3(b);
    for (py::ssize_t i = 0; i < t.size(); ++i) {
      Eigen::Map<const Rows3<T>> ti(t.array.data() + i * b.size() * 3, b.size(), 3);
      D.add(bm, ti, static_cast<T>(threshold), g.empty() ? Vec<T>() : g[i]);
    }
  }
  return py::cast(std::move(D));
}

// The solver with the array its B views (the caller's own, or the one copy made
// when B was not C-contiguous float64), kept alive as long as the solver.
struct PySolver : BlendshapeSolver {
  PySolver(const RowMap& B, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, double lambda, double mu,
           double l1)
      : BlendshapeSolver(B, lo, hi, lambda, mu, l1) {}
  py::object owner;  // set with the GIL held, once the solver is built
};

py::dict fit_dict(const BlendshapeFit& f) {
  py::dict d;
  d["weights"] = py::array_t<double>(f.weights.size(), f.weights.data());
  d["objective"] = f.objective;
  d["residual"] = f.residual;
  d["iterations"] = f.iterations;
  d["converged"] = f.converged;
  return d;
}

}  // namespace

void bind_blendshape(py::module_& m) {
  bind_deltas<float>(m, "SparseDeltas", "float32");
  bind_deltas<double>(m, "SparseDeltasF64", "float64");

  m.def(
      "sparse_deltas",
      [](py::handle base, py::handle targets, double threshold, py::handle weights) {
        return bind::dispatch(base, "base", [&](auto tag) {
          using T = decltype(tag);
          return make_deltas<T>(base, targets, threshold, weights);
        });
      },
      py::arg("base"), py::arg("targets"), py::arg("threshold") = 0.0, py::arg("weights") = py::none(),
      R"doc(Sparse deltas of K targets against one base.

base       (V, 3) float32 or float64 base positions (the dtype of the result)
targets    (K, V, 3) target positions
threshold  rows whose largest |component| of delta is <= threshold are dropped (>= 0)
weights    optional (K, V) per-vertex factors baked into each target's delta
Returns SparseDeltas (float32) or SparseDeltasF64. GIL released while building.)doc");

  py::class_<PySolver>(m, "BlendshapeSolver", R"doc(Bounded blendshape weights:
  min_w |B w - d|^2 + lambda |w|^2 + mu |w - w_prev|^2 + l1 sum|w_i|,  lo <= w <= hi,
by a primal active-set method on the normal equations (B^T B formed and factorised
once; each solve costs one B^T d plus a small QP). Not clamping.

B       (M, K) float64: column i is target i's delta flattened (x, y, z per vertex or marker)
lo, hi  (K,) finite bounds, lo <= hi (slider_min / slider_max)
lambda_, mu, l1  >= 0)doc")
      .def(py::init([](py::handle B, py::handle lo, py::handle hi, double lambda, double mu, double l1) {
             // B is viewed (a C-contiguous float64 B is not copied at all); NaN is found in parallel.
             auto b = bind::batch<double>(B, {-1}, "B", false);
             if (b.single) throw invalid_input("B: expected a 2-d array");
             const Eigen::VectorXd l = vector_of<double>(lo, "lo"), h = vector_of<double>(hi, "hi");
             const auto bm = matrix_of(b);
             std::unique_ptr<PySolver> solver;
             {
               py::gil_scoped_release release;
               solver = std::make_unique<PySolver>(bm, l, h, lambda, mu, l1);
             }
             solver->owner = b.array;
             return solver.release();
           }),
           py::arg("B"), py::arg("lo"), py::arg("hi"), py::arg("lambda_") = 0.0, py::arg("mu") = 0.0,
           py::arg("l1") = 0.0)
      .def(
          "solve",
          [](const PySolver& s, py::handle d, py::handle w_prev) {
            const Eigen::VectorXd dv = vector_of<double>(d, "d");
            const Eigen::VectorXd wp = w_prev.is_none() ? Eigen::VectorXd() : vector_of<double>(w_prev, "w_prev");
            BlendshapeFit f;
            {
              py::gil_scoped_release release;
              f = s.solve(dv, wp);
            }
            return fit_dict(f);
          },
          py::arg("d"), py::arg("w_prev") = py::none(),
          "Solve for the (M,) displacement d; w_prev (K,) is the previous frame's weights (the mu term\n"
          "and the warm start; zeros if None). Returns a dict: weights (K,), objective, residual\n"
          "|B w - d|, iterations, converged.")
      .def(
          "solve_frames",
          [](const PySolver& s, py::handle D, py::handle w_start) {
            const auto db = matrix_batch(D, "D");
            if (db.rows.cols() != s.rows())
              throw invalid_input("D: expected rows of " + std::to_string(s.rows()) + " values, got " +
                                  std::to_string(db.rows.cols()));
            Eigen::VectorXd wp = w_start.is_none() ? Eigen::VectorXd::Zero(s.keys()) : vector_of<double>(w_start, "w_start");
            const auto F = db.size();
            py::array_t<double> W = bind::output<double>(F, {py::ssize_t(s.keys())}, false);
            py::array_t<double> R(F), O(F);
            auto Wm = bind::rows_of(W, F);
            double *r = R.mutable_data(), *o = O.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t f = 0; f < F; ++f) {
                const BlendshapeFit fit = s.solve(db.rows.row(f).transpose(), wp);
                Wm.row(f) = fit.weights.transpose();
                r[f] = fit.residual, o[f] = fit.objective;
                wp = fit.weights;
              }
            }
            return py::make_tuple(W, R, O);
          },
          py::arg("D"), py::arg("w_start") = py::none(),
          "Solve F frames in order, each frame's w_prev the previous result (w_start for the first).\n"
          "D is (F, M). Returns (weights (F, K), residuals (F,), objectives (F,)). GIL released.")
      .def(
          "objective",
          [](const PySolver& s, py::handle w, py::handle d, py::handle w_prev) {
            return s.objective(vector_of<double>(w, "w"), vector_of<double>(d, "d"),
                               w_prev.is_none() ? Eigen::VectorXd() : vector_of<double>(w_prev, "w_prev"));
          },
          py::arg("w"), py::arg("d"), py::arg("w_prev") = py::none(), "The objective at w, evaluated from B.")
      .def_property_readonly("keys", &BlendshapeSolver::keys)
      .def_property_readonly("rows", &BlendshapeSolver::rows)
      .def_property_readonly("lambda_", &BlendshapeSolver::lambda)
      .def_property_readonly("mu", &BlendshapeSolver::mu)
      .def_property_readonly("l1", &BlendshapeSolver::l1)
      .def_property_readonly("normal_matrix", [](const PySolver& s) {
        const Eigen::MatrixXd& H = s.normal_matrix();
        py::array_t<double> out({H.rows(), H.cols()});
        Eigen::Map<Eigen::MatrixXd>(out.mutable_data(), H.rows(), H.cols()) = H;  // symmetric
        return out;
      }, "(K, K) B^T B + (lambda + mu) I (with the tiny ridge)");

  py::class_<PcaBasis>(m, "PcaBasis", "Principal components of samples (see pca()).")
      .def_property_readonly("mean", [](const PcaBasis& b) { return py::array_t<double>(b.mean.size(), b.mean.data()); },
                             "(D,) sample mean")
      .def_property_readonly("components", [](const PcaBasis& b) {
            py::array_t<double> out({b.components.rows(), b.components.cols()});
            std::copy(b.components.data(), b.components.data() + b.components.size(), out.mutable_data());
            return out;
          }, "(k, D) orthonormal principal directions, by decreasing variance")
      .def_property_readonly("eigenvalues", [](const PcaBasis& b) {
            return py::array_t<double>(b.eigenvalues.size(), b.eigenvalues.data());
          }, "(min(N, D),) covariance eigenvalues, descending")
      .def_property_readonly("singular_values", [](const PcaBasis& b) {
            return py::array_t<double>(b.singular_values.size(), b.singular_values.data());
          })
      .def_property_readonly("k", &PcaBasis::size)
      .def_property_readonly("variance_explained", &PcaBasis::variance_explained,
                             "fraction of the total variance the k components explain")
      .def_property_readonly("residual_squared", &PcaBasis::residual_squared,
                             "squared Frobenius error of reconstructing the samples from k components")
      .def("project", [](const PcaBasis& b, py::handle X) {
            const auto xb = matrix_batch(X, "X");
            py::array_t<double> C = bind::output<double>(xb.size(), {py::ssize_t(b.size())}, false);
            auto Cm = bind::rows_of(C, xb.size());
            marionette::pca_project(b, matrix_of(xb), Cm);
            return C;
          }, py::arg("X"), "(N, D) samples -> (N, k) coefficients")
      .def("reconstruct", [](const PcaBasis& b, py::handle C) {
            const auto cb = matrix_batch(C, "C");
            py::array_t<double> X = bind::output<double>(cb.size(), {py::ssize_t(b.mean.size())}, false);
            auto Xm = bind::rows_of(X, cb.size());
            marionette::pca_reconstruct(b, matrix_of(cb), Xm);
            return X;
          }, py::arg("C"), "(N, k) coefficients -> (N, D) samples");

  m.def(
      "pca",
      [](py::handle samples, int k) {
        return bind::dispatch(samples, "samples", [&](auto tag) {
          using T = decltype(tag);
          auto s = bind::batch<T>(samples, {-1}, "samples");
          if (s.single) throw invalid_input("samples: expected a 2-d (N, D) array");
          Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> X(s.array.data(), s.size(),
                                                                                               s.rows.cols());
          py::gil_scoped_release release;
          return marionette::pca<T>(X, k);
        });
      },
      py::arg("samples"), py::arg("k"),
      R"doc(PCA of N samples (rows of an (N, D) float32/float64 array, e.g. flattened shapes): centre,
thin SVD in Eigen (double), sorted eigenvalues, k components (1 <= k <= min(N, D)).
Returns a PcaBasis. GIL released.)doc");

  m.def(
      "lipsync_read",
      [](const py::object& path) {
        const std::string p = py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
        std::vector<marionette::lipsync_cue> cues;
        {
          py::gil_scoped_release release;
          cues = marionette::lipsync_read(p);
        }
        py::list out;
        for (const auto& c : cues) out.append(py::make_tuple(py::str(c.phoneme), c.start, c.end));
        return out;
      },
      py::arg("path"),
      R"doc(Read a lip-sync timing file (simple TSV phoneme/start/end, Rhubarb TSV start/shape or
Rhubarb JSON mouthCues) into [(phoneme, start, end)] in seconds. Bad files raise ValueError
naming 'file:line:' and what is wrong.)doc");
}
