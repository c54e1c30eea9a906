// Bindings for spline cages (marionette/cage; OpenSubdiv code in cage/osd): a smooth parametric surface over a
// control cage -- the Catmull-Clark limit of a polygon cage (OpenSubdiv) or
// bicubic Bezier patches -- and the cage deformer built on it.
//
// Control points are any float array with last dimension 3 (copied to float64);
// deformed mesh positions come back as float32 (#V, 3). Bad input raises
// marionette.native.InvalidInput (a ValueError).
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>

#include "arrays.h"
#include "marionette/cage/bezier_family.h"
#include "marionette/cage/cage_deform.h"
#include "marionette/cage/cage_polygonise.h"
#include "marionette/cage/osd/catmull_clark_family.h"

namespace py = pybind11;
using namespace marionette;
using namespace marionette::cage;
using namespace marionette::cage::osd;
using py::arg;

namespace {

using Family = std::shared_ptr<const SurfaceFamily>;

Rows3<double> points_of(const py::object& obj, const char* name) {
  auto flat = py::module_::import("numpy").attr("reshape")(py::module_::import("numpy").attr("asarray")(obj, "float64"),
                                                         py::make_tuple(-1, 3));
  const auto b = bind::batch<double>(flat, {3}, name);
  return Eigen::Map<const Rows3<double>>(b.array.data(), b.size(), 3);
}

template <typename M>
py::array_t<typename M::Scalar> to_numpy(const M& m) {
  py::array_t<typename M::Scalar> out({py::ssize_t(m.rows()), py::ssize_t(m.cols())});
  Eigen::Map<Eigen::Matrix<typename M::Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      out.mutable_data(), m.rows(), m.cols()) = m;
  return out;
}

py::array_t<int> to_numpy(const Eigen::VectorXi& v) {
  py::array_t<int> out(py::ssize_t(v.size()));
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

// A binding with its family and the prepared patch lookups of its vertices.
struct PyBinding {
  Family family;
  CageBinding binding;
  std::vector<SurfaceFamily::PatchRef> refs;

  PyBinding(Family f, CageBinding b) : family(std::move(f)), binding(std::move(b)) {
    py::gil_scoped_release release;
    cage_prepare(*family, binding, refs);
  }

  py::array_t<float> deform(const py::object& controls) const {
    const CageSurface surface(family, points_of(controls, "controls"));
    auto out = bind::output<float>(binding.faces.size(), {3}, false);
    auto view = bind::rows3(out, binding.faces.size());
    py::gil_scoped_release release;
    cage_deform(surface, binding, refs, view);
    return out;
  }

  py::array_t<float> displace(const py::object& controls, const py::object& base, const py::object& reference,
                              const py::object& weights, const py::object& out_obj) const {
    const CageSurface surface(family, points_of(controls, "controls"));
    const Eigen::Index n = binding.faces.size();
    // float32 (V, 3), copied once if given otherwise; NaN is found by the kernel, in parallel.
    const auto b = bind::points<float>(base, "base"), r = bind::points<float>(reference, "reference");
    require(b.size() == n && r.size() == n, "base and reference need one row per bound vertex");
    py::array_t<float, py::array::c_style | py::array::forcecast> w;
    if (!weights.is_none()) {
      w = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(weights);
      require(bool(w) && w.ndim() == 1 && w.shape(0) == n, "weights: expected one float per bound vertex");
    }
    // out may be base or reference (each row is read before it is written), never a float64 array.
    py::array_t<float> out = bind::out_array<float>(
        out_obj, {py::ssize_t(n), 3}, {{b.array, "base", true}, {r.array, "reference", true}, {w, "weights"}});
    auto view = bind::rows3(out, n);
    const float* wp = weights.is_none() ? nullptr : w.data();
    py::gil_scoped_release release;
    cage_displace(surface, binding, refs, bind::rows3(b), bind::rows3(r), wp, view);
    return out;
  }
};

// An integer array (or sequence) as int32: (N,), or (N, 2) flattened when
// pairs == 2; None or an empty sequence is empty.
Eigen::VectorXi indices(const py::handle& obj, const char* name, int pairs = 1) {
  if (obj.is_none()) return Eigen::VectorXi();
  const py::array a = py::array::ensure(obj);
  if (a && a.size() == 0) return Eigen::VectorXi();
  const py::array checked = bind::numeric_array(obj, name, pairs == 2 ? 2 : 1, true);
  if (pairs == 2 && checked.shape(1) != 2)
    throw invalid_input(std::string(name) + ": expected shape (E, 2), got " + bind::shape_string(checked));
  return bind::int32_vector(checked, name);
}

// Blender creases (N,) in [0, 1] as OpenSubdiv sharpness (see blender_crease_sharpness).
Eigen::VectorXd crease_sharpness(const py::handle& obj, const char* name) {
  if (obj.is_none()) return Eigen::VectorXd();
  const auto b = bind::batch<double>(obj, {}, name);
  if (b.single) throw invalid_input(std::string(name) + ": expected a 1-d array");
  Eigen::VectorXd out(b.size());
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const double c = b.rows(i, 0);
    require(c >= 0 && c <= 1, std::string(name) + ": expected values in [0, 1]");
    out[i] = blender_crease_sharpness(c);
  }
  return out;
}

