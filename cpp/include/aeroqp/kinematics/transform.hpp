#pragma once
// Rigid transforms and the ZYX (yaw-pitch-roll) vehicle attitude of seed 000 eq 1-7.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace aeroqp::kinematics {

/// A rigid transform T_a_b = (R_a_b, p_a_b): maps coordinates in frame b to frame a.
struct Transform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();

  /// Composition T_a_c = T_a_b * T_b_c.
  Transform operator*(const Transform& T_b_c) const {
    Transform T_a_c;
    T_a_c.R.noalias() = R * T_b_c.R;
    T_a_c.p.noalias() = R * T_b_c.p;
    T_a_c.p += p;
    return T_a_c;
  }
  /// The 4 x 4 homogeneous matrix.
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = p;
    return T;
  }
  /// From a 4 x 4 homogeneous matrix; throws ModelError naming `what` unless it is a finite rigid transform
  /// (orthonormal rotation with determinant +1 to 1e-9, last row [0 0 0 1]).
  static Transform from_matrix(const Eigen::Matrix4d& T, const char* what);
};

/// Skew-symmetric matrix S(v) with S(v) w = v x w.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

/// Vehicle attitude of seed 000 eq 1: R_world_vehicle = Rz(yaw) Ry(pitch) Rx(roll) (ZYX yaw-pitch-roll).
Eigen::Matrix3d rotation_zyx(double yaw, double pitch, double roll);

/// T(phi_V) of seed 000 eq 7: the world angular velocity of the vehicle is omega = T(phi_V) phi_V_dot with
/// phi_V_dot = (yaw_dot, pitch_dot, roll_dot). Columns: z_world, Rz(yaw) y, Rz(yaw) Ry(pitch) x.
/// Singular at pitch = +-pi/2 (the ZYX gimbal lock). Depends on yaw and pitch only.
Eigen::Matrix3d euler_rate_matrix(double yaw, double pitch);

/// R = rotation_zyx(yaw, pitch, roll) and T = euler_rate_matrix(yaw, pitch) with the sines and cosines of yaw
/// and pitch evaluated once: the forward kinematics needs both at every update.
void vehicle_attitude(double yaw, double pitch, double roll, Eigen::Matrix3d& R, Eigen::Matrix3d& T);

}  // namespace aeroqp::kinematics
