// Python bindings of the control step (aeroqp/control/*.hpp): aeroqp._core.ControlStep and
// ActuationLimits. The step shares ownership of its KinematicsModel (a shared_ptr holder); each task added
// to it is kept alive by the step (py::keep_alive), so no raw pointer outlives its Python owner. update,
// update_actuated, solve, step, step_actuated and track release the GIL; their array arguments are mapped
// without copies (arrays.hpp) and the command goes into the caller's `out` array when one is given. track,
// the one call per cycle of a tracking loop, is a CPython fast call without pybind11's dispatcher.
#include <cstring>
#include <string>

#include <pybind11/numpy.h>
#ifdef __GLIBCXX__
#include <cxxabi.h>
#endif

#include "aeroqp/control/control_step.hpp"
#include "aeroqp/errors.hpp"
#include "arrays.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

namespace {
using control::ActuationLimits;
using control::ControlStep;
using control::LimitPlacement;
using kinematics::Model;

std::shared_ptr<const Model> shared_model(const py::object& obj) {
  if (py::isinstance<Model>(obj)) return obj.cast<std::shared_ptr<Model>>();
  if (py::hasattr(obj, "core_model")) return obj.attr("core_model").cast<std::shared_ptr<Model>>();
  throw ModelError("model: expected a KinematicsModel or an object with a core_model (VehicleManipulator)");
}

hqp::TaskId task_id(const py::tuple& t) {
  if (t.size() != 2) throw ShapeError("task: expected a (level, index) pair");
  return {t[0].cast<int>(), t[1].cast<int>()};
}

py::tuple id_tuple(hqp::TaskId id) { return py::make_tuple(id.level, id.task); }

py::array_t<double> copy_vector(const Eigen::VectorXd& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::memcpy(out.mutable_data(), v.data(), static_cast<std::size_t>(v.size()) * sizeof(double));
  return out;
}

/// Where step / solve put the command: the caller's `out` array (checked before the step runs, mapped again
/// once the GIL is back, then written and returned itself: nothing allocated) or, for None, a new array.
class CommandOut {
 public:
  CommandOut(const ControlStep& s, const py::handle& out) : out_(out) {
    if (!out.is_none()) output_vector(out, s.n(), "out");
  }
  py::object write(const ControlStep& s) const {
    if (out_.is_none()) return copy_vector(s.command());
    output_vector(out_, s.n(), "out") = s.command();
    return py::reinterpret_borrow<py::object>(out_);
  }

 private:
  py::handle out_;
};

/// A 4 x 4 float64 pose from any NumPy layout (C- or F-ordered, strided) without going through a converted
/// copy: entries read through the array's strides.
Eigen::Matrix4d pose_matrix(const py::handle& obj, const char* what) {
  py::object keep;
  using Array = py::array_t<double, py::array::forcecast>;
  keep = Array::check_(obj) ? py::reinterpret_borrow<py::object>(obj) : converted<Array>(obj, what);
  if (!keep) {
    PyErr_Clear();
    throw ShapeError(std::string(what) + ": expected a 4 x 4 float64 array");
  }
  const auto a = py::reinterpret_borrow<py::array_t<double>>(keep);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    throw ShapeError(std::string(what) + ": expected a 4 x 4 array");
  }
  const auto v = a.unchecked<2>();
  Eigen::Matrix4d T;
  for (py::ssize_t r = 0; r < 4; ++r)
    for (py::ssize_t c = 0; c < 4; ++c) T(r, c) = v(r, c);
  return T;
}

/// update_actuated(q, zeta_u) then solve(zeta_u_dot) with the GIL released; the command into `out`.
py::object step_actuated(ControlStep& s, const py::handle& q, const py::handle& zeta_u, const py::handle& zeta_u_dot,
                         const py::handle& out) {
  const CommandOut result(s, out);
  py::object k1, k2, k3;
  const auto qa = input_vector(q, k1, "q");
  const bool has_u = !zeta_u.is_none(), has_u_dot = !zeta_u_dot.is_none();
  const auto none = Eigen::Map<const Eigen::VectorXd>(nullptr, 0);
  const auto u = has_u ? input_vector(zeta_u, k2, "zeta_u") : none;
  const auto u_dot = has_u_dot ? input_vector(zeta_u_dot, k3, "zeta_u_dot") : none;
  {
    py::gil_scoped_release release;
    if (has_u) {
      s.update_actuated(qa, u);
    } else {
      s.update_actuated(qa);
    }
    if (has_u_dot) {
      s.solve(u_dot);
    } else {
      s.solve();
    }
  }
  return result.write(s);
}

