// Bindings for the IK solvers (marionette/ik/*.h): an IKChain class, forward
// kinematics and the Jacobian, CCD, Jacobian IK, analytic limb IK and trajectory
// following. Chains and results are float64 (float32 inputs are converted).
// Angles are (N, 3) arrays: (x, y, z) radians per bone, relative to rest, with the
// joint rotation Rx @ Rz @ Ry, i.e. Blender's Euler((x, y, z), 'YZX'). Bad input
// raises marionette.native.InvalidInput (a ValueError). Solves release the GIL.
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "arrays.h"
#include "marionette/ik/ccd.h"
#include "marionette/ik/follow_trajectory.h"
#include "marionette/ik/forward_kinematics.h"
#include "marionette/ik/jacobian.h"
#include "marionette/ik/jacobian_ik.h"
#include "marionette/ik/joint_rotation.h"
#include "marionette/ik/limb_ik.h"
#include "marionette/ik/straightened.h"

namespace py = pybind11;
namespace bind = marionette::bind;
namespace ik = marionette::ik;
using namespace pybind11::literals;
using marionette::invalid_input;
using marionette::require;
using marionette::Rows3;

namespace {

using Chain = ik::Chain<double>;
using Vector = ik::Vector<double>;
using Vec3 = Eigen::Vector3d;

// #3N angles from an (N, 3) or (3N,) array; empty for None (the rest pose).
Vector angles_arg(const Chain& chain, const py::object& obj, const char* name) {
  if (obj.is_none()) return Vector();
  auto b = bind::batch<double>(obj, {-1}, name);
  require(b.rows.size() == chain.dofs(), std::string(name) + ": expected (" + std::to_string(chain.bones()) +
                                             ", 3) angles, got " + std::to_string(b.rows.size()) + " values");
  return Eigen::Map<const Vector>(b.rows.data(), chain.dofs());
}

Vec3 point_arg(const py::object& obj, const char* name) {
  // A tuple of 3 floats (mathutils' Vector[:], what the add-on passes) without a numpy array.
  if (PyTuple_CheckExact(obj.ptr()) && PyTuple_GET_SIZE(obj.ptr()) == 3) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) p(k) = PyFloat_AsDouble(PyTuple_GET_ITEM(obj.ptr(), k));
    if (PyErr_Occurred()) throw py::error_already_set();
    require(p.allFinite(), std::string(name) + ": contains NaN or infinite values");
    return p;
  }
  auto b = bind::batch<double>(obj, {3}, name);
  require(b.single, std::string(name) + ": expected one point of shape (3,)");
  return b.rows.row(0).transpose();
}

std::optional<Vec3> optional_point(const py::object& obj, const char* name) {
  if (obj.is_none()) return std::nullopt;
  return point_arg(obj, name);
}

std::optional<Eigen::Matrix3d> rotation_arg(const py::object& obj) {
  if (obj.is_none()) return std::nullopt;
  auto b = bind::batch<double>(obj, {3, 3}, "target_rotation");
  require(b.single, "target_rotation: expected one (3, 3) rotation matrix");
  return Eigen::Matrix3d(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(b.rows.data()));
}

