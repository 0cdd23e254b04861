#include "aeroqp/tasks/limits.hpp"

#include <cmath>
#include <string>

#include "aeroqp/errors.hpp"
#include "aeroqp/linalg/hysteresis.hpp"

namespace aeroqp::tasks {

namespace {
int require_arm(const Model& model, const char* task) {
  if (model.n_arm() == 0) throw ModelError(std::string("model: ") + task + " needs at least one arm joint");
  return model.n_arm();
}
}  // namespace

JointLimits::JointLimits(const Model& model, double alpha, double delta, double gain)
    : Task(model, "joint_limits", require_arm(model, "joint limits"), model.n_arm(), TaskKind::Inequality, gain),
      alpha_(alpha),
      delta_(delta),
      activation_(Eigen::VectorXi::Zero(model.n_arm())) {
  // seed 002 eq 18: delta > alpha avoids chatter.
  if (!(alpha >= 0.0) || !(delta > alpha) || !std::isfinite(delta)) {
    throw BoundsError("alpha / delta: need 0 <= alpha < delta (got " + std::to_string(alpha) + ", " +
                      std::to_string(delta) + ")");
  }
  for (int i = 0; i < model.n_arm(); ++i) {
    J_(i, kinematics::kVehicleDof + i) = 1.0;
    const double lo = model.lower()[i], hi = model.upper()[i];
    if (std::isfinite(lo) && std::isfinite(hi) && hi - lo <= 2.0 * delta) {
      throw BoundsError("delta: joint '" + model.arm_joint_names()[i] + "' range is narrower than 2 delta");
    }
    lower_[i] = lo + delta;  // seed 002 eq 17: the active row drives q to q_max - delta (q_min + delta)
    upper_[i] = hi - delta;
  }
}

void JointLimits::compute(const Data& data) {
  const int n = model_.n_arm();
  for (int i = 0; i < n; ++i) {
    const double q = data.zeta[kinematics::kVehicleDof + i];
    const double q_max = model_.upper()[i], q_min = model_.lower()[i];
    value_[i] = q;
    // seed 002 eq 18 on the room left before each joint limit.
    int& a = activation_[i];
    a = linalg::hysteresis_activation(a, q_max - q, q - q_min, alpha_, delta_);
    // seed 002 eq 17: sigma_tilde = q_max - delta - q on an active row, sigma_dot_d = 0.
    error_[i] = a == 1 ? upper_[i] - q : a == -1 ? lower_[i] - q : 0.0;
  }
}

MechanicalJointLimits::MechanicalJointLimits(const Model& model, double margin, double gain)
    : Task(model, "mechanical_joint_limits", (require_arm(model, "mechanical joint limits"), 1), 1,
           TaskKind::Equality, gain),
      soft_lower_(model.lower().array() + margin),
      soft_upper_(model.upper().array() - margin) {
  if (!(margin >= 0.0) || !std::isfinite(margin)) throw BoundsError("margin: need a finite margin >= 0");
  for (int i = 0; i < model.n_arm(); ++i) {
    if (soft_lower_[i] > soft_upper_[i]) {
      throw BoundsError("margin: joint '" + model.arm_joint_names()[i] + "' range is narrower than 2 margin");
    }
  }
}

void MechanicalJointLimits::compute(const Data& data) {
  // seed 000 Sec. VI-B3: sigma_MJL = sum_i l_i(q_i), piecewise quadratic outside the soft limits.
  const int n = model_.n_arm();
  double sigma = 0.0;
  J_.setZero();
  for (int i = 0; i < n; ++i) {
    const double q = data.zeta[kinematics::kVehicleDof + i];
    double bound = q;
    if (q <= soft_lower_[i]) bound = soft_lower_[i];
    if (q > soft_upper_[i]) bound = soft_upper_[i];
    const double d = bound - q;
    sigma += d * d / (2.0 * n);
    J_(0, kinematics::kVehicleDof + i) = -d / n;  // d l_i / d q_i = (q - bound) / n_M
  }
  value_[0] = sigma;
  error_[0] = -sigma;  // sigma_d = 0
}

}  // namespace aeroqp::tasks