Eigen::Matrix<double, 6, 1> twist_vector(const py::handle& obj) {
  if (obj.is_none()) return Eigen::Matrix<double, 6, 1>::Zero();
  py::object keep;
  const auto v = input_vector(obj, keep, "twist");
  require_shape("twist", v.size(), 1, 6, 1);
  return v;
}

Eigen::VectorXd optional_vector(const py::handle& obj, const char* what) {
  if (obj.is_none()) return {};
  py::object keep;
  return input_vector(obj, keep, what);
}

// ControlStep.track, the one call per cycle of a tracking loop, as a METH_FASTCALL | METH_KEYWORDS builtin
// wrapped in an instance method (what pybind11 itself builds, minus its dispatcher: no overload resolution,
// argument vectors or loader state, ~1k instructions a call). Same parameters, defaults, errors and result
// as a pybind11 binding: a wrong Python type raises TypeError "track(): incompatible function arguments",
// the kernel's errors their aeroqp.errors class (pybind11's registered translators).
constexpr const char* kTrackParams[] = {"self", "task", "T_world_desired", "q", "zeta_u", "zeta_u_dot", "out"};
constexpr Py_ssize_t kTrackArgs = 7, kTrackRequired = 4;
constexpr const char* kTrackDoc =
    "track($self, task, T_world_desired, q, zeta_u=None, zeta_u_dot=None, out=None)\n--\n\n"
    "set_pose_target(task, T_world_desired) (an EndEffectorConfiguration of this step; 4 x 4; m; zero twist) "
    "then step_actuated(q, zeta_u, zeta_u_dot, out): one end-effector tracking cycle in one call. Returns "
    "zeta_c_dot (n,: m/s, rad/s), in out when given (a writable contiguous float64 (n,) array, returned itself), "
    "else a new array.";

[[noreturn]] void bad_track_call(const std::string& why) {
  throw py::type_error("track(): incompatible function arguments: " + why);
}

/// args[0..nargs) positional, then one per name of kwnames; the optional ones default to None.
void parse_track_args(PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames, py::handle (&a)[kTrackArgs]) {
  if (nargs > kTrackArgs) {
    bad_track_call("takes at most " + std::to_string(kTrackArgs - 1) + " arguments");
  }
  for (Py_ssize_t i = 0; i < nargs; ++i) a[i] = args[i];
  const Py_ssize_t nkw = kwnames == nullptr ? 0 : PyTuple_GET_SIZE(kwnames);
  for (Py_ssize_t k = 0; k < nkw; ++k) {
    PyObject* name = PyTuple_GET_ITEM(kwnames, k);
    Py_ssize_t i = 1;
    while (i < kTrackArgs && PyUnicode_CompareWithASCIIString(name, kTrackParams[i]) != 0) ++i;
    if (i == kTrackArgs) {
      bad_track_call("unexpected keyword argument '" + py::str(name).cast<std::string>() + "'");
    }
    if (a[i]) bad_track_call(std::string("multiple values for argument '") + kTrackParams[i] + "'");
    a[i] = args[nargs + k];
  }
  for (Py_ssize_t i = 0; i < kTrackRequired; ++i) {
    if (!a[i]) bad_track_call(std::string("missing argument '") + kTrackParams[i] + "'");
  }
  for (Py_ssize_t i = kTrackRequired; i < kTrackArgs; ++i) {
    if (!a[i]) a[i] = Py_None;
  }
}

