// Python bindings of the task layer (aeroqp/tasks/*.hpp). Tasks keep a reference to their kinematics model:
// the model object (a KinematicsModel or anything with a `core_model` attribute, such as
// aeroqp.VehicleManipulator) is kept alive as long as the task. Results are read-only NumPy views of the
// task's buffers, valid until its next update().
#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/model.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/limits.hpp"
#include "aeroqp/tasks/manipulability.hpp"
#include "aeroqp/tasks/relative.hpp"
#include "arrays.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

namespace {
using namespace aeroqp::tasks;
using kinematics::Model;

const Model& as_model(const py::object& obj) {
  if (py::isinstance<Model>(obj)) return obj.cast<const Model&>();
  if (py::hasattr(obj, "core_model")) return obj.attr("core_model").cast<const Model&>();
  throw ModelError("model: expected a KinematicsModel or an object with a core_model (VehicleManipulator)");
}

int as_frame(const Model& model, const py::object& frame) {
  if (py::isinstance<py::str>(frame)) return model.frame_id(frame.cast<std::string>());
  if (!py::isinstance<py::int_>(frame)) {
    throw UnknownNameError("frame: expected a frame name or index, got " +
                           py::str(py::type::of(frame).attr("__name__")).cast<std::string>());
  }
  int overflow = 0;
  const long long index = PyLong_AsLongLongAndOverflow(frame.ptr(), &overflow);
  if (overflow != 0 || index < 0 || index >= model.n_frames()) {
    throw UnknownNameError("frame: index " + py::str(frame).cast<std::string>() + " outside [0, " +
                           std::to_string(model.n_frames()) + ")");
  }
  return static_cast<int>(index);
}

template <class T>
auto view(const T& (Task::*getter)() const) {
  return [getter](const Task& t) -> const T& { return (t.*getter)(); };
}

}  // namespace

