#pragma once
// Joint position and velocity limits of the actuated variables, turned each control cycle into bounds on
// the actuated velocities zeta_c_dot (the decision variables of the hierarchy). The control step places
// them either as hard variable bounds (above every level) or as an inequality task inside a level.
#include <vector>

#include <Eigen/Core>

#include "aeroqp/kinematics/model.hpp"

namespace aeroqp::control {

/// Velocity bounds of the actuated DOF (n_actuated entries, in the order of Model::actuated_indices()):
///   lower_j = clamp(gain (q_min_j - q_j), -v_max_j, v_max_j),
///   upper_j = max(lower_j, min(v_max_j, gain (q_max_j - q_j))).
/// An explicit-Euler step of period dt then covers at most gain * dt of the distance left to a position
/// limit (gain * dt < 1: it never crosses the limit); a configuration already beyond a limit is driven
/// back, no faster than v_max (-v_max <= lower <= upper <= v_max). Position limits default to the model's
/// arm limits, velocity limits to the model's arm velocity limits; the vehicle DOF have none (+-inf).
/// Updating allocates nothing.
class ActuationLimits {
 public:
  /// Not from the papers: 50 1/s lets one 100 Hz step cover half of the distance left to a position limit
  /// (gain * dt = 0.5, the fraction Pink uses for its configuration limits).
  static constexpr double kDefaultPositionGain = 50.0;

  explicit ActuationLimits(const kinematics::Model& model, double position_gain = kDefaultPositionGain);

  int size() const { return static_cast<int>(lower_.size()); }
  /// Position limits q_min, q_max (n_actuated; rad or m, +-inf allowed, q_min <= q_max). BoundsError /
  /// ShapeError / NonFiniteError naming the argument.
  void set_position_limits(const Eigen::Ref<const Eigen::VectorXd>& q_min,
                           const Eigen::Ref<const Eigen::VectorXd>& q_max);
  /// Velocity limits v_max (n_actuated; rad/s or m/s, > 0, +inf allowed).
  void set_velocity_limits(const Eigen::Ref<const Eigen::VectorXd>& v_max);
  /// Position gain (1/s, > 0).
  void set_position_gain(double gain);

  const Eigen::VectorXd& position_lower() const { return q_min_; }
  const Eigen::VectorXd& position_upper() const { return q_max_; }
  const Eigen::VectorXd& velocity_limit() const { return v_max_; }
  double position_gain() const { return gain_; }

  /// Recomputes the bounds at configuration zeta (n_dof; its actuated entries are q). Allocation-free.
  void update(const Eigen::Ref<const Eigen::VectorXd>& zeta);
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

 private:
  std::vector<int> actuated_;
  Eigen::VectorXd q_min_, q_max_, v_max_, lower_, upper_;
  double gain_ = kDefaultPositionGain;
};

}  // namespace aeroqp::control
