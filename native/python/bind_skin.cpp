// Bindings for skinning: marionette.native.SkinInfluences, skin_influences,
// skin_matrices, skin_dual_quaternions, lbs, dqs and skin_blend.
#include <Python.h>

#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "arrays.h"
#include "marionette/deform/dqs.h"
#include "marionette/deform/lbs.h"
#include "marionette/deform/skin_blend.h"
#include "marionette/deform/skin_dual_quaternions.h"
#include "marionette/deform/skin_influences.h"
#include "marionette/deform/skin_matrices.h"

namespace py = pybind11;
namespace bind = marionette::bind;
using marionette::invalid_input;
using marionette::SkinInfluences;
using marionette::SkinTransforms;

namespace {

Eigen::VectorXf float32_vector(const py::array& a) {
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  return Eigen::Map<const Eigen::VectorXf>(f.data(), f.size());
}

SkinInfluences make_influences(const py::handle& offsets, const py::handle& bones, const py::handle& weights,
                               int bone_count, bool normalize) {
  const bool dense = offsets.is_none();
  const py::array b = bind::numeric_array(bones, "bones", dense ? 2 : 1, true);
  const py::array w = bind::numeric_array(weights, "weights", dense ? 2 : 1, false);
  Eigen::VectorXi off;
  if (dense) {  // (V, k) tables: offsets 0, k, 2k, ...
    if (b.shape(0) != w.shape(0) || b.shape(1) != w.shape(1))
      throw invalid_input("skin_influences: bones " + bind::shape_string(b) + " and weights " +
                          bind::shape_string(w) + " differ in shape");
    if (b.size() > std::numeric_limits<int>::max()) throw invalid_input("skin_influences: too many influences");
    const auto k = static_cast<int>(b.shape(1));
    off.resize(b.shape(0) + 1);
    for (Eigen::Index v = 0; v < off.size(); ++v) off[v] = static_cast<int>(v) * k;
  } else {
    off = bind::int32_vector(bind::numeric_array(offsets, "offsets", 1, true), "offsets");
  }
  const Eigen::VectorXi bi = bind::int32_vector(b, "bones");
  const Eigen::VectorXf wf = float32_vector(w);
  py::gil_scoped_release release;
  return marionette::skin_influences(off, bi, wf, bone_count, normalize);
}

// A read-only numpy view of a vector owned by `owner` (kept alive by the view).
template <typename V>
py::array view_of(const V& v, py::handle owner) {
  using S = typename V::Scalar;
  py::array a(py::dtype::of<S>(), {v.size()}, {py::ssize_t(sizeof(S))}, v.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// (B, 4, 4) or (4, 4) matrices as #B by 16 rows, float64 (converted if need be).
struct Matrices {
  bind::Batch<double> batch;
  Eigen::Map<const SkinTransforms> rows() const { return {batch.array.data(), batch.size(), 16}; }
};
Matrices matrices(const py::handle& obj, const char* name) { return {bind::batch<double>(obj, {4, 4}, name)}; }

// #V blend factors: a (V,) array, or one number for every vertex.
template <typename T>
Eigen::Matrix<T, Eigen::Dynamic, 1> blend_factors(const py::handle& obj, Eigen::Index n) {
  if (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj))
    return Eigen::Matrix<T, Eigen::Dynamic, 1>::Constant(n, static_cast<T>(py::cast<double>(obj)));
  const auto b = bind::batch<T>(obj, {}, "blend", false);
  if (b.single) throw invalid_input("blend: expected shape (V,) or a number");
  return Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>(b.array.data(), b.size());
}

enum class Kind { lbs, dqs, blend };

template <typename T>
py::object skin(Kind kind, const py::handle& rest, const py::handle& skin_matrices, const SkinInfluences& W,
                const py::handle& blend, const py::handle& normals, const py::handle& out,
                const py::handle& normals_out) {
  // Finiteness is checked by the kernel, in the same pass over the data.
  const auto V = bind::batch<T>(rest, {3}, "rest", false);
  const Matrices M = matrices(skin_matrices, "skin_matrices");
  const bool with_normals = !normals.is_none();
  const py::array_t<T> none(std::vector<py::ssize_t>{0, 3});
  const auto N = bind::batch<T>(with_normals ? normals : none, {3}, "normals", false);
  if (with_normals && (N.size() != V.size() || N.single != V.single))
    throw invalid_input("normals: expected shape " + bind::shape_string(V.array) + ", got " +
                        bind::shape_string(N.array));
  if (!with_normals && !normals_out.is_none()) throw invalid_input("normals_out: given without normals");
  // out may be rest and normals_out may be normals (in place); no other sharing.
  py::array_t<T> U = bind::out_array<T>(out, bind::shape_of(V), {{V.array, "rest", true}, {N.array, "normals"}});
  py::array_t<T> NU = with_normals ? bind::out_array<T>(normals_out, bind::shape_of(N),
                                                         {{N.array, "normals", true}, {V.array, "rest"}, {U, "out"}},
                                                         "normals_out")
                                   : none;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> b =
      kind == Kind::blend ? blend_factors<T>(blend, V.size()) : Eigen::Matrix<T, Eigen::Dynamic, 1>();
  const auto Vm = bind::rows3(V), Nm = bind::rows3(N);
  auto Um = bind::rows3(U, V.size());
  auto NUm = bind::rows3(NU, N.size());
  const auto Mm = M.rows();
  {
    py::gil_scoped_release release;
    if (kind == Kind::lbs) marionette::lbs<T>(Vm, Nm, Mm, W, Um, NUm);
    else if (kind == Kind::dqs) marionette::dqs<T>(Vm, Nm, Mm, W, Um, NUm);
    else marionette::skin_blend<T>(Vm, Nm, Mm, W, b, Um, NUm);
  }
  if (!with_normals) return std::move(U);
  return py::make_tuple(U, NU);
}

void def_skin(py::module_& m, const char* name, Kind kind, const char* doc) {
  m.def(
      name,
      [kind](py::handle rest, py::handle skin_matrices, const SkinInfluences& influences, py::handle normals,
             py::handle out, py::handle normals_out) {
        return bind::dispatch(rest, "rest", [&](auto tag) {
          using T = decltype(tag);
          return skin<T>(kind, rest, skin_matrices, influences, py::none(), normals, out, normals_out);
        });
      },
      py::arg("rest"), py::arg("skin_matrices"), py::arg("influences"), py::arg("normals") = py::none(),
      py::arg("out") = py::none(), py::arg("normals_out") = py::none(), doc);
}

constexpr const char* kShapes = R"doc(
rest           (V, 3) float32 or float64 rest positions (viewed without copying when
               C-contiguous), in the space the skin matrices act in (mesh object space)
skin_matrices  (B, 4, 4) affine skinning matrices M_i = H_i B_i^-1 (see skin_matrices)
influences     a SkinInfluences table for V vertices and B bones (see skin_influences)
normals        optional (V, 3) rest normals, rest's dtype preferred
out            optional C-contiguous writeable array of rest's dtype and shape (may be rest)
normals_out    optional array like out for the normals (may be normals)

Returns the (V, 3) deformed positions (rest's dtype), or (positions, unit normals) when
normals are given. Vertices without influences stay at rest. Multithreaded, GIL
released. Raises InvalidInput on bad input (sizes, NaN, non-affine matrices).)doc";

}  // namespace

void bind_skin(py::module_& m) {
  py::class_<SkinInfluences>(m, "SkinInfluences", R"doc(A checked vertex -> bone influence table
(compressed rows), made by skin_influences(). Vertex v is influenced by
bones[offsets[v]:offsets[v+1]] with those weights, sorted by decreasing weight;
zero weights are dropped. The arrays are read-only views.)doc")
      .def_property_readonly("vertex_count", &SkinInfluences::vertex_count)
      .def_property_readonly("bone_count", &SkinInfluences::bone_count)
      .def_property_readonly("influence_count", &SkinInfluences::influence_count)
      .def_property_readonly("max_influences", &SkinInfluences::max_influences)
      .def_property_readonly("normalized", &SkinInfluences::normalized)
      .def_property_readonly("offsets", [](py::object self) { return view_of(self.cast<const SkinInfluences&>().offsets(), self); },
                             "(V + 1,) int32 row starts")
      .def_property_readonly("bones", [](py::object self) { return view_of(self.cast<const SkinInfluences&>().bones(), self); },
                             "(I,) int32 bone indices")
      .def_property_readonly("weights", [](py::object self) { return view_of(self.cast<const SkinInfluences&>().weights(), self); },
                             "(I,) float32 weights (summing to one per vertex when normalized)")
      .def_property_readonly(
          "rest_vertices",
          [](const SkinInfluences& W) {
            py::array_t<bool> rest(W.vertex_count());
            auto r = rest.mutable_unchecked<1>();
            for (Eigen::Index v = 0; v < W.vertex_count(); ++v) r(v) = W.offsets()[v] == W.offsets()[v + 1];
            return rest;
          },
          "(V,) bool: vertices with no influence, which the kernels leave at rest")
      .def("__repr__", [](const SkinInfluences& W) {
        return "<SkinInfluences " + std::to_string(W.vertex_count()) + " vertices, " + std::to_string(W.bone_count()) +
               " bones, " + std::to_string(W.influence_count()) + " influences (at most " +
               std::to_string(W.max_influences()) + " per vertex)>";
      });

  m.def("skin_influences", &make_influences, py::arg("offsets"), py::arg("bones"), py::arg("weights"),
        py::arg("bone_count"), py::arg("normalize") = true,
        R"doc(Build the influence table of a skin once, at bind time.

offsets     (V + 1,) integer row starts: offsets[0] = 0, non-decreasing, offsets[V] = I;
            or None, with bones and weights of shape (V, k): k influences per vertex
bones       (I,) (or (V, k)) integer bone indices in [0, bone_count)
weights     (I,) (or (V, k)) weights, finite and >= 0; zeros are dropped
bone_count  B, the number of skin matrices the kernels will be given
normalize   divide each vertex's weights by their sum (as Blender's Armature modifier
            does); a vertex whose weights sum to 0 gets no influence and stays at rest

Returns a SkinInfluences. Raises InvalidInput on bad input.)doc");

