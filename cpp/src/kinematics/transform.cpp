#include "aeroqp/kinematics/transform.hpp"

#include <cmath>
#include <string>

#include "aeroqp/errors.hpp"

namespace aeroqp::kinematics {

Transform Transform::from_matrix(const Eigen::Matrix4d& T, const char* what) {
  require_finite(what, T.data(), 16);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const bool last_row = T(3, 0) == 0.0 && T(3, 1) == 0.0 && T(3, 2) == 0.0 && T(3, 3) == 1.0;
  if (orthogonality > 1e-9 || R.determinant() < 0.0 || !last_row) {
    throw ModelError(std::string(what) + " is not a rigid transform (rotation must be orthonormal with "
                                         "determinant +1, last row [0 0 0 1])");
  }
  Transform out;
  out.R = R;
  out.p = T.topRightCorner<3, 1>();
  return out;
}

namespace {
/// cos and sin of an angle, each evaluated once.
struct Angle {
  explicit Angle(double a) : c(std::cos(a)), s(std::sin(a)) {}
  double c, s;
};

Eigen::Matrix3d zyx(const Angle& yaw, const Angle& pitch, const Angle& roll) {
  // seed 000 eq 1: R_V from the ZYX yaw-pitch-roll angles, R_V = Rz(yaw) Ry(pitch) Rx(roll).
  const double cy = yaw.c, sy = yaw.s, cp = pitch.c, sp = pitch.s, cr = roll.c, sr = roll.s;
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

Eigen::Matrix3d euler_rate(const Angle& yaw, const Angle& pitch) {
  // seed 000 eq 7: T(phi_V) with omega_V = T(phi_V) [yaw_dot, pitch_dot, roll_dot].
  Eigen::Matrix3d T;
  T << 0.0, -yaw.s, yaw.c * pitch.c,  //
      0.0, yaw.c, yaw.s * pitch.c,    //
      1.0, 0.0, -pitch.s;
  return T;
}
}  // namespace

Eigen::Matrix3d rotation_zyx(double yaw, double pitch, double roll) {
  return zyx(Angle(yaw), Angle(pitch), Angle(roll));
}

Eigen::Matrix3d euler_rate_matrix(double yaw, double pitch) { return euler_rate(Angle(yaw), Angle(pitch)); }

void vehicle_attitude(double yaw, double pitch, double roll, Eigen::Matrix3d& R, Eigen::Matrix3d& T) {
  const Angle y(yaw), p(pitch);
  R = zyx(y, p, Angle(roll));
  T = euler_rate(y, p);
}

}  // namespace aeroqp::kinematics
