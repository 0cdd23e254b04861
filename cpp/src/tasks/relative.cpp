#include "aeroqp/tasks/relative.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"

namespace aeroqp::tasks {

InterVehicleDistance::InterVehicleDistance(const Model& model, int n_dof_other, double safety_distance,
                                           TaskKind kind, double gain)
    : Task(model, "inter_vehicle_distance", 1, 1, kind, gain),
      safety_distance_(safety_distance),
      J_other_(Eigen::MatrixXd::Zero(1, n_dof_other)) {
  if (n_dof_other < kinematics::kVehicleDof) {
    throw ShapeError("n_dof_other: the other vehicle needs at least 6 DOF, got " + std::to_string(n_dof_other));
  }
  if (!(safety_distance > 0.0) || !std::isfinite(safety_distance)) {
    throw BoundsError("safety_distance: need a finite distance > 0");
  }
  // seed 000 Sec. VI-B2: the desired value is the square of the safety distance.
  const double d2 = safety_distance * safety_distance;
  if (kind == TaskKind::Inequality) {
    lower_[0] = d2;
  } else {
    lower_[0] = upper_[0] = d2;
  }
}

void InterVehicleDistance::set_other(const Eigen::Vector3d& p_world_other, const Eigen::Vector3d& v_world_other) {
  require_finite("p_world_other", p_world_other.data(), 3);
  require_finite("v_world_other", v_world_other.data(), 3);
  p_other_ = p_world_other;
  v_other_ = v_world_other;
}

void InterVehicleDistance::compute(const Data& data) {
  // seed 000 Sec. VI-B2: sigma = ||p_Vi - p_Vj||^2, J_i = -J_j = 2 (p_Vi - p_Vj)^T [I_3 O].
  const Eigen::Vector3d d = data.T_world_vehicle.p - p_other_;
  value_[0] = d.squaredNorm();
  J_.row(0).head<3>() = 2.0 * d.transpose();
  J_other_.row(0).head<3>() = -2.0 * d.transpose();
  drift_[0] = J_other_.row(0).head<3>().dot(v_other_);
  set_error_to_lower_margin();
}

FieldOfView::FieldOfView(const Model& model, int frame, double gain)
    : Task(model, "field_of_view:" + model.frame_name(frame), 2, 2, TaskKind::Equality, gain),
      frame_(frame),
      J_frame_(Eigen::MatrixXd::Zero(6, model.n_dof())),
      J_r_(3, model.n_dof()) {
  model.require_frame(frame, "frame");
}

void FieldOfView::set_target(const Eigen::Vector3d& p_world_target, const Eigen::Vector3d& v_world_target) {
  require_finite("p_world_target", p_world_target.data(), 3);
  require_finite("v_world_target", v_world_target.data(), 3);
  p_target_ = p_world_target;
  v_target_ = v_world_target;
}

void FieldOfView::compute(const Data& data) {
  const kinematics::Transform& T = data.T_world_frame[frame_];
  kinematics::frame_jacobian(model_, data, frame_, J_frame_);
  const Eigen::Vector3d d = p_target_ - T.p;
  const Eigen::Vector3d r = T.R.transpose() * d;  // seed 000 eq 16: target in the sensor frame
  const double r2 = r.squaredNorm();
  if (r2 < 1e-18) throw BoundsError("field of view: the target is at the sensor origin");
  const double norm = std::sqrt(r2);
  // r_dot = R^T (p_l_dot - v_E) + R^T S(d) w_E = R^T [-I, S(d)] J_E zeta_dot + R^T p_l_dot.
  J_r_.noalias() = -T.R.transpose() * J_frame_.topRows<3>();
  J_r_.noalias() += T.R.transpose() * kinematics::skew(d) * J_frame_.bottomRows<3>();
  const Eigen::Vector3d r_dot_target = T.R.transpose() * v_target_;
  const Eigen::Matrix3d P_perp = Eigen::Matrix3d::Identity() - r * r.transpose() / r2;
  for (int k = 0; k < 2; ++k) {
    // seed 000 eq 16: sigma_k = pi/2 - acos(r_k / ||r||) = asin(r_k / ||r||); eq 17: its Jacobian.
    value_[k] = M_PI / 2 - std::acos(std::clamp(r[k] / norm, -1.0, 1.0));
    const double denom = std::sqrt(std::max(r2 - r[k] * r[k], 1e-18));
    const Eigen::RowVector3d g = P_perp.row(k) / denom;
    J_.row(k).noalias() = g * J_r_;
    drift_[k] = g.dot(r_dot_target);
    error_[k] = -value_[k];  // sigma_d = 0
  }
  index_ = r[2] / norm;  // seed 000 eq 20: I_FoV, projection of the sensor z axis on the target direction
}

ObstacleSphere::ObstacleSphere(const Model& model, int frame, double radius, double clearance, double gain)
    : Task(model, "obstacle_sphere:" + model.frame_name(frame), 1, 1, TaskKind::Inequality, gain),
      frame_(frame),
      radius_(radius),
      J_frame_(Eigen::MatrixXd::Zero(6, model.n_dof())) {
  model.require_frame(frame, "frame");
  if (!(radius >= 0.0) || !std::isfinite(radius)) throw BoundsError("radius: need a finite radius >= 0");
  if (!std::isfinite(clearance)) throw BoundsError("clearance: need a finite clearance");
  lower_[0] = clearance;
}

void ObstacleSphere::set_obstacle(const Eigen::Vector3d& center, const Eigen::Vector3d& velocity, double radius) {
  require_finite("center", center.data(), 3);
  require_finite("velocity", velocity.data(), 3);
  if (!(radius >= 0.0) || !std::isfinite(radius)) throw BoundsError("radius: need a finite radius >= 0");
  center_ = center;
  velocity_ = velocity;
  radius_ = radius;
}

void ObstacleSphere::compute(const Data& data) {
  const Eigen::Vector3d d = data.T_world_frame[frame_].p - center_;
  const double dist = d.norm();
  if (dist < 1e-12) throw BoundsError("obstacle sphere: the frame is at the sphere centre");
  const Eigen::Vector3d n = d / dist;
  kinematics::frame_jacobian(model_, data, frame_, J_frame_);
  value_[0] = dist - radius_;
  J_.row(0).noalias() = n.transpose() * J_frame_.topRows<3>();
  drift_[0] = -n.dot(velocity_);
  set_error_to_lower_margin();
}

}  // namespace aeroqp::tasks