  m.def(
      "skin_matrices",
      [](py::handle pose, py::handle bind_inverse) {
        const Matrices H = matrices(pose, "pose"), B = matrices(bind_inverse, "bind_inverse");
        py::array_t<double> out = bind::output<double>(H.batch.size(), {4, 4}, H.batch.single);
        Eigen::Map<SkinTransforms> M(out.mutable_data(), H.batch.size(), 16);
        marionette::skin_matrices(H.rows(), B.rows(), M);
        return out;
      },
      py::arg("pose"), py::arg("bind_inverse"),
      R"doc(Skinning matrices M_i = pose_i @ bind_inverse_i, float64.

pose          (B, 4, 4) posed bone matrices H_i, affine; for Blender in mesh object space:
              mesh.matrix_world^-1 @ arm.matrix_world @ pose_bone.matrix
bind_inverse  (B, 4, 4) inverse bind matrices B_i^-1, affine; for Blender:
              bone.matrix_local^-1 @ arm.matrix_world^-1 @ mesh.matrix_world

Returns (B, 4, 4) float64 ((4, 4) for single matrices). Raises InvalidInput on bad input.)doc");

  m.def(
      "skin_dual_quaternions",
      [](py::handle skin_matrices) {
        const Matrices M = matrices(skin_matrices, "skin_matrices");
        const auto n = M.batch.size();
        py::array_t<double> Q = bind::output<double>(n, {8}, M.batch.single);
        py::array_t<double> S = bind::output<double>(n, {3, 3}, M.batch.single);
        Eigen::Map<marionette::DualQuatRows> Qm(Q.mutable_data(), n, 8);
        Eigen::Map<marionette::StretchRows> Sm(S.mutable_data(), n, 9);
        marionette::skin_dual_quaternions(M.rows(), Qm, Sm);
        return py::make_tuple(Q, S);
      },
      py::arg("skin_matrices"),
      R"doc(Split skinning matrices as DQS uses them: M v = R (S v) + t, A = R S the polar
decomposition of the linear part.

skin_matrices  (B, 4, 4) affine

Returns (dual_quaternions (B, 8): real (w, x, y, z) with w >= 0, then dual (w, x, y, z),
stretch (B, 3, 3): S, exactly the identity for rigid bones).)doc");

