#pragma once
// Joint-limit tasks: the inequality task with hysteretic activation of seed 002 (eq 17-18) and the
// mechanical-joint-limit function of seed 000 (Sec. VI-B3).
#include <vector>

#include "aeroqp/tasks/task.hpp"

namespace aeroqp::tasks {

/// Arm joint limits as an inequality task (seed 002 eq 17-18), one row per arm joint: sigma = q,
/// J = J_q, bounds [q_min + delta, q_max - delta]. It also runs the activation function of eq 18 per joint
/// and side (activate at q >= q_max - alpha, release at q <= q_max - delta; mirrored at the lower limit,
/// delta > alpha) and the eq 17 error of an active row ((q_max - delta) - q), for the activation-based
/// task-priority scheme; error() is zero on inactive rows.
class JointLimits : public Task {
 public:
  /// alpha, delta: activation and deactivation margins (rad or m), 0 <= alpha < delta.
  JointLimits(const Model& model, double alpha, double delta, double gain = 1.0);
  double alpha() const { return alpha_; }
  double delta() const { return delta_; }
  /// Per row: +1 upper limit active, -1 lower limit active, 0 inactive (eq 18 state).
  const Eigen::VectorXi& activation() const { return activation_; }
  /// Clears the eq 18 state (all rows inactive).
  void reset_activation() { activation_.setZero(); }

 protected:
  void compute(const Data& data) override;

 private:
  double alpha_, delta_;
  Eigen::VectorXi activation_;
};

/// Mechanical joint limit avoidance (seed 000 Sec. VI-B3): sigma = sum_i l_i(q_i) with
/// l_i = (q_soft_min - q)^2 / (2 n_M) below the soft lower limit, (q_soft_max - q)^2 / (2 n_M) above the
/// soft upper limit, 0 between; soft limits `margin` inside the mechanical ones (5 deg in the paper).
/// Equality task towards sigma_d = 0 (one row).
class MechanicalJointLimits : public Task {
 public:
  static constexpr double kPaperMargin = 5.0 * 3.14159265358979323846 / 180.0;  // seed 000 Sec. VI-B3
  MechanicalJointLimits(const Model& model, double margin = kPaperMargin, double gain = 1.0);
  const Eigen::VectorXd& soft_lower() const { return soft_lower_; }
  const Eigen::VectorXd& soft_upper() const { return soft_upper_; }

 protected:
  void compute(const Data& data) override;

 private:
  Eigen::VectorXd soft_lower_, soft_upper_;
};

}  // namespace aeroqp::tasks