py::array_t<double> as_rows(const Eigen::Ref<const Vector>& v, py::ssize_t cols) {
  py::array_t<double> out({v.size() / cols, cols});
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

// (N, 3) views of the per-DOF settings.
py::array_t<bool> bool_rows(const Eigen::Array<bool, Eigen::Dynamic, 1>& v) {
  py::array_t<bool> out({v.size() / 3, py::ssize_t(3)});
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

void set_bools(Chain& c, Eigen::Array<bool, Eigen::Dynamic, 1>& field, const py::object& obj, const char* name) {
  auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
  require(a && a.size() == c.dofs() && (a.ndim() == 1 || (a.ndim() == 2 && a.shape(1) == 3)),
          std::string(name) + ": expected (" + std::to_string(c.bones()) + ", 3) booleans");
  std::copy(a.data(), a.data() + a.size(), field.data());
}

void set_values(Chain& c, Vector& field, const py::object& obj, const char* name) {
  const Vector v = angles_arg(c, obj, name);
  require(v.size() == c.dofs(), std::string(name) + ": expected (" + std::to_string(c.bones()) + ", 3) values");
  const Vector old = field;
  field = v;
  try {
    ik::validate_chain(c);
  } catch (...) {
    field = old;
    throw;
  }
}

Chain chain_from(const py::object& matrices, const py::object& lengths, bool frames) {
  auto M = bind::batch<double>(matrices, {4, 4}, frames ? "frames" : "rest");
  auto l = bind::batch<double>(lengths, {}, "lengths");
  const ik::MatrixRows<double> rows = M.rows;
  const Vector len = Eigen::Map<const Vector>(l.rows.data(), l.rows.size());
  return frames ? ik::chain_from_rest_frames<double>(rows, len) : ik::make_chain<double>(rows, len);
}

ik::JacobianMethod jacobian_method(const std::string& name) {
  if (name == "dls") return ik::JacobianMethod::dls;
  if (name == "left_pinv") return ik::JacobianMethod::left_pinv;
  if (name == "right_pinv") return ik::JacobianMethod::right_pinv;
  if (name == "sdls") return ik::JacobianMethod::sdls;
  throw invalid_input("method must be 'dls', 'left_pinv', 'right_pinv' or 'sdls', got '" + name + "'");
}

const char* method_name(ik::JacobianMethod method) {
  switch (method) {
    case ik::JacobianMethod::left_pinv: return "left_pinv";
    case ik::JacobianMethod::right_pinv: return "right_pinv";
    case ik::JacobianMethod::sdls: return "sdls";
    default: return "dls";
  }
}

int bend_axis(const std::string& name) {
  if (name == "X" || name == "x") return 0;
  if (name == "Z" || name == "z") return 2;
  throw invalid_input("bend_axis must be 'X' or 'Z', got '" + name + "'");
}

const char* result_doc = R"doc(
The result of an IK solve.

angles:            (N, 3) joint angles (x, y, z) radians relative to rest; as Blender Euler
                   angles in rotation_mode 'YZX'.
rotations:         (N, 4) the same as unit quaternions (w, x, y, z), for rotation_mode
                   'QUATERNION' (pose_bone.rotation_quaternion).
error:             distance from the end effector to the target.
orientation_error: angle (radians) to the target rotation, 0 without one.
iterations:        iterations used (CCD: sweeps).
converged:         error (and orientation_error) within the tolerance.)doc";

}  // namespace