  def_skin(m, "lbs", Kind::lbs,
                 (std::string("Linear blend skinning: u = sum_i w_i M_i v; normals by the cofactor of\n"
                              "the blended 3x3 (the inverse transpose), renormalised.\n") +
                  kShapes)
                     .c_str());
  def_skin(m, "dqs", Kind::dqs,
                 (std::string("Dual quaternion skinning (Kavan et al. 2008), signs taken against each vertex's\n"
                              "largest-weight bone; non-rigid bones as Maya's dqsSupportNonRigid: the\n"
                              "weighted mean stretch is applied first, then the blended rigid motion.\n"
                              "Blender's preserve-volume blends in armature space: where the mesh -> armature\n"
                              "map is not a similarity, pass rest and matrices in armature space to match it.\n") +
                  kShapes)
                     .c_str());
  m.def(
      "skin_blend",
      [](py::handle rest, py::handle skin_matrices, const SkinInfluences& influences, py::handle blend,
         py::handle normals, py::handle out, py::handle normals_out) {
        return bind::dispatch(rest, "rest", [&](auto tag) {
          using T = decltype(tag);
          return skin<T>(Kind::blend, rest, skin_matrices, influences, blend, normals, out, normals_out);
        });
      },
      py::arg("rest"), py::arg("skin_matrices"), py::arg("influences"), py::arg("blend"),
      py::arg("normals") = py::none(), py::arg("out") = py::none(), py::arg("normals_out") = py::none(),
      (std::string("Per-vertex mix (1 - b) lbs + b dqs in one pass; normals mixed, then renormalised.\n"
                   "blend          (V,) factors in [0, 1] (0: LBS, 1: DQS), or one number for all\n") +
       kShapes)
          .c_str());
}
