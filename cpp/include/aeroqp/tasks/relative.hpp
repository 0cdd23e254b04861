#pragma once
// Tasks relative to something outside the robot: another vehicle (inter-vehicle distance), a target point
// (relative field of view), an obstacle sphere. Their position and velocity are set before update(); the
// velocity enters as drift().
#include "aeroqp/tasks/task.hpp"

namespace aeroqp::tasks {

/// Inter-vehicle distance (seed 000 Sec. VI-B2): sigma = ||p_Vi - p_Vj||^2, J_i = 2 (p_Vi - p_Vj)^T [I 0]
/// for this vehicle and J_j = -J_i for the other (jacobian_other(), 1 x n_dof_other). Equality towards
/// d_safe^2 (the paper) or inequality sigma >= d_safe^2.
class InterVehicleDistance : public Task {
 public:
  InterVehicleDistance(const Model& model, int n_dof_other, double safety_distance, TaskKind kind,
                       double gain = 1.0);
  /// Position p_Vj and velocity (world) of the other vehicle.
  void set_other(const Eigen::Vector3d& p_world_other, const Eigen::Vector3d& v_world_other);
  const Eigen::MatrixXd& jacobian_other() const { return J_other_; }
  double safety_distance() const { return safety_distance_; }

 protected:
  void compute(const Data& data) override;

 private:
  double safety_distance_;
  Eigen::Vector3d p_other_ = Eigen::Vector3d::Zero(), v_other_ = Eigen::Vector3d::Zero();
  Eigen::MatrixXd J_other_;
};

/// Relative field of view (seed 000 eq 16-17): r = R_E^T (p_l - p_E), the target in the sensor frame,
/// sigma_k = pi/2 - acos(r_k / ||r||), k = 1, 2; desired sigma = 0 (the sensor z axis through the target).
/// J_k = e_k^T P_r^perp / sqrt(||r||^2 - r_k^2) * R_E^T [-I, S(p_l - p_E)] J_E (the eq 17 structure,
/// derived from eq 16 with this sign of r). index() is I_FoV of seed 000 eq 20 (r_3 / ||r||).
class FieldOfView : public Task {
 public:
  FieldOfView(const Model& model, int frame, double gain = 1.0);
  void set_target(const Eigen::Vector3d& p_world_target, const Eigen::Vector3d& v_world_target);
  double index() const { return index_; }
  int frame() const { return frame_; }

 protected:
  void compute(const Data& data) override;

 private:
  int frame_;
  Eigen::Vector3d p_target_ = Eigen::Vector3d::Zero(), v_target_ = Eigen::Vector3d::Zero();
  Eigen::MatrixXd J_frame_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_r_;
  double index_ = 0.0;
};

/// Distance from a frame origin to the surface of an obstacle sphere (seed 000 Remark 4.1, safety sphere):
/// sigma = ||p_f - c|| - radius, J = n^T J_v (n the outward unit normal); inequality sigma >= clearance.
class ObstacleSphere : public Task {
 public:
  ObstacleSphere(const Model& model, int frame, double radius, double clearance, double gain = 1.0);
  void set_obstacle(const Eigen::Vector3d& center, const Eigen::Vector3d& velocity, double radius);
  int frame() const { return frame_; }

 protected:
  void compute(const Data& data) override;

 private:
  int frame_;
  double radius_;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero(), velocity_ = Eigen::Vector3d::Zero();
  Eigen::MatrixXd J_frame_;
};

}  // namespace aeroqp::tasks
