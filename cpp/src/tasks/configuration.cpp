#include "aeroqp/tasks/configuration.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"

namespace aeroqp::tasks {

EndEffectorConfiguration::EndEffectorConfiguration(const Model& model, int frame, double gain)
    : Task(model, "end_effector_configuration:" + model.frame_name(frame), 6, 7, TaskKind::Equality, gain),
      frame_(frame) {
  model.require_frame(frame, "frame");
  finite_jacobian_ = true;
}

void EndEffectorConfiguration::set_target(const Eigen::Matrix4d& T_world_desired,
                                          const Eigen::Matrix<double, 6, 1>& twist) {
  kinematics::Transform::from_matrix(T_world_desired, "T_world_desired");
  require_finite("twist", twist.data(), 6);
  T_desired_ = T_world_desired;
  feedforward_ = twist;
}

void EndEffectorConfiguration::compute(const Data& data) {
  const kinematics::Transform& T = data.T_world_frame[frame_];
  kinematics::frame_jacobian(model_, data, frame_, J_);
  const Eigen::Quaterniond Q_E(T.R);
  value_.head<3>() = T.p;
  value_.tail<4>() << Q_E.w(), Q_E.x(), Q_E.y(), Q_E.z();
  // seed 000 eq 15: e_P = p_d - p_E; e_O = vector part of the unit quaternion of R_d R_E^T (the sign with a
  // non-negative scalar part: the short way round). Seed 002 eq 20 writes the same quaternion difference
  // lambda_E eps_d - lambda_d eps_E + S(eps_d) eps_E in its own product convention.
  const Eigen::Matrix3d R_d = T_desired_.topLeftCorner<3, 3>();
  Eigen::Quaterniond Q_err(R_d * T.R.transpose());
  if (Q_err.w() < 0.0) Q_err.coeffs() = -Q_err.coeffs();
  error_.head<3>() = T_desired_.topRightCorner<3, 1>() - T.p;
  error_.tail<3>() = Q_err.vec();
}

SelectionTask::SelectionTask(const Model& model, std::string name, std::vector<int> indices, double gain)
    : Task(model, std::move(name), static_cast<int>(indices.size()), static_cast<int>(indices.size()),
           TaskKind::Equality, gain),
      indices_(std::move(indices)),
      reference_(Eigen::VectorXd::Zero(static_cast<long>(indices_.size()))) {
  for (std::size_t r = 0; r < indices_.size(); ++r) {
    const int k = indices_[r];
    if (k < 0 || k >= model.n_dof()) {
      throw ShapeError("indices: " + std::to_string(k) + " outside zeta [0, " + std::to_string(model.n_dof()) + ")");
    }
    J_(static_cast<long>(r), k) = 1.0;
  }
  finite_jacobian_ = true;
}

void SelectionTask::set_reference(const Eigen::Ref<const Eigen::VectorXd>& reference) {
  require_vector("reference", reference, rows());
  reference_ = reference;
}

void SelectionTask::compute(const Data& data) {
  for (std::size_t r = 0; r < indices_.size(); ++r) value_[static_cast<long>(r)] = data.zeta[indices_[r]];
  error_ = reference_ - value_;
}

VehiclePosition::VehiclePosition(const Model& model, double gain)
    : SelectionTask(model, "vehicle_position", {0, 1, 2}, gain) {}

VehicleYaw::VehicleYaw(const Model& model, double gain) : SelectionTask(model, "vehicle_yaw", {3}, gain) {}

void VehicleYaw::compute(const Data& data) {
  // seed 002 eq 19: sigma_tilde = psi_d - psi, here wrapped to (-pi, pi] so the vehicle turns the short way.
  value_[0] = data.zeta[3];
  error_[0] = std::remainder(reference_[0] - value_[0], 2.0 * M_PI);
}

JointLocks::JointLocks(const Model& model, std::vector<int> indices, double gain)
    : SelectionTask(model, "joint_locks", std::move(indices), gain) {}

void JointLocks::lock(const Data& data) {
  if (data.zeta.size() != model_.n_dof()) throw ShapeError("data: sized for another model");
  for (std::size_t r = 0; r < indices_.size(); ++r) reference_[static_cast<long>(r)] = data.zeta[indices_[r]];
}

namespace {
std::vector<int> arm_indices(const Model& model) {
  std::vector<int> idx;
  for (int k = kinematics::kVehicleDof; k < model.n_dof(); ++k) idx.push_back(k);
  if (idx.empty()) throw ModelError("model: arm posture needs at least one arm joint");
  return idx;
}
}  // namespace

ArmPosture::ArmPosture(const Model& model, double gain) : SelectionTask(model, "arm_posture", arm_indices(model), gain) {}

}  // namespace aeroqp::tasks