void bind_tasks(py::module_& m) {
  py::enum_<TaskKind>(m, "TaskKind").value("Equality", TaskKind::Equality).value("Inequality", TaskKind::Inequality);

  const auto ref = py::return_value_policy::reference_internal;
  py::class_<Task>(m, "Task",
                   "A task: value sigma, Jacobian J (rows x n_dof) w.r.t. zeta_dot, error or bounds, and the "
                   "velocity-level rows J zeta_dot = b (equality) or lo <= J zeta_dot <= hi (inequality).")
      .def(
          "update", [](Task& t, const kinematics::Data& d) { t.update(d); }, py::arg("data"),
          "Recomputes everything from a KinematicsData updated by forward_kinematics.")
      .def_property_readonly("name", &Task::name, "Task name (used in hierarchy results and errors).")
      .def_property_readonly("kind", &Task::kind, "TaskKind.Equality or TaskKind.Inequality.")
      .def_property_readonly("rows", &Task::rows, "Number of task rows m (rows of the Jacobian).")
      .def_property_readonly("value_size", &Task::value_size, "Length of the task value sigma (= rows except for quaternion parts).")
      .def_property_readonly("n_dof", &Task::n_dof, "Columns of the Jacobian: the full model's zeta length.")
      .def_property_readonly("value", view(&Task::value), ref, "Task value sigma (value_size,) at the last update (m, rad or task units).")
      .def_property_readonly("jacobian", view(&Task::jacobian), ref, "Task Jacobian J (rows x n_dof) w.r.t. zeta_dot, full model, at the last update.")
      .def_property_readonly("error", view(&Task::error), ref, "Equality: task-space error sigma_d - sigma (rows,), e.g. seed 000 eq 15; inequality: the margin lower - "
                             "sigma to a finite lower bound, 0 on a row without one. Always finite.")
      .def_property_readonly("lower", view(&Task::lower), ref, "Inequality: lower bounds on sigma (rows,; -inf where unbounded).")
      .def_property_readonly("upper", view(&Task::upper), ref, "Inequality: upper bounds on sigma (rows,; +inf where unbounded).")
      .def_property_readonly("drift", view(&Task::drift), ref, "Known task velocity not produced by this robot (rows,; moving target, other vehicle).")
      .def_property_readonly("feedforward", view(&Task::feedforward), ref, "Desired task velocity sigma_d_dot (rows,).")
      .def_property_readonly("target_velocity", view(&Task::target_velocity), ref, "Equality row target b = sigma_d_dot + gain error - drift (rows,; seed 002 eq 16).")
      .def_property_readonly("velocity_lower", view(&Task::velocity_lower), ref, "Inequality: gain (lower - sigma) - drift (rows,), the lower bound on J zeta_dot.")
      .def_property_readonly("velocity_upper", view(&Task::velocity_upper), ref, "Inequality: gain (upper - sigma) - drift (rows,), the upper bound on J zeta_dot.")
      .def_property("gain", &Task::gain, &Task::set_gain, "Closed-loop gain (1/s), >= 0.")
      .def(
          "set_feedforward",
          [](Task& t, const py::handle& v) {
            py::object keep;
            t.set_feedforward(input_vector(v, keep, "sigma_d_dot"));
          },
          py::arg("sigma_d_dot"), "Desired task velocity sigma_d_dot (rows,), the feed-forward of seed 002 eq 16.")
      .def(
          "set_bounds",
          [](Task& t, const py::handle& lo, const py::handle& hi) {
            py::object k1, k2;
            t.set_bounds(input_vector(lo, k1, "lower"), input_vector(hi, k2, "upper"));
          },
          py::arg("lower"), py::arg("upper"),
          "Inequality bounds on sigma (rows, each; task units, lower <= upper, +-inf allowed).");

  py::class_<EndEffectorConfiguration, Task>(m, "EndEffectorConfiguration",
                                             "End-effector configuration with quaternion error (seed 000 eq "
                                             "14-15, seed 002 eq 20); value = [p, qw, qx, qy, qz].")
      .def(py::init([](const py::object& model, const py::object& frame, double gain) {
             const Model& mo = as_model(model);
             return new EndEffectorConfiguration(mo, as_frame(mo, frame), gain);
           }),
           py::arg("model"), py::arg("frame") = "ee", py::arg("gain") = 1.0, py::keep_alive<1, 2>())
      .def("set_target", &EndEffectorConfiguration::set_target, py::arg("T_world_desired"),
           py::arg("twist") = Eigen::Matrix<double, 6, 1>::Zero(),
           "Desired pose T_world_desired (4 x 4, m) and feed-forward twist [v (m/s); w (rad/s)] (6,), world.")
      .def_property_readonly("target", &EndEffectorConfiguration::target, "Desired pose T_world_desired (4 x 4, m).")
      .def_property_readonly("frame", &EndEffectorConfiguration::frame, "Index of the controlled frame in the model.");

  py::class_<SelectionTask, Task>(m, "SelectionTask", "sigma = zeta[indices]; error = reference - sigma.")
      .def(
          "set_reference",
          [](SelectionTask& t, const py::handle& v) {
            py::object keep;
            t.set_reference(input_vector(v, keep, "reference"));
          },
          py::arg("reference"), "Desired zeta[indices] (rows,; m or rad).")
      .def_property_readonly("reference", &SelectionTask::reference, "Desired zeta[indices] (rows,; m or rad).")
      .def_property_readonly("indices", &SelectionTask::indices, "Indices into zeta of the selected coordinates (rows,).");
  py::class_<VehiclePosition, SelectionTask>(m, "VehiclePosition", "Vehicle position p_V (3 rows).")
      .def(py::init([](const py::object& model, double gain) { return new VehiclePosition(as_model(model), gain); }),
           py::arg("model"), py::arg("gain") = 1.0, py::keep_alive<1, 2>());
  py::class_<VehicleYaw, SelectionTask>(m, "VehicleYaw", "Vehicle yaw, nominal task (seed 002 eq 19).")
      .def(py::init([](const py::object& model, double gain) { return new VehicleYaw(as_model(model), gain); }),
           py::arg("model"), py::arg("gain") = 1.0, py::keep_alive<1, 2>());
  py::class_<JointLocks, SelectionTask>(m, "JointLocks", "Nominal lock tasks on DOF of zeta (seed 002 Alg. 1).")
      .def(py::init([](const py::object& model, std::vector<int> indices, double gain) {
             return new JointLocks(as_model(model), std::move(indices), gain);
           }),
           py::arg("model"), py::arg("indices"), py::arg("gain") = 1.0, py::keep_alive<1, 2>())
      .def("lock", &JointLocks::lock, py::arg("data"), "Reference := the locked DOF's current values.");
  py::class_<ArmPosture, SelectionTask>(m, "ArmPosture", "Arm posture towards q_d (n_arm rows).")
      .def(py::init([](const py::object& model, double gain) { return new ArmPosture(as_model(model), gain); }),
           py::arg("model"), py::arg("gain") = 1.0, py::keep_alive<1, 2>());

  py::class_<JointLimits, Task>(m, "JointLimits",
                                "Arm joint limits, inequality with the eq 18 activation (seed 002 eq 17-18).")
      .def(py::init([](const py::object& model, double alpha, double delta, double gain) {
             return new JointLimits(as_model(model), alpha, delta, gain);
           }),
           py::arg("model"), py::arg("alpha"), py::arg("delta"), py::arg("gain") = 1.0, py::keep_alive<1, 2>())
      .def_property_readonly("alpha", &JointLimits::alpha, "Activation margin (rad or m) of eq 17-18.")
      .def_property_readonly("delta", &JointLimits::delta, "Deactivation margin (rad or m) of eq 17-18, > alpha.")
      .def_property_readonly("activation", &JointLimits::activation, "Per row: +1 upper limit active, -1 lower limit active, 0 inactive (eq 18 state).")
      .def("reset_activation", &JointLimits::reset_activation, "Clears the eq 18 state (all rows inactive).");
  py::class_<MechanicalJointLimits, Task>(m, "MechanicalJointLimits",
                                          "Mechanical joint limit function (seed 000 Sec. VI-B3).")
      .def(py::init([](const py::object& model, double margin, double gain) {
             return new MechanicalJointLimits(as_model(model), margin, gain);
           }),
           py::arg("model"), py::arg("margin") = MechanicalJointLimits::kPaperMargin, py::arg("gain") = 1.0,
           py::keep_alive<1, 2>())
      .def_property_readonly("soft_lower", &MechanicalJointLimits::soft_lower, "Software lower limits (n_arm,; rad or m): mechanical limits + margin.")
      .def_property_readonly("soft_upper", &MechanicalJointLimits::soft_upper, "Software upper limits (n_arm,; rad or m): mechanical limits - margin.");

  py::class_<InterVehicleDistance, Task>(m, "InterVehicleDistance",
                                         "Squared inter-vehicle distance (seed 000 Sec. VI-B2).")
      .def(py::init([](const py::object& model, int n_dof_other, double safety_distance, TaskKind kind,
                       double gain) {
             return new InterVehicleDistance(as_model(model), n_dof_other, safety_distance, kind, gain);
           }),
           py::arg("model"), py::arg("n_dof_other"), py::arg("safety_distance"),
           py::arg("kind") = TaskKind::Equality, py::arg("gain") = 1.0, py::keep_alive<1, 2>())
      .def("set_other", &InterVehicleDistance::set_other, py::arg("p_world_other"),
           py::arg("v_world_other") = Eigen::Vector3d::Zero(),
           "Position (3,; m) and velocity (3,; m/s) of the other vehicle, world frame.")
      .def_property_readonly("jacobian_other", &InterVehicleDistance::jacobian_other, ref, "J_j (1 x n_dof_other) of the other vehicle: -J_i over its position.")
      .def_property_readonly("safety_distance", &InterVehicleDistance::safety_distance, "d_safe (m).");
  py::class_<FieldOfView, Task>(m, "FieldOfView", "Relative field of view (seed 000 eq 16-17).")
      .def(py::init([](const py::object& model, const py::object& frame, double gain) {
             const Model& mo = as_model(model);
             return new FieldOfView(mo, as_frame(mo, frame), gain);
           }),
           py::arg("model"), py::arg("frame"), py::arg("gain") = 1.0, py::keep_alive<1, 2>())
      .def("set_target", &FieldOfView::set_target, py::arg("p_world_target"),
           py::arg("v_world_target") = Eigen::Vector3d::Zero(),
           "Position (3,; m) and velocity (3,; m/s) of the observed point, world frame.")
      .def_property_readonly("index", &FieldOfView::index, "I_FoV of seed 000 eq 20 at the last update.")
      .def_property_readonly("frame", &FieldOfView::frame, "Index of the sensor frame in the model.");
  py::class_<ObstacleSphere, Task>(m, "ObstacleSphere", "Distance to an obstacle sphere (inequality).")
      .def(py::init([](const py::object& model, const py::object& frame, double radius, double clearance,
                       double gain) {
             const Model& mo = as_model(model);
             return new ObstacleSphere(mo, as_frame(mo, frame), radius, clearance, gain);
           }),
           py::arg("model"), py::arg("frame"), py::arg("radius"), py::arg("clearance"), py::arg("gain") = 1.0,
           py::keep_alive<1, 2>())
      .def("set_obstacle", &ObstacleSphere::set_obstacle, py::arg("center"),
           py::arg("velocity") = Eigen::Vector3d::Zero(), py::arg("radius"),
           "Obstacle sphere centre (3,; m), its velocity (3,; m/s), world frame, and radius (m).")
      .def_property_readonly("frame", &ObstacleSphere::frame, "Index of the frame kept away from the sphere.");
  py::class_<Manipulability, Task>(m, "Manipulability", "Measure of manipulability (seed 002 eq 21), gradient.")
      .def(py::init([](const py::object& model, const py::object& frame, double minimum, bool position_only,
                       double gain) {
             const Model& mo = as_model(model);
             return new Manipulability(mo, as_frame(mo, frame), minimum, position_only, gain);
           }),
           py::arg("model"), py::arg("frame") = "ee", py::arg("minimum") = 0.0, py::arg("position_only") = false,
           py::arg("gain") = 1.0, py::keep_alive<1, 2>())
      .def_property_readonly("frame", &Manipulability::frame, "Index of the frame whose Jacobian the measure uses.");

}

}  // namespace aeroqp::bindings
