// Python bindings of the kinematics layer (aeroqp/kinematics/*.hpp). The hot path is
// forward_kinematics(model, data, zeta) followed by frame_jacobian(model, data, frame, J) into a
// preallocated Fortran-ordered float64 array: no copy, no allocation.
#include "aeroqp/errors.hpp"
#include <sstream>

#include "aeroqp/kinematics/chain_io.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "arrays.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

namespace {
using namespace aeroqp::kinematics;

std::array<bool, kVehicleDof> actuated_from(const std::vector<bool>& flags) {
  require_shape("actuated_vehicle", static_cast<long>(flags.size()), 1, kVehicleDof, 1);
  std::array<bool, kVehicleDof> out{};
  for (int i = 0; i < kVehicleDof; ++i) out[i] = flags[i];
  return out;
}

Eigen::VectorXi to_indices(const std::vector<int>& v) {
  return Eigen::Map<const Eigen::VectorXi>(v.data(), static_cast<long>(v.size()));
}

}  // namespace

void bind_kinematics(py::module_& m) {
  py::enum_<JointType>(m, "JointType")
      .value("Revolute", JointType::Revolute)
      .value("Prismatic", JointType::Prismatic)
      .value("Fixed", JointType::Fixed);
  py::enum_<DHConvention>(m, "DHConvention")
      .value("Standard", DHConvention::Standard)
      .value("Modified", DHConvention::Modified);

  py::class_<JointSpec>(m, "JointSpec", "One arm joint: placement in its parent, axis, limits.")
      .def(py::init([](std::string name, JointType type, const Eigen::Matrix4d& T_parent_joint,
                       const Eigen::Vector3d& axis, double lower, double upper, double velocity_limit) {
             return JointSpec{std::move(name), type, T_parent_joint, axis, lower, upper, velocity_limit};
           }),
           py::arg("name"), py::arg("type") = JointType::Revolute,
           py::arg("T_parent_joint") = Eigen::Matrix4d::Identity(), py::arg("axis") = Eigen::Vector3d::UnitZ(),
           py::arg("lower") = -std::numeric_limits<double>::infinity(),
           py::arg("upper") = std::numeric_limits<double>::infinity(),
           py::arg("velocity_limit") = std::numeric_limits<double>::infinity(),
           "A joint named `name` of `type`, placed at T_parent_joint (4 x 4, m) in the output frame of the "
           "previous joint (the vehicle frame for the first), moving about / along `axis` (3,; unit vector in "
           "the joint frame), with position limits lower <= q <= upper (rad or m) and |q_dot| <= "
           "velocity_limit (rad/s or m/s).")
      .def_readwrite("name", &JointSpec::name, "Joint name (str, unique in the model).")
      .def_readwrite("type", &JointSpec::type, "JointType: Revolute, Prismatic or Fixed.")
      .def_readwrite("T_parent_joint", &JointSpec::T_parent_joint,
                     "Joint frame in the previous joint's output frame (4 x 4; m).")
      .def_readwrite("axis", &JointSpec::axis, "Motion axis in the joint frame (3,; unit vector).")
      .def_readwrite("lower", &JointSpec::lower, "Lower position limit (rad or m; -inf: none).")
      .def_readwrite("upper", &JointSpec::upper, "Upper position limit (rad or m; +inf: none).")
      .def_readwrite("velocity_limit", &JointSpec::velocity_limit,
                     "Velocity limit |q_dot| (rad/s or m/s, > 0; +inf: none).");

  py::class_<FrameSpec>(m, "FrameSpec", "A named frame fixed to a joint's output (joint -1 = vehicle).")
      .def(py::init([](std::string name, int joint, const Eigen::Matrix4d& T_joint_frame) {
             return FrameSpec{std::move(name), joint, T_joint_frame};
           }),
           py::arg("name"), py::arg("joint") = -1, py::arg("T_joint_frame") = Eigen::Matrix4d::Identity(),
           "A frame named `name` fixed at T_joint_frame (4 x 4, m) in the output frame of joint `joint` "
           "(index into the joint list; -1: the vehicle body).")
      .def_readwrite("name", &FrameSpec::name, "Frame name (str, unique in the model).")
      .def_readwrite("joint", &FrameSpec::joint, "Index of the joint the frame is fixed to (-1: the vehicle).")
      .def_readwrite("T_joint_frame", &FrameSpec::T_joint_frame,
                     "The frame in its joint's output frame (4 x 4; m).");

  py::class_<Model, std::shared_ptr<Model>>(m, "KinematicsModel",
                                            "Constant vehicle-manipulator model (zeta = [p_V, yaw, pitch, "
                                            "roll, q]).")
      .def(py::init([](std::vector<JointSpec> joints, std::vector<FrameSpec> frames,
                       const std::vector<bool>& actuated_vehicle, std::string vehicle_frame) {
             return std::make_shared<Model>(std::move(joints), std::move(frames), actuated_from(actuated_vehicle),
                                            std::move(vehicle_frame));
           }),
           py::arg("joints"), py::arg("frames"),
           py::arg("actuated_vehicle") = std::vector<bool>{true, true, true, true, false, false},
           py::arg("vehicle_frame") = "vehicle",
           "A model from its arm joints (list of JointSpec, serial) and frames (list of FrameSpec); "
           "actuated_vehicle (6 flags: x, y, z, yaw, pitch, roll) marks the controlled vehicle DOF (arm joints "
           "are always actuated); frame 0 is the vehicle body, named vehicle_frame. ModelError / BoundsError "
           "on a bad chain.")
      .def_static(
          "from_dh",
          [](const Eigen::MatrixXd& dh, DHConvention convention, std::vector<JointType> joint_types,
             const Eigen::Matrix4d& T_vehicle_base, const Eigen::Matrix4d& T_flange_ee,
             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const Eigen::VectorXd& velocity_limit,
             std::vector<std::string> joint_names, std::string ee_frame, std::string vehicle_frame,
             const std::vector<bool>& actuated_vehicle) {
            DHOptions o;
            o.convention = convention;
            o.joint_types = std::move(joint_types);
            o.T_vehicle_base = T_vehicle_base;
            o.T_flange_ee = T_flange_ee;
            o.lower = lower;
            o.upper = upper;
            o.velocity_limit = velocity_limit;
            o.joint_names = std::move(joint_names);
            o.ee_frame = std::move(ee_frame);
            o.vehicle_frame = std::move(vehicle_frame);
            o.actuated_vehicle = actuated_from(actuated_vehicle);
            return std::make_shared<Model>(from_dh(dh, o));
          },
          py::arg("dh"), py::arg("convention") = DHConvention::Standard,
          py::arg("joint_types") = std::vector<JointType>{}, py::arg("T_vehicle_base") = Eigen::Matrix4d::Identity(),
          py::arg("T_flange_ee") = Eigen::Matrix4d::Identity(), py::arg("lower") = Eigen::VectorXd(),
          py::arg("upper") = Eigen::VectorXd(), py::arg("velocity_limit") = Eigen::VectorXd(),
          py::arg("joint_names") = std::vector<std::string>{}, py::arg("ee_frame") = "ee",
          py::arg("vehicle_frame") = "vehicle",
          py::arg("actuated_vehicle") = std::vector<bool>{true, true, true, true, false, false},
          "A model from a Denavit-Hartenberg table dh (N x 4 rows [a, alpha, d, theta_offset]; m, rad) in the "
          "standard or modified convention; joint_types per row (empty: all revolute); T_vehicle_base: DH frame "
          "0 in the vehicle frame, T_flange_ee: the end effector in the last DH frame (4 x 4, m); lower, upper, "
          "velocity_limit per row (N,; rad or m; empty: unbounded); frames vehicle_frame, base, link1..linkN "
          "and ee_frame. See aeroqp/kinematics/model.hpp.")
      .def_property_readonly("n_dof", &Model::n_dof, "Length of zeta: 6 vehicle DOF + n_arm.")
      .def_property_readonly("n_arm", &Model::n_arm, "Number of movable arm joints.")
      .def_property_readonly("n_actuated", &Model::n_actuated,
                             "Number of actuated DOF (controlled vehicle DOF + n_arm): the solver's variables.")
      .def_property_readonly("n_joints", &Model::n_joints, "Number of joints in the chain (fixed ones included).")
      .def_property_readonly("n_frames", &Model::n_frames, "Number of named frames (the vehicle body included).")
      .def_property_readonly(
          "actuated_indices", [](const Model& mo) { return to_indices(mo.actuated_indices()); },
          "Indices into zeta of the actuated DOF zeta_c (n_actuated,; int), seed 000 eq 5.")
      .def_property_readonly(
          "unactuated_indices", [](const Model& mo) { return to_indices(mo.unactuated_indices()); },
          "Indices into zeta of the non-actuated DOF zeta_u (n_dof - n_actuated,; int), seed 000 eq 5.")
      .def_property_readonly("arm_joint_names", &Model::arm_joint_names,
                             "Names of the movable arm joints in zeta order (list of n_arm str).")
      .def_property_readonly("frame_names", &Model::frame_names, "Names of every frame, index order (list of str).")
      .def_property_readonly("vehicle_frame", &Model::vehicle_frame, "Name of frame 0, the vehicle body.")
      .def_property_readonly("lower", &Model::lower, "Lower position limits of the arm joints (n_arm,; rad or m).")
      .def_property_readonly("upper", &Model::upper, "Upper position limits of the arm joints (n_arm,; rad or m).")
      .def_property_readonly("velocity_limit", &Model::velocity_limit,
                             "Velocity limits of the arm joints (n_arm,; rad/s or m/s).")
      .def("joint", &Model::joint, py::arg("i"), "The JointSpec of joint i (index into the joint list).")
      .def("frame_id", &Model::frame_id, py::arg("name"),
           "Index of the frame called name; UnknownNameError listing the known frames.")
      .def("has_frame", &Model::has_frame, py::arg("name"), "Whether a frame called name exists.")
      .def(
          "frame_joint",
          [](const Model& mo, int f) {
            mo.require_frame(f, "frame");
            return mo.frame_joint(f);
          },
          py::arg("frame"), "Joint index the frame is fixed to (-1 = vehicle).")
      .def(
          "frame_placement",
          [](const Model& mo, int f) {
            mo.require_frame(f, "frame");
            return mo.frame_placement(f).matrix();
          },
          py::arg("frame"), "T_joint_frame (4 x 4): the frame in its joint's output frame.");

  py::class_<Data>(m, "KinematicsData", "Preallocated kinematics workspace of one KinematicsModel.")
      .def(py::init<const Model&>(), py::arg("model"), "A workspace sized for model (at zeta = 0 until updated).")
      .def_readonly("zeta", &Data::zeta, "Configuration of the last update (n_dof,; m, rad).")
      .def_readonly("T_euler", &Data::T_euler,
                    "T(phi_V) of seed 000 eq 7 (3 x 3): omega_world = T_euler [yaw_dot, pitch_dot, roll_dot].")
      .def_property_readonly(
          "T_world_vehicle", [](const Data& d) { return d.T_world_vehicle.matrix(); },
          "Vehicle pose of the last update (4 x 4; m), seed 000 eq 1.")
      .def(
          "frame_pose",
          [](const Data& d, int f) {
            if (f < 0 || f >= static_cast<int>(d.T_world_frame.size())) {
              throw UnknownNameError("frame: index " + std::to_string(f) + " out of range");
            }
            return d.T_world_frame[f].matrix();
          },
          py::arg("frame"), "T_world_frame (4 x 4) of the last forward_kinematics().");

  m.def(
      "forward_kinematics",
      [](const Model& model, Data& data, const py::handle& zeta) {
        py::object keep;
        update(model, data, input_vector(zeta, keep, "zeta"));
      },
      py::arg("model"), py::arg("data"), py::arg("zeta"),
      "Forward kinematics of every joint and frame at zeta (n_dof,).");
  m.def(
      "frame_jacobian",
      [](const Model& model, const Data& data, int frame, const py::handle& J) {
        frame_jacobian(model, data, frame, output_matrix(J, "J"));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"), py::arg("J"),
      "Writes the world-aligned [v; w] Jacobian w.r.t. zeta_dot (seed 000 eq 7) into J (6 x n_dof, "
      "float64, Fortran order).");
  m.def(
      "frame_jacobian_body_twist",
      [](const Model& model, const Data& data, int frame, const py::handle& J) {
        frame_jacobian_body_twist(model, data, frame, output_matrix(J, "J"));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"), py::arg("J"),
      "Writes the world-aligned [v; w] Jacobian w.r.t. the body twist [nu; q_dot] (seed 002 eq 4) into J.");
  m.def(
      "split_columns",
      [](const Model& model, const py::handle& J, const py::handle& J_c, const py::handle& J_u) {
        py::object keep;
        split_columns(model, input_matrix(J, keep, "J"), output_matrix(J_c, "J_c"), output_matrix(J_u, "J_u"));
      },
      py::arg("model"), py::arg("J"), py::arg("J_c"), py::arg("J_u"),
      "Writes the actuated (J_c) and non-actuated (J_u) columns of J (rows x n_dof) into Fortran-ordered "
      "arrays.");
  m.def(
      "jacobian_derivative",
      [](const Eigen::MatrixXd& J, int k) {
        Eigen::MatrixXd dJ(J.rows(), J.cols());
        jacobian_derivative(J, k, dJ);
        return dJ;
      },
      py::arg("J"), py::arg("k"), "dJ/dzeta_k (6 x n_dof) of a frame Jacobian w.r.t. zeta_dot.");
  m.def(
      "chain_to_string",
      [](const Model& model) {
        std::ostringstream out;
        write_chain(model, out);
        return out.str();
      },
      py::arg("model"), "The model in the aeroqp-chain text format (aeroqp/kinematics/chain_io.hpp).");
  m.def(
      "chain_from_string",
      [](const std::string& text) {
        std::istringstream in(text);
        return std::make_shared<Model>(read_chain(in));
      },
      py::arg("text"), "A KinematicsModel from aeroqp-chain text; ModelError names the bad line.");
}

}  // namespace aeroqp::bindings