py::tuple evaluate_py(const Family& f, const py::object& controls, const py::object& faces, const py::object& uv) {
  const CageSurface s(f, points_of(controls, "controls"));
  const auto fa = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(faces);
  require(bool(fa) && fa.ndim() == 1, "faces: expected a 1-d integer array");
  const auto u = bind::batch<double>(uv, {2}, "uv");
  require(u.size() == fa.shape(0), "faces and uv differ in length");
  Rows3<double> P, Du, Dv;
  {
    py::gil_scoped_release release;
    s.evaluate(Eigen::Map<const Eigen::VectorXi>(fa.data(), fa.shape(0)),
               Eigen::Map<const Params>(u.array.data(), u.size(), 2), P, Du, Dv);
  }
  return py::make_tuple(to_numpy(P), to_numpy(Du), to_numpy(Dv));
}

py::tuple polygonise_py(const Family& f, const py::object& controls, int n) {
  const CageSurface s(f, points_of(controls, "controls"));
  Rows3<double> V;
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> Q;
  Params UV;
  Eigen::VectorXi faces;
  {
    py::gil_scoped_release release;
    cage_polygonise(s, n, V, Q, UV, faces);
  }
  return py::make_tuple(to_numpy(V), to_numpy(Q), to_numpy(UV), to_numpy(faces));
}

struct PyLocator {
  Family family;
  std::shared_ptr<const CageLocator> locator;
  PyBinding bind(const py::object& vertices) const {
    const auto v = bind::batch<double>(vertices, {3}, "vertices");
    CageBinding result;
    {
      py::gil_scoped_release release;
      result = locator->bind(Eigen::Map<const Rows3<double>>(v.array.data(), v.size(), 3));
    }
    return PyBinding(family, std::move(result));
  }
};

PyLocator locator_py(const Family& f, const py::object& controls, int grid, int iterations) {
  const CageSurface s(f, points_of(controls, "controls"));
  CageBindOptions o;
  o.grid = grid;
  o.iterations = iterations;
  py::gil_scoped_release release;
  return PyLocator{f, std::make_shared<const CageLocator>(s, o)};
}

// A binding from stored arrays (a saved file): checked against the family.
PyBinding binding_py(const Family& f, const py::object& faces, const py::object& uv, const py::object& offsets) {
  const auto fa = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(faces);
  require(bool(fa) && fa.ndim() == 1, "faces: expected a 1-d integer array");
  const Eigen::Index n = fa.shape(0);
  const auto u = bind::batch<double>(py::module_::import("numpy").attr("asarray")(uv, "float64"), {2}, "uv");
  const auto o = bind::batch<double>(py::module_::import("numpy").attr("asarray")(offsets, "float64"), {3}, "offsets");
  require(u.size() == n && o.size() == n, "faces, uv and offsets differ in length");
  CageBinding b;
  b.faces = Eigen::Map<const Eigen::VectorXi>(fa.data(), n);
  b.uv = Eigen::Map<const Params>(u.array.data(), n, 2);
  b.offsets = Eigen::Map<const Rows3<double>>(o.array.data(), n, 3);
  const int nf = f->num_faces();
  for (Eigen::Index i = 0; i < n; ++i)
    require(b.faces[i] >= 0 && b.faces[i] < nf, "faces: index " + std::to_string(b.faces[i]) + " outside this cage's " +
                                                    std::to_string(nf) + " faces (the cage changed since binding)");
  require((b.uv.array() >= 0).all() && (b.uv.array() <= 1).all(), "uv: expected values in [0, 1]");
  return PyBinding(f, std::move(b));
}

}  // namespace

