#pragma once
// Configuration tasks: the end-effector configuration with quaternion error, and the tasks that select
// entries of zeta (vehicle position, vehicle yaw, joint locks, arm posture).
#include <vector>

#include "aeroqp/tasks/task.hpp"

namespace aeroqp::tasks {

/// End-effector configuration (seed 000 Sec. VI-B1, eq 14-15; seed 002 eq 20): sigma = [p_E, Q_E] (7, the
/// unit quaternion as w, x, y, z), J = the frame Jacobian (6 x n_dof), error = [p_d - p_E; eps], eps the
/// vector part of the quaternion of R_d R_E^T (seed 000 eq 15).
class EndEffectorConfiguration : public Task {
 public:
  EndEffectorConfiguration(const Model& model, int frame, double gain = 1.0);
  /// Desired pose T_world_frame_d (4 x 4) and its twist [v; w] (6, world) as the feed-forward.
  void set_target(const Eigen::Matrix4d& T_world_desired, const Eigen::Matrix<double, 6, 1>& twist);
  int frame() const { return frame_; }
  const Eigen::Matrix4d& target() const { return T_desired_; }

 protected:
  void compute(const Data& data) override;

 private:
  int frame_;
  Eigen::Matrix4d T_desired_ = Eigen::Matrix4d::Identity();
};

/// sigma = zeta[indices], J = the matching rows of the identity, error = reference - sigma.
class SelectionTask : public Task {
 public:
  SelectionTask(const Model& model, std::string name, std::vector<int> indices, double gain);
  const std::vector<int>& indices() const { return indices_; }
  const Eigen::VectorXd& reference() const { return reference_; }
  /// Desired values (rows) and, optionally, their rates as feed-forward.
  void set_reference(const Eigen::Ref<const Eigen::VectorXd>& reference);

 protected:
  void compute(const Data& data) override;
  std::vector<int> indices_;
  Eigen::VectorXd reference_;
};

/// Vehicle position p_V (3 rows).
class VehiclePosition : public SelectionTask {
 public:
  explicit VehiclePosition(const Model& model, double gain = 1.0);
};

/// Vehicle yaw as a nominal task (seed 002 eq 19): error psi_d - psi wrapped to (-pi, pi], J = J_psi.
class VehicleYaw : public SelectionTask {
 public:
  explicit VehicleYaw(const Model& model, double gain = 1.0);

 protected:
  void compute(const Data& data) override;
};

/// Nominal lock tasks on chosen DOF (seed 002 Sec. IV-E, the tasks Algorithm 1 injects): the reference is
/// the DOF's value at the time of locking (lock(data)).
class JointLocks : public SelectionTask {
 public:
  JointLocks(const Model& model, std::vector<int> indices, double gain = 1.0);
  /// Captures the current values of the locked DOF as the reference.
  void lock(const Data& data);
};

/// Arm posture: every arm joint towards a desired posture q_d (n_arm rows).
class ArmPosture : public SelectionTask {
 public:
  explicit ArmPosture(const Model& model, double gain = 1.0);
};

}  // namespace aeroqp::tasks