/// The bound C++ object of `h` (exact type or a subclass; not None), else TypeError naming the argument.
/// The registered type is looked up once (pybind11's own caster looks it up in its type maps every call).
template <class T>
T& bound(const py::handle& h, const char* what, const char* type) {
  static const py::detail::type_info* const registered = py::detail::get_type_info(typeid(T), true);
  py::detail::type_caster_generic caster(registered);
  if (!caster.load(h, false) || caster.value == nullptr) {
    bad_track_call(std::string(what) + ": expected " + type + ", got " +
                   py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>());
  }
  return *static_cast<T*>(caster.value);
}

PyObject* track_fastcall(PyObject* /*unbound*/, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  try {
    py::handle a[kTrackArgs];
    parse_track_args(args, nargs, kwnames, a);
    ControlStep& s = bound<ControlStep>(a[0], "self", "ControlStep");
    auto& task = bound<tasks::EndEffectorConfiguration>(a[1], "task", "EndEffectorConfiguration");
    s.set_pose_target(task, pose_matrix(a[2], "T_world_desired"));
    return step_actuated(s, a[3], a[4], a[5], a[6]).release().ptr();
  } catch (py::error_already_set& e) {
    e.restore();
    return nullptr;
#ifdef __GLIBCXX__
  } catch (abi::__forced_unwind&) {  // thread cancellation must unwind on (as in pybind11's dispatcher)
    throw;
#endif
  } catch (...) {
    py::detail::try_translate_exceptions();
    return nullptr;
  }
}
}  // namespace