void bind_cage(py::module_& m) {
  py::class_<SurfaceFamily, std::shared_ptr<SurfaceFamily>>(m, "CageSurface", R"doc(
The topology of a spline cage. Faces are ptex faces (Catmull-Clark: a quad is one
face, an n-gon or triangle n sub-faces) or Bezier patches, each over (u, v) in [0, 1]^2.
Methods take the control points (num_controls, 3) (any shape ending in 3).)doc")
      .def_property_readonly("num_faces", &SurfaceFamily::num_faces)
      .def_property_readonly("num_controls", &SurfaceFamily::num_controls)
      .def("evaluate", &evaluate_py, arg("controls"), arg("faces"), arg("uv"),
           "Positions, d/du and d/dv (each (N, 3) float64) at faces (N,) and uv (N, 2).")
      .def("polygonise", &polygonise_py, arg("controls"), arg("subdivisions"),
           R"doc((vertices (F(n+1)^2, 3), quads (F n^2, 4), uv (F(n+1)^2, 2), faces (F(n+1)^2,)):
each face sampled on an (n+1)^2 grid, vertices not welded across faces, uv per face.)doc")
      .def("locator", &locator_py, arg("controls"), arg("grid") = 12, arg("iterations") = 16,
           "A closest-point search structure over the surface with these controls (rest pose); "
           "its .bind(vertices) may be called on chunks of a large mesh.")
      .def(
          "bind",
          [](const Family& f, const py::object& controls, const py::object& vertices, int grid, int iterations) {
            return locator_py(f, controls, grid, iterations).bind(vertices);
          },
          arg("controls"), arg("vertices"), arg("grid") = 12, arg("iterations") = 16,
          "Bind mesh vertices (V, 3) to their closest surface points; returns a CageBinding.")
      .def("binding", &binding_py, arg("faces"), arg("uv"), arg("offsets"),
           "A CageBinding from stored faces (V,), uv (V, 2) and offsets (V, 3), checked against this cage.");

  py::class_<PyLocator>(m, "CageLocator", "Closest points on a cage surface (best-first search over face boxes + Newton).")
      .def("bind", &PyLocator::bind, arg("vertices"), "Bind vertices (V, 3); returns a CageBinding.");

  py::class_<CatmullClarkFamily, SurfaceFamily, std::shared_ptr<CatmullClarkFamily>>(m, "CatmullClarkCage", R"doc(
Catmull-Clark limit surface of a polygon cage, evaluated by OpenSubdiv.

vertex_count, face_sizes (F,), face_vertices (sum of sizes,); crease_edges (E, 2)
vertex pairs with crease_values (E,) in Blender's 0..1 edge crease, mapped to
OpenSubdiv sharpness 10 * crease^2 as Blender's subsurf does; corner_vertices (K,)
with corner_values (K,): Blender's vertex creases, mapped the same way. keep_corners=True is
Blender's boundary_smooth='PRESERVE_CORNERS' (False: 'ALL'). Raises InvalidInput on
non-manifold or malformed topology.)doc")
      .def(py::init([](int nv, py::handle sizes, py::handle verts, py::handle edges, py::handle creases,
                       py::handle corners, py::handle corner_creases, int isolation, bool keep_corners) {
             const Eigen::VectorXi s = indices(sizes, "face_sizes"), v = indices(verts, "face_vertices");
             const Eigen::VectorXi c = indices(corners, "corner_vertices");
             const Eigen::VectorXi e = indices(edges, "crease_edges", 2);
             const Eigen::VectorXd cs = crease_sharpness(creases, "crease_values");
             const Eigen::VectorXd ks = crease_sharpness(corner_creases, "corner_values");
             CatmullClarkOptions o;
             o.isolation = isolation;
             o.keep_corners = keep_corners;
             const Eigen::Map<const CatmullClarkFamily::IndexPairs> pairs(e.data(), e.size() / 2, 2);
             py::gil_scoped_release release;
             return std::make_shared<CatmullClarkFamily>(nv, s, v, pairs, cs, c, ks, o);
           }),
           arg("vertex_count"), arg("face_sizes"), arg("face_vertices"), arg("crease_edges") = py::none(),
           arg("crease_values") = py::none(), arg("corner_vertices") = py::none(), arg("corner_values") = py::none(),
           arg("isolation") = 6, arg("keep_corners") = true)
      .def("base_face", &CatmullClarkFamily::base_face, arg("ptex_face"));

  py::class_<BezierFamily, SurfaceFamily, std::shared_ptr<BezierFamily>>(m, "BezierCage", R"doc(
A cage of bicubic Bezier patches; controls are (patches, 4, 4, 3), b[f][i][j] with i along u.)doc")
      .def(py::init<int>(), arg("patch_count"));

  py::class_<PyBinding>(m, "CageBinding", "Mesh vertices bound to a cage surface: face, uv and offset (a, b, c), p = S + a Du + b Dv + c N, N = Du x Dv / sqrt|Du x Dv|.")
      .def("deform", &PyBinding::deform, arg("controls"), "Deformed vertex positions (V, 3) float32.")
      .def("displace", &PyBinding::displace, arg("controls"), arg("base"), arg("reference"), arg("weights") = py::none(),
           arg("out") = py::none(),
           "base + weights * (deform(controls) - reference), all float32 (V, 3) (weights (V,) or None), in one "
           "pass; with reference = deform(rest controls), an unmoved cage returns base exactly.")
      .def_property_readonly("faces", [](const PyBinding& b) { return to_numpy(b.binding.faces); })
      .def_property_readonly("uv", [](const PyBinding& b) { return to_numpy(b.binding.uv); })
      .def_property_readonly("offsets", [](const PyBinding& b) { return to_numpy(b.binding.offsets); })
      .def_property_readonly(
          "distances",
          [](const PyBinding& b) {
            py::array_t<double> out(py::ssize_t(b.binding.distances.size()));
            std::copy(b.binding.distances.data(), b.binding.distances.data() + b.binding.distances.size(),
                      out.mutable_data());
            return out;
          },
          "Distances (V,) to the closest surface points, from bind() (empty for a stored binding).");
}