void bind_ik(py::module_& m) {
  py::class_<ik::SolveResult<double>>(m, "IKResult", result_doc)
      .def_property_readonly("angles", [](const ik::SolveResult<double>& r) { return as_rows(r.angles, 3); })
      .def_property_readonly("rotations",
                             [](const ik::SolveResult<double>& r) {
                               const Vector flat = Eigen::Map<const Vector>(r.rotations.data(), r.rotations.size());
                               return as_rows(flat, 4);
                             })
      .def_readonly("error", &ik::SolveResult<double>::error)
      .def_readonly("orientation_error", &ik::SolveResult<double>::orientation_error)
      .def_readonly("iterations", &ik::SolveResult<double>::iterations)
      .def_readonly("converged", &ik::SolveResult<double>::converged)
      .def("__repr__", [](const ik::SolveResult<double>& r) {
        return "IKResult(error=" + std::to_string(r.error) + ", iterations=" + std::to_string(r.iterations) +
               ", converged=" + (r.converged ? "True" : "False") + ")";
      });

  py::class_<Chain>(m, "IKChain", R"doc(
A chain of N bones from root to tip, each a ball joint with three revolute DOFs (about its
local X, Y, Z) and Blender's per-bone IK settings. Bones point along their local +Y.

IKChain(rest, lengths)
  rest:    (N, 4, 4) rigid parent-relative rest transforms: bone i's rest head frame in its
           parent's TAIL frame (the head frame moved by (0, length, 0)); bone 0's in chain
           space, the space targets are given in. A connected bone has zero translation.
  lengths: (N,) bone lengths (> 0).
Posed: head_i = tail_{i-1} @ rest_i @ R(angles_i), R = Rx @ Rz @ Ry (Blender Euler 'YZX'),
exactly pose_bone.matrix_basis's rotation. The end effector is the last bone's tail.

Per-DOF settings, each (N, 3) for axes (x, y, z), as pose bones' IK settings:
  locked     lock_ik_x/y/z: the DOF keeps its starting value (limits do not apply)
  limited    use_ik_limit_x/y/z
  limits_min, limits_max   ik_min_x..ik_max_z (radians, min <= max)
  stiffness  ik_stiffness_x/y/z in [0, 1): the DOF moves (1 - stiffness) as much
Limits apply to the three angles above; Blender's own solver limits a swing-twist split
instead (the same to first order, exactly when at most one of X, Z is free).)doc")
      .def(py::init([](const py::object& rest, const py::object& lengths) { return chain_from(rest, lengths, false); }),
           "rest"_a, "lengths"_a)
      .def_static(
          "from_rest_frames",
          [](const py::object& frames, const py::object& lengths) { return chain_from(frames, lengths, true); },
          "frames"_a, "lengths"_a, R"doc(
A chain from rest head frames in chain space, e.g. Blender's bone.matrix_local (armature
space) of the chain's bones, root first. frames: (N, 4, 4) rigid; lengths: (N,).)doc")
      .def_property_readonly("bones", &Chain::bones, "N, the number of bones")
      .def_property_readonly("dofs", &Chain::dofs, "3 N")
      .def_property_readonly("reach", [](const Chain& c) { return ik::reach(c); },
                             "length of the straightened chain (bones and the offsets between them)")
      .def_property(
          "locked", [](const Chain& c) { return bool_rows(c.locked); },
          [](Chain& c, const py::object& v) { set_bools(c, c.locked, v, "locked"); }, "(N, 3) bool")
      .def_property(
          "limited", [](const Chain& c) { return bool_rows(c.limited); },
          [](Chain& c, const py::object& v) { set_bools(c, c.limited, v, "limited"); ik::validate_chain(c); },
          "(N, 3) bool")
      .def_property(
          "limits_min", [](const Chain& c) { return as_rows(c.min, 3); },
          [](Chain& c, const py::object& v) { set_values(c, c.min, v, "limits_min"); }, "(N, 3) radians")
      .def_property(
          "limits_max", [](const Chain& c) { return as_rows(c.max, 3); },
          [](Chain& c, const py::object& v) { set_values(c, c.max, v, "limits_max"); }, "(N, 3) radians")
      .def_property(
          "stiffness", [](const Chain& c) { return as_rows(c.stiffness, 3); },
          [](Chain& c, const py::object& v) { set_values(c, c.stiffness, v, "stiffness"); }, "(N, 3) in [0, 1)")
      .def("forward",
           [](const Chain& c, const py::object& angles) {
             const Vector a = angles_arg(c, angles, "angles");
             Rows3<double> P(c.bones() + 1, 3);
             ik::forward_kinematics<double>(c, a.size() ? a : Vector::Zero(c.dofs()), P);
             const Vector flat = Eigen::Map<const Vector>(P.data(), P.size());
             return as_rows(flat, 3);
           },
           "angles"_a = py::none(), "(N+1, 3) joint positions (bone heads, then the end effector) for (N, 3) angles "
                                    "(None: the rest pose)")
      .def("frames",
           [](const Chain& c, const py::object& angles) {
             const Vector a = angles_arg(c, angles, "angles");
             ik::Pose<double> pose;
             ik::forward_kinematics<double>(c, a.size() ? a : Vector::Zero(c.dofs()), pose);
             py::array_t<double> out({c.bones(), Eigen::Index(4), Eigen::Index(4)});
             auto M = out.mutable_unchecked<3>();
             for (Eigen::Index i = 0; i < c.bones(); ++i)
               for (int r = 0; r < 4; ++r)
                 for (int k = 0; k < 4; ++k)
                   M(i, r, k) = r == 3 ? (k == 3 ? 1.0 : 0.0) : k == 3 ? pose.joints(r, i) : pose.frames[i](r, k);
             return out;
           },
           "angles"_a = py::none(), "(N, 4, 4) chain-space posed head frames (pose_bone.matrix in chain space)")
      .def("jacobian",
           [](const Chain& c, const py::object& angles, bool orientation) {
             const Vector a = angles_arg(c, angles, "angles");
             Eigen::MatrixXd J(orientation ? 6 : 3, c.dofs());
             ik::jacobian<double>(c, a.size() ? a : Vector::Zero(c.dofs()), orientation, J);
             py::array_t<double> out({J.rows(), J.cols()});
             Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(),
                                                                                                 J.rows(), J.cols()) = J;
             return out;
           },
           "angles"_a = py::none(), "orientation"_a = false,
           "(3, 3N) d(end effector)/d(angles), column 3 i + a for bone i's axis a; (6, 3N) with the end frame's "
           "angular velocity rows");

  const ik::CcdOptions<double> cd;
  m.def("solve_ccd",
        [](const Chain& c, const py::object& target, const py::object& angles0, int iterations, double tolerance,
           double max_angle, double min_angle, bool ball_joints) {
          const Vec3 t = point_arg(target, "target");
          const Vector a = angles_arg(c, angles0, "angles0");
          ik::CcdOptions<double> o{iterations, tolerance, max_angle, min_angle, ball_joints};
          py::gil_scoped_release release;
          return ik::ccd<double>(c, t, a, o);
        },
        "chain"_a, "target"_a, "angles0"_a = py::none(), "iterations"_a = cd.max_iterations,
        "tolerance"_a = cd.tolerance, "max_angle"_a = cd.max_angle, "min_angle"_a = cd.min_angle,
        "ball_joints"_a = cd.ball_joints, R"doc(
Cyclic coordinate descent toward target (3,) in chain space, from angles0 ((N, 3), None: rest).
Sweeps tip to root; free joints turn by the aligning rotation, others per DOF about its axis,
within limits and scaled by (1 - stiffness). iterations: sweeps; tolerance: distance;
max_angle: damping, the largest turn of one step (radians); min_angle: smaller steps are
skipped; ball_joints=False: per-DOF steps everywhere. Returns an IKResult.)doc");

  using Options = ik::JacobianOptions<double>;
  py::class_<Options> options_class(m, "JacobianOptions", R"doc(
The options of solve_jacobian and JacobianSolver. JacobianOptions(**fields) sets any of
the fields below by name (the others keep their defaults); unknown names raise TypeError.

method:          'dls' (damped least squares, adaptive damping), 'right_pinv' (J^T (J J^T)^+),
                 'left_pinv' ((J^T J)^+ J^T, by complete orthogonal decomposition) or 'sdls'
                 (Buss & Kim's selectively damped least squares).
iterations, tolerance: the iteration cap and the distance to the target that stops.
damping, singular_region, max_target_step: fractions of chain.reach; damping is lambda
(the largest, when adaptive_damping: it grows as the smallest singular value falls below
singular_region, and with error_damping * |dx|). rcond: pseudo-inverse cutoff.
max_step_angle:  the largest change of one DOF per iteration (radians).
rest_pull:       null-space gain in [0, 1]: (J^+ J - I)(theta - theta0) pulls toward rest_angles
                 ((N, 3), None: the rest pose) without moving the end effector; iterations go
                 on until every step is below rest_tolerance.
orientation_weight, orientation_tolerance: the rotation rows (with a target_rotation).
sdls_max_angle:  SDLS's largest joint change per singular direction.)doc");
  m.def("solve_jacobian",
        [](const Chain& c, const py::object& target, const py::object& angles0, const py::object& target_rotation,
           const Options* options) {
          const Vec3 t = point_arg(target, "target");
          const Vector a = angles_arg(c, angles0, "angles0");
          const std::optional<Eigen::Matrix3d> R = rotation_arg(target_rotation);
          const Options o = options ? *options : Options();
          py::gil_scoped_release release;
          return ik::jacobian_ik<double>(c, t, a, o, R);
        },
        "chain"_a, "target"_a, "angles0"_a = py::none(), "target_rotation"_a = py::none(),
        "options"_a = py::none(), R"doc(Jacobian IK toward target (3,) in chain space, from angles0 ((N, 3), None: rest).

method:          'dls' (damped least squares, adaptive damping), 'right_pinv' (J^T (J J^T)^+),
                 'left_pinv' ((J^T J)^+ J^T, by complete orthogonal decomposition) or 'sdls'
                 (Buss & Kim's selectively damped least squares).
target_rotation: (3, 3) chain-space rotation for the last bone's posed frame, or None.
options:         a JacobianOptions (None: the defaults, damped least squares).
Locked DOFs keep their start values; limits are kept by the clamping loop; stiffness weights
the columns by (1 - stiffness). Returns an IKResult.)doc");

  m.def(
      "straightened",
      [](const Chain& c, const py::object& target) {
        const Vec3 t = point_arg(target, "target");
        return as_rows(ik::straightened<double>(c, t), 3);
      },
      "chain"_a, "target"_a, R"doc(
(N, 3) angles that point every bone in turn, root first, from its head at target (3,),
without twist; locked DOFs 0. For a target out of reach the best pose there is (connected
chains: every joint on the root-target line), and the start iterative solvers need there.)doc");

  m.def(
      "joint_quaternions",
      [](const py::object& angles) {
        auto b = bind::batch<double>(angles, {3}, "angles");
        const Vector flat = Eigen::Map<const Vector>(b.rows.data(), b.rows.size());
        Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> q(b.size(), 4);
        ik::joint_quaternions<double>(flat, q);
        const Vector out = Eigen::Map<const Vector>(q.data(), q.size());
        return as_rows(out, 4);
      },
      "angles"_a, "(N, 4) unit quaternions (w, x, y, z) of (N, 3) joint angles: Euler((x, y, z), 'YZX').");

  options_class
      .def(py::init([](const py::kwargs& fields) {
        // Set through the properties below, so each field is converted and checked once, in one place.
        py::object o = py::cast(Options());
        for (const auto& item : fields) {
          const std::string name = py::str(item.first);
          if (name.rfind("_", 0) == 0 || !py::hasattr(py::type::of(o), name.c_str()))
            throw py::type_error("JacobianOptions: unknown field '" + name + "'");
          o.attr(name.c_str()) = item.second;
        }
        return o.cast<Options>();
      }))
      .def_property(
          "method", [](const Options& o) { return method_name(o.method); },
          [](Options& o, const std::string& name) { o.method = jacobian_method(name); })
      .def_readwrite("iterations", &Options::max_iterations)
      .def_readwrite("tolerance", &Options::tolerance)
      .def_readwrite("damping", &Options::damping)
      .def_readwrite("adaptive_damping", &Options::adaptive_damping)
      .def_readwrite("error_damping", &Options::error_damping)
      .def_readwrite("singular_region", &Options::singular_region)
      .def_readwrite("rcond", &Options::rcond)
      .def_readwrite("max_step_angle", &Options::max_step_angle)
      .def_readwrite("max_target_step", &Options::max_target_step)
      .def_readwrite("rest_pull", &Options::rest_pull)
      .def_property(
          "rest_angles",
          [](const Options& o) -> py::object { return o.rest_angles.size() ? py::object(as_rows(o.rest_angles, 3)) : py::none(); },
          [](Options& o, const py::object& v) {
            if (v.is_none()) {
              o.rest_angles.resize(0);
              return;
            }
            auto b = bind::batch<double>(v, {3}, "rest_angles");
            o.rest_angles = Eigen::Map<const Vector>(b.rows.data(), b.rows.size());
          })
      .def_readwrite("rest_tolerance", &Options::rest_tolerance)
      .def_readwrite("orientation_weight", &Options::orientation_weight)
      .def_readwrite("orientation_tolerance", &Options::orientation_tolerance)
      .def_readwrite("sdls_max_angle", &Options::sdls_max_angle);

  using Solver = ik::JacobianSolver<double>;
  py::class_<Solver>(m, "JacobianSolver", R"doc(
solve_jacobian prepared for many solves of one chain with one set of options (a live rig):
JacobianSolver(chain, options=None) copies the chain and the JacobianOptions (None: the
defaults) and validates them once; solve(target, angles0=None, target_rotation=None) is then
solve_jacobian(chain, target, angles0, target_rotation=..., **options) without the per-call
conversions and checks of the chain. Later changes to the chain or options do not reach it.
solve holds the GIL: one solver's buffers serve one solve at a time.)doc")
      .def(py::init([](const Chain& c, const Options* o) { return Solver(c, o ? *o : Options()); }), "chain"_a,
           "options"_a = py::none())
      .def_property_readonly("chain", [](const Solver& s) { return s.chain(); }, "a copy of the chain")
      .def_property_readonly("options", [](const Solver& s) { return s.options(); }, "a copy of the options")
      .def(
          "solve",
          [](Solver& s, const py::object& target, const py::object& angles0, const py::object& target_rotation) {
            const Vec3 t = point_arg(target, "target");
            const Vector a = angles_arg(s.chain(), angles0, "angles0");
            return s.solve(t, a, rotation_arg(target_rotation));
          },
          "target"_a, "angles0"_a = py::none(), "target_rotation"_a = py::none(),
          "Solve toward target (3,) from angles0 ((N, 3), None: rest); returns an IKResult.");

  const ik::LimbOptions<double> ld;
  m.def("solve_limb",
        [](const Chain& c, const py::object& target, const py::object& pole, const py::object& angles0,
           double pole_angle, const std::string& axis, double tolerance) {
          const Vec3 t = point_arg(target, "target");
          const std::optional<Vec3> p = optional_point(pole, "pole");
          const Vector a = angles_arg(c, angles0, "angles0");
          const ik::LimbOptions<double> o{bend_axis(axis), pole_angle, tolerance};
          py::gil_scoped_release release;
          return ik::limb_ik<double>(c, t, p, a, o);
        },
        "chain"_a, "target"_a, "pole"_a = py::none(), "angles0"_a = py::none(), "pole_angle"_a = ld.pole_angle,
        "bend_axis"_a = "X", "tolerance"_a = ld.tolerance, R"doc(
Analytic two-bone limb IK on a 2-bone chain (upper, lower): exact in one step.

The middle joint bends about the lower bone's local bend_axis ('X', Blender's knees and
elbows, or 'Z'; its other angles become 0) by the law of cosines; the upper bone turns so
that the limb points at target (3,) with the middle joint in the plane of root, target and
pole (3,) on the pole's side, turned by pole_angle (radians) about the root-target line.
Out-of-reach targets straighten the limb toward them, too-near ones fold it. Without a pole
(or one on the root-target line) the bend plane and side come from angles0 ((2, 3), None:
rest). Locks and limits are applied afterwards (then the result may miss). Returns an IKResult.)doc");

  m.def("follow_trajectory",
        [](const Chain& c, const py::object& targets, const py::object& angles0, const std::string& solver,
           double max_step, int iterations, double tolerance, double rest_pull, const py::object& poles,
           const std::string& axis, double pole_angle) {
          auto T = bind::batch<double>(targets, {3}, "targets");
          const Rows3<double> P = T.rows;
          ik::TrajectoryOptions<double> o;
          o.max_step = max_step;
          if (solver == "ccd") o.solver = ik::TrajectorySolver::ccd;
          else if (solver == "limb") o.solver = ik::TrajectorySolver::limb;
          else {
            o.solver = ik::TrajectorySolver::jacobian;
            o.jacobian.method = jacobian_method(solver);
          }
          o.ccd.max_iterations = o.jacobian.max_iterations = iterations;
          o.ccd.tolerance = o.jacobian.tolerance = o.limb.tolerance = tolerance;
          o.jacobian.rest_pull = rest_pull;
          o.limb.bend_axis = bend_axis(axis);
          o.limb.pole_angle = pole_angle;
          if (!poles.is_none()) o.poles = bind::batch<double>(poles, {3}, "poles").rows;
          const Vector a = angles_arg(c, angles0, "angles0");
          ik::TrajectoryResult<double> r;
          {
            py::gil_scoped_release release;
            r = ik::follow_trajectory<double>(c, P, a, o);
          }
          const py::ssize_t K = P.rows(), N = c.bones();
          py::array_t<double> angles({K, N, py::ssize_t(3)});
          std::copy(r.angles.data(), r.angles.data() + r.angles.size(), angles.mutable_data());
          py::array_t<double> error(K);
          std::copy(r.error.data(), r.error.data() + K, error.mutable_data());
          py::array_t<int> its(K);
          std::copy(r.iterations.data(), r.iterations.data() + K, its.mutable_data());
          py::array_t<bool> converged(K);
          std::copy(r.converged.data(), r.converged.data() + K, converged.mutable_data());
          return py::dict("angles"_a = angles, "error"_a = error, "iterations"_a = its, "converged"_a = converged);
        },
        "chain"_a, "targets"_a, "angles0"_a = py::none(), "solver"_a = "dls", "max_step"_a = 0.05,
        "iterations"_a = Options().max_iterations, "tolerance"_a = Options().tolerance, "rest_pull"_a = 0.0,
        "poles"_a = py::none(), "bend_axis"_a = "X", "pole_angle"_a = 0.0, R"doc(
IK along a path: targets (K, 3), solved in order, each from the previous solution, the end
effector moved toward each in sub-steps of at most max_step * chain.reach, so that poses
change smoothly without flips. solver: 'dls', 'right_pinv', 'left_pinv', 'sdls', 'ccd' or
'limb' (2-bone chains; poles: None, (3,) or (K, 3)). Returns a dict: angles (K, N, 3),
error (K,), iterations (K,) summed over sub-steps, converged (K,) bool.)doc");
}