void bind_control(py::module_& m) {
  py::enum_<LimitPlacement>(m, "LimitPlacement")
      .value("none", LimitPlacement::None)
      .value("variable_bounds", LimitPlacement::VariableBounds)
      .value("level", LimitPlacement::Level);

  py::class_<ActuationLimits> limits(m, "ActuationLimits",
                                     "Joint position and velocity limits of the actuated DOF as velocity bounds: "
                                     "lower = clamp(gain (q_min - q), -v_max, v_max), upper = max(lower, min(v_max, "
                                     "gain (q_max - q))); n_actuated entries in actuated order. "
                                     "DEFAULT_POSITION_GAIN (float, 1/s): the default gain, 50: one 100 Hz step "
                                     "covers half the distance left to a limit (not from the papers).");
  // A plain class attribute: Python 3.11 drops the docstring of a pybind11 static property.
  limits.attr("DEFAULT_POSITION_GAIN") = ActuationLimits::kDefaultPositionGain;
  limits.def_property_readonly("size", &ActuationLimits::size, "Number of actuated DOF (n_actuated).")
      .def(
          "set_position_limits",
          [](ActuationLimits& l, const py::handle& lo, const py::handle& hi) {
            py::object k1, k2;
            l.set_position_limits(input_vector(lo, k1, "q_min"), input_vector(hi, k2, "q_max"));
          },
          py::arg("q_min"), py::arg("q_max"),
          "Position limits q_min <= q <= q_max (n_actuated, each; rad or m, +-inf allowed). BoundsError / "
          "ShapeError / NonFiniteError naming the argument.")
      .def(
          "set_velocity_limits",
          [](ActuationLimits& l, const py::handle& v) {
            py::object k;
            l.set_velocity_limits(input_vector(v, k, "v_max"));
          },
          py::arg("v_max"), "Velocity limits |zeta_c_dot| <= v_max (n_actuated,; rad/s or m/s, > 0, +inf allowed).")
      .def_property("position_gain", &ActuationLimits::position_gain, &ActuationLimits::set_position_gain,
                    "Position gain (1/s, finite, > 0) turning the distance to a position limit into a velocity "
                    "bound.")
      .def_property_readonly("position_lower", &ActuationLimits::position_lower,
                             "Lower position limits q_min (n_actuated,; rad or m).")
      .def_property_readonly("position_upper", &ActuationLimits::position_upper,
                             "Upper position limits q_max (n_actuated,; rad or m).")
      .def_property_readonly("velocity_limit", &ActuationLimits::velocity_limit,
                             "Velocity limits v_max (n_actuated,; rad/s or m/s).")
      .def_property_readonly("lower", &ActuationLimits::lower,
                             "Velocity lower bounds of the last update (n_actuated,; rad/s or m/s).")
      .def_property_readonly("upper", &ActuationLimits::upper,
                             "Velocity upper bounds of the last update (n_actuated,; rad/s or m/s).");

  const auto ref = py::return_value_policy::reference_internal;
  py::class_<ControlStep> control_step(m, "ControlStep",
                          "Kinematics + tasks + hierarchy + solver workspace: step(zeta, zeta_u_dot) updates "
                          "the kinematics and every task, writes them into the hierarchy in place and solves "
                          "(allocation-free once sized, GIL released). See aeroqp/control/control_step.hpp.");
  control_step
      .def(py::init([](const py::object& model, const hqp::Settings& settings) {
             return new ControlStep(shared_model(model), settings);
           }),
           py::arg("model"), py::arg("settings") = hqp::Settings(),
           "An empty step on model (a KinematicsModel or a VehicleManipulator; shared) with these HqpSettings.")
      .def_property_readonly("n", &ControlStep::n, "Number of decision variables: the actuated velocities.")
      .def_property_readonly(
          "n_dof", [](const ControlStep& s) { return s.model().n_dof(); }, "Length of zeta (6 + n_arm).")
      .def_property_readonly("num_levels", &ControlStep::num_levels,
                             "Number of priority levels (a limits level included).")
      .def_property_readonly(
          "model", [](const ControlStep& s) { return std::const_pointer_cast<Model>(s.shared_model()); },
          "The KinematicsModel the step runs on (shared).")
      .def_property_readonly("data", &ControlStep::data, ref,
                             "KinematicsData at the zeta of the last update / step (a view owned by the step).")
      .def_property(
          "settings", [](ControlStep& s) -> hqp::Settings& { return s.settings(); },
          [](ControlStep& s, const hqp::Settings& v) { s.settings() = v; }, ref,
          "The solver's HqpSettings (a view: changes apply at the next solve).")
      .def_property_readonly("limits", py::overload_cast<>(&ControlStep::limits), ref,
                             "The ActuationLimits (a view: changes apply at the next update).")
      .def_property_readonly("limit_placement", &ControlStep::limit_placement,
                             "LimitPlacement of the actuation limits: none, variable_bounds or level.")
      .def("add_level", &ControlStep::add_level, "Appends an empty level below the others; returns its index.")
      .def(
          "add_task",
          [](ControlStep& s, int level, tasks::Task& task) { return id_tuple(s.add_task(level, task)); },
          py::arg("level"), py::arg("task"), py::keep_alive<1, 3>(),
          "Adds task (an aeroqp.tasks task on this model, kept alive by the step) to level; returns its id "
          "(level, index).")
      .def("check_task", &ControlStep::check_task, py::arg("task"),
           "Raises what add_task would (ModelError: another model; ShapeError: already added).")
      .def(
          "set_weight",
          [](ControlStep& s, const tasks::Task& task, const py::handle& w) {
            py::object k;
            s.set_weight(task, input_vector(w, k, "weight"));
          },
          py::arg("task"), py::arg("weight"), "Per-row weights (rows,; >= 0) of an equality task within its level.")
      .def(
          "set_weight",
          [](ControlStep& s, const py::tuple& id, const py::handle& w) {
            py::object k;
            s.set_weight(task_id(id), input_vector(w, k, "weight"));
          },
          py::arg("task"), py::arg("weight"),
          "Per-row weights (rows,; >= 0) of caller-computed equality rows (their id (level, index)).")
      .def(
          "set_pose_target",
          [](ControlStep& s, tasks::EndEffectorConfiguration& task, const py::handle& T, const py::handle& twist) {
            s.set_pose_target(task, pose_matrix(T, "T_world_desired"), twist_vector(twist));
          },
          py::arg("task"), py::arg("T_world_desired"), py::arg("twist") = py::none(),
          "End-effector target pose (4 x 4) and twist [v; w] (6, world; None: zero) of a task of this step.")
      .def(
          "set_reference",
          [](ControlStep& s, tasks::SelectionTask& task, const py::handle& ref, const py::handle& rate) {
            py::object k1, k2;
            const auto r = input_vector(ref, k1, "reference");
            if (rate.is_none()) {
              s.set_reference(task, r);
            } else {
              s.set_reference(task, r, input_vector(rate, k2, "rate"));
            }
          },
          py::arg("task"), py::arg("reference"), py::arg("rate") = py::none(),
          "Reference (and optionally its rate, the feed-forward) of a selection task of this step.")
      .def(
          "set_gain_scale",
          [](ControlStep& s, const tasks::Task& task, const py::handle& v) {
            py::object k;
            s.set_gain_scale(task, input_vector(v, k, "scale"));
          },
          py::arg("task"), py::arg("scale"),
          "Per-row multipliers (rows,; finite) of an equality task's gain on its error: row i of its target "
          "becomes feedforward_i + scale_i gain error_i - drift_i.")
      .def(
          "add_equality",
          [](ControlStep& s, int level, const py::handle& A, const py::handle& b, const py::handle& weight,
             const std::string& name) {
            py::object k1, k2;
            const Eigen::VectorXd w = optional_vector(weight, "weight");
            return id_tuple(s.add_equality(level, input_matrix(A, k1, "A"), input_vector(b, k2, "b"), w, name));
          },
          py::arg("level"), py::arg("A"), py::arg("b"), py::arg("weight") = py::none(), py::arg("name") = "",
          "Adds caller-computed rows A v = b to level (A: rows x n, or rows x n_dof over the full model; b: "
          "rows,; weight: rows, >= 0 or None); update them with set_matrix / set_target. Returns the id.")
      .def(
          "add_inequality",
          [](ControlStep& s, int level, const py::handle& C, const py::handle& lo, const py::handle& hi,
             const std::string& name) {
            py::object k1, k2, k3;
            return id_tuple(s.add_inequality(level, input_matrix(C, k1, "C"), input_vector(lo, k2, "lower"),
                                             input_vector(hi, k3, "upper"), name));
          },
          py::arg("level"), py::arg("C"), py::arg("lower"), py::arg("upper"), py::arg("name") = "",
          "Adds caller-computed rows lower <= C v <= upper to level (C: rows x n or rows x n_dof; bounds: "
          "rows,, +-inf allowed); update them with set_matrix / set_bounds. Returns the id.")
      .def(
          "set_matrix",
          [](ControlStep& s, const py::tuple& id, const py::handle& M) {
            py::object k;
            s.set_matrix(task_id(id), input_matrix(M, k, "matrix"));
          },
          py::arg("task"), py::arg("matrix"), "Replaces the A / C of caller-computed rows (same shape).")
      .def(
          "set_target",
          [](ControlStep& s, const py::tuple& id, const py::handle& b) {
            py::object k;
            s.set_target(task_id(id), input_vector(b, k, "b"));
          },
          py::arg("task"), py::arg("b"), "Replaces the b (rows,) of caller-computed equality rows.")
      .def(
          "set_bounds",
          [](ControlStep& s, const py::tuple& id, const py::handle& lo, const py::handle& hi) {
            py::object k1, k2;
            s.set_bounds(task_id(id), input_vector(lo, k1, "lower"), input_vector(hi, k2, "upper"));
          },
          py::arg("task"), py::arg("lower"), py::arg("upper"),
          "Replaces the bounds (rows, each) of caller-computed inequality rows.")
      .def("limits_as_bounds", &ControlStep::limits_as_bounds,
           "Uses the actuation limits as hard variable bounds above every level (once per step).")
      .def(
          "add_limits", [](ControlStep& s, int level) { return id_tuple(s.add_limits(level)); }, py::arg("level"),
          "Uses the actuation limits as an inequality task of level (once per step); returns its id.")
      .def(
          "update",
          [](ControlStep& s, const py::handle& zeta) {
            py::object k;
            const auto z = input_vector(zeta, k, "zeta");
            py::gil_scoped_release release;
            s.update(z);
          },
          py::arg("zeta"),
          "Kinematics at zeta (n_dof,: m, rad), every task and the limits, written into the hierarchy (GIL "
          "released).")
      .def(
          "update_actuated",
          [](ControlStep& s, const py::handle& q, const py::handle& zeta_u) {
            py::object k1, k2;
            const auto qa = input_vector(q, k1, "q");
            if (zeta_u.is_none()) {
              py::gil_scoped_release release;
              s.update_actuated(qa);
            } else {
              const auto u = input_vector(zeta_u, k2, "zeta_u");
              py::gil_scoped_release release;
              s.update_actuated(qa, u);
            }
          },
          py::arg("q"), py::arg("zeta_u") = py::none(),
          "update at the zeta made of the actuated coordinates q (n,: m, rad; actuated_indices order) and the "
          "non-actuated ones zeta_u (n_dof - n,: rad, e.g. the measured pitch and roll; None: zero).")
      .def(
          "solve",
          [](ControlStep& s, const py::handle& zeta_u_dot, const py::handle& out) {
            const CommandOut result(s, out);
            py::object k;
            if (zeta_u_dot.is_none()) {
              py::gil_scoped_release release;
              s.solve();
            } else {
              const auto u = input_vector(zeta_u_dot, k, "zeta_u_dot");
              py::gil_scoped_release release;
              s.solve(u);
            }
            return result.write(s);
          },
          py::arg("zeta_u_dot") = py::none(), py::arg("out") = py::none(),
          "Solves with the non-actuated velocities zeta_u_dot (n_dof - n,: m/s, rad/s; None: zero); returns "
          "zeta_c_dot (n,), written into out when given (a writable contiguous float64 (n,) array, returned "
          "itself: no allocation), else a new array.")
      .def(
          "step",
          [](ControlStep& s, const py::handle& zeta, const py::handle& zeta_u_dot, const py::handle& out) {
            const CommandOut result(s, out);
            py::object k1, k2;
            const auto z = input_vector(zeta, k1, "zeta");
            if (zeta_u_dot.is_none()) {
              py::gil_scoped_release release;
              s.step(z);
            } else {
              const auto u = input_vector(zeta_u_dot, k2, "zeta_u_dot");
              py::gil_scoped_release release;
              s.step(z, u);
            }
            return result.write(s);
          },
          py::arg("zeta"), py::arg("zeta_u_dot") = py::none(), py::arg("out") = py::none(),
          "update(zeta) then solve(zeta_u_dot, out): returns the actuated velocity command zeta_c_dot (n,: m/s, "
          "rad/s), in out when given (a writable contiguous float64 (n,) array, returned itself: nothing "
          "allocated; it holds this step's command until the next call that writes it), else a new array.")
      .def("step_actuated", &step_actuated, py::arg("q"), py::arg("zeta_u") = py::none(),
           py::arg("zeta_u_dot") = py::none(), py::arg("out") = py::none(),
           "update_actuated(q, zeta_u) then solve(zeta_u_dot, out): one control cycle from the actuated "
           "coordinates q (n,: m, rad; actuated_indices order) and the non-actuated ones zeta_u (n_dof - n,: "
           "rad; None: zero), without assembling zeta. Returns zeta_c_dot (n,: m/s, rad/s), in out when given "
           "(as for step), else a new array.")
      .def_property_readonly("results", &ControlStep::results, ref,
                             "HqpResults of the last solve (a view owned by the step, valid until the next).")
      .def_property_readonly(
          "command", [](const ControlStep& s) { return copy_vector(s.command()); },
          "The actuated velocity command zeta_c_dot (n,; m/s, rad/s) of the last solve (a copy).")
      .def_property_readonly(
          "zeta_dot", [](const ControlStep& s) { return copy_vector(s.zeta_dot()); },
          "zeta_dot (n_dof,; m/s, rad/s) of the last solve: the command and the given zeta_u_dot (a copy).")
      .def("reset", &ControlStep::reset, "Forgets the solver's warm starts, activation states and locks.");
  // The hot call of a tracking loop, without pybind11's dispatcher (see track_fastcall).
  static PyMethodDef track_def = {"track",
                                  reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&track_fastcall)),
                                  METH_FASTCALL | METH_KEYWORDS, kTrackDoc};
  const py::object module_name = m.attr("__name__");
  const auto track = py::reinterpret_steal<py::object>(PyCFunction_NewEx(&track_def, nullptr, module_name.ptr()));
  if (!track) throw py::error_already_set();
  control_step.attr("track") = py::reinterpret_steal<py::object>(PyInstanceMethod_New(track.ptr()));
}

}  // namespace aeroqp::bindings
