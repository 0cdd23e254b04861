#pragma once
// The constant description of a vehicle-manipulator: the six vehicle DOF of seed 000 eq 4
// (x, y, z, yaw, pitch, roll; which ones are actuated is part of the model) carrying a serial arm of
// revolute, prismatic or fixed joints, plus named frames rigidly attached to the vehicle or to a joint.
//
// zeta = [p_V (3), phi_V = (yaw, pitch, roll) (3), q (n_arm)] (seed 000 eq 4); n_dof = 6 + n_arm, where
// n_arm counts the movable (revolute or prismatic) joints only.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aeroqp/kinematics/transform.hpp"

namespace aeroqp::kinematics {

enum class JointType { Revolute, Prismatic, Fixed };
enum class DHConvention { Standard, Modified };

/// Number of vehicle DOF in zeta: x, y, z, yaw, pitch, roll.
inline constexpr int kVehicleDof = 6;

/// One joint of the serial arm. T_parent_joint places the joint frame in the output frame of the previous
/// joint (or in the vehicle frame for the first joint); the joint then rotates about / slides along `axis`
/// (unit vector in the joint frame; normalised on construction). Limits in rad (rad/s) or m (m/s).
struct JointSpec {
  std::string name;
  JointType type = JointType::Revolute;
  Eigen::Matrix4d T_parent_joint = Eigen::Matrix4d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();
};

/// A named frame fixed to the output of joint `joint` (index into the joint list, -1 = the vehicle body).
struct FrameSpec {
  std::string name;
  int joint = -1;
  Eigen::Matrix4d T_joint_frame = Eigen::Matrix4d::Identity();
};

class Model {
 public:
  /// Validates and freezes the chain. Frame 0 is always the vehicle body, named `vehicle_frame`.
  /// `actuated_vehicle` flags x, y, z, yaw, pitch, roll; arm joints are always actuated.
  /// Throws ModelError (bad placement, zero axis, duplicate name, bad frame parent) or BoundsError
  /// (lower > upper, velocity limit <= 0 or NaN).
  Model(std::vector<JointSpec> joints, std::vector<FrameSpec> frames,
        std::array<bool, kVehicleDof> actuated_vehicle = {true, true, true, true, false, false},
        std::string vehicle_frame = "vehicle");

  int n_dof() const { return kVehicleDof + n_arm_; }
  int n_arm() const { return n_arm_; }
  int n_actuated() const { return static_cast<int>(actuated_.size()); }
  /// Indices into zeta of the actuated (controlled, zeta_c) and non-actuated (zeta_u) DOF, seed 000 eq 5.
  const std::vector<int>& actuated_indices() const { return actuated_; }
  const std::vector<int>& unactuated_indices() const { return unactuated_; }
  const std::array<bool, kVehicleDof>& actuated_vehicle() const { return actuated_vehicle_; }

  int n_joints() const { return static_cast<int>(joints_.size()); }
  const JointSpec& joint(int i) const { return joints_.at(i); }
  JointType joint_type(int i) const { return joint_kinematics_[i].type; }
  const Transform& joint_placement(int i) const { return joint_kinematics_[i].placement; }
  const Eigen::Vector3d& joint_axis(int i) const { return joint_kinematics_[i].axis; }
  /// 0, 1, 2 when joint i's axis is exactly +x, +y, +z of its frame (fast path of the update), else -1.
  int joint_axis_index(int i) const { return joint_kinematics_[i].axis_index; }
  /// Index into zeta of joint i's coordinate, -1 for a fixed joint.
  int joint_zeta_index(int i) const { return joint_kinematics_[i].zeta_index; }

  /// Names and limits of the movable arm joints, in zeta order (size n_arm).
  const std::vector<std::string>& arm_joint_names() const { return arm_names_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& velocity_limit() const { return velocity_limit_; }

  int n_frames() const { return static_cast<int>(frame_names_.size()); }
  const std::vector<std::string>& frame_names() const { return frame_names_; }
  const std::string& frame_name(int f) const { return frame_names_.at(f); }
  int frame_joint(int f) const { return frame_kinematics_[f].joint; }
  const Transform& frame_placement(int f) const { return frame_kinematics_[f].placement; }
  /// True when frame f coincides with its parent (placement exactly the identity: the update copies it).
  bool frame_at_parent(int f) const { return frame_kinematics_[f].at_parent; }
  /// Frame index by name; throws UnknownNameError listing the known frames.
  int frame_id(const std::string& name) const;
  bool has_frame(const std::string& name) const;
  /// Throws UnknownNameError naming `what` unless 0 <= f < n_frames.
  void require_frame(int f, const char* what) const;
  const std::string& vehicle_frame() const { return frame_names_.front(); }

 private:
  // What the forward kinematics and the Jacobians read of a joint or a frame, side by side: one or two cache
  // lines per joint, not one per accessor (the specs keep the names and limits).
  struct JointKinematics {
    Transform placement;
    Eigen::Vector3d axis;
    JointType type;
    int axis_index, zeta_index;
  };
  struct FrameKinematics {
    Transform placement;
    int joint;
    bool at_parent;
  };
  std::vector<JointSpec> joints_;
  std::vector<JointKinematics> joint_kinematics_;
  int n_arm_ = 0;
  std::array<bool, kVehicleDof> actuated_vehicle_{};
  std::vector<int> actuated_, unactuated_;
  std::vector<std::string> arm_names_;
  Eigen::VectorXd lower_, upper_, velocity_limit_;
  std::vector<std::string> frame_names_;
  std::vector<FrameKinematics> frame_kinematics_;
};

/// Options of a model built from a Denavit-Hartenberg table (see from_dh).
struct DHOptions {
  DHConvention convention = DHConvention::Standard;
  std::vector<JointType> joint_types;    ///< per row, Revolute or Prismatic; empty = all revolute
  Eigen::Matrix4d T_vehicle_base = Eigen::Matrix4d::Identity();  ///< DH frame 0 in the vehicle frame
  Eigen::Matrix4d T_flange_ee = Eigen::Matrix4d::Identity();     ///< end effector in the last DH frame
  Eigen::VectorXd lower, upper, velocity_limit;  ///< per row; empty = unbounded
  std::vector<std::string> joint_names;          ///< per row; empty = joint1 .. jointN
  std::string ee_frame = "ee";
  std::string vehicle_frame = "vehicle";
  std::array<bool, kVehicleDof> actuated_vehicle = {true, true, true, true, false, false};
};

/// A model from a DH table, rows [a, alpha, d, theta_offset] (m, rad):
///   standard:  T_{i-1,i} = Rz(theta + q) Tz(d) Tx(a) Rx(alpha)
///   modified:  T_{i-1,i} = Rx(alpha) Tx(a) Rz(theta + q) Tz(d)
/// (a prismatic row adds q to d instead). Frames: the vehicle, "base" (DH frame 0), "link1" .. "linkN"
/// (DH frame i), and `ee_frame` = linkN * T_flange_ee. Throws ModelError / ShapeError on bad input.
Model from_dh(const Eigen::Ref<const Eigen::MatrixXd>& dh, const DHOptions& options);

}  // namespace aeroqp::kinematics
