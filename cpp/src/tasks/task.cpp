#include "aeroqp/tasks/task.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "aeroqp/errors.hpp"

namespace aeroqp::tasks {

void require_vector(const char* what, const Eigen::Ref<const Eigen::VectorXd>& v, long n) {
  require_shape(what, v.size(), 1, n, 1);
  require_finite(what, v.data(), v.size());
}

Task::Task(const Model& model, std::string name, int rows, int value_size, TaskKind kind, double gain)
    : model_(model),
      value_(Eigen::VectorXd::Zero(value_size)),
      J_(Eigen::MatrixXd::Zero(rows, model.n_dof())),
      error_(Eigen::VectorXd::Zero(rows)),
      lower_(Eigen::VectorXd::Constant(rows, -std::numeric_limits<double>::infinity())),
      upper_(Eigen::VectorXd::Constant(rows, std::numeric_limits<double>::infinity())),
      drift_(Eigen::VectorXd::Zero(rows)),
      feedforward_(Eigen::VectorXd::Zero(rows)),
      name_(std::move(name)),
      kind_(kind),
      rows_(rows),
      gain_(0.0),
      target_velocity_(Eigen::VectorXd::Zero(rows)),
      velocity_lower_(Eigen::VectorXd::Zero(rows)),
      velocity_upper_(Eigen::VectorXd::Zero(rows)) {
  if (rows <= 0) throw EmptyLevelError("task '" + name_ + "' needs at least one row");
  set_gain(gain);
}

void Task::set_gain(double gain) {
  if (!(gain >= 0.0) || !std::isfinite(gain)) {
    throw BoundsError("gain: task '" + name_ + "' needs a finite gain >= 0, got " + std::to_string(gain));
  }
  gain_ = gain;
}

void Task::set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& sigma_d_dot) {
  require_vector("sigma_d_dot", sigma_d_dot, rows_);
  feedforward_ = sigma_d_dot;
}

void Task::set_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower, const Eigen::Ref<const Eigen::VectorXd>& upper) {
  require_shape("lower", lower.size(), 1, rows_, 1);
  require_shape("upper", upper.size(), 1, rows_, 1);
  for (int i = 0; i < rows_; ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i])) throw NonFiniteError("lower / upper hold NaN");
    if (lower[i] > upper[i]) {
      throw BoundsError("lower / upper: row " + std::to_string(i) + " of task '" + name_ + "' has lower > upper");
    }
    if (lower[i] == std::numeric_limits<double>::infinity() || upper[i] == -std::numeric_limits<double>::infinity()) {
      throw BoundsError("lower / upper: row " + std::to_string(i) + " of task '" + name_ +
                        "' has lower = +inf or upper = -inf (no feasible value)");
    }
  }
  lower_ = lower;
  upper_ = upper;
}

void Task::update(const Data& data) {
  if (data.zeta.size() != model_.n_dof()) throw ShapeError("data: sized for another model");
  compute(data);
  if (kind_ == TaskKind::Equality) {
    // x - x is 0 for a finite x, NaN for +-inf or NaN: `residue` stays 0 exactly while every target row is
    // finite, which (gain * inf is inf or NaN, also for a zero gain) also vouches for the error and the
    // drift.
    double residue = 0.0;
    for (int i = 0; i < rows_; ++i) {
      // seed 002 eq 16: task velocity = feed-forward + gain * error (minus the motion already given by
      // drift).
      const double v = feedforward_[i] + gain_ * error_[i] - drift_[i];
      target_velocity_[i] = v;
      residue += v - v;
    }
    for (Eigen::Index i = 0; i < value_.size(); ++i) residue += value_[i] - value_[i];
    // The messages (which buffer overflowed) are built on the rare failure only.
    if (residue != 0.0 || (!finite_jacobian_ && !all_finite(J_))) require_finite_rows();
    return;
  }
  for (int i = 0; i < rows_; ++i) {
    // A bound at infinity stays there (gain * inf), also for a zero gain.
    velocity_lower_[i] = std::isinf(lower_[i]) ? lower_[i] : gain_ * (lower_[i] - value_[i]) - drift_[i];
    velocity_upper_[i] = std::isinf(upper_[i]) ? upper_[i] : gain_ * (upper_[i] - value_[i]) - drift_[i];
  }
  require_finite_rows();
}

void Task::set_error_to_lower_margin() {
  for (int i = 0; i < rows_; ++i) {
    error_[i] = kind_ == TaskKind::Inequality && std::isinf(lower_[i]) ? 0.0 : lower_[i] - value_[i];
  }
}

void Task::require_finite_rows() const {
  // Finite but huge inputs (targets, references, feed-forwards, radii near DBL_MAX) can overflow; a solver
  // must never receive such rows. Bounds may be infinite (an unbounded side), but not NaN nor the wrong
  // infinity (lower = +inf or upper = -inf leaves no feasible velocity).
  const char* bad = nullptr;
  if (!all_finite(value_)) bad = "value";
  else if (!finite_jacobian_ && !all_finite(J_)) bad = "Jacobian";
  else if (!all_finite(drift_)) bad = "drift";
  else if (!all_finite(error_) || (kind_ == TaskKind::Equality && !all_finite(target_velocity_))) bad = "error";
  else if (kind_ == TaskKind::Inequality) {
    for (int i = 0; i < rows_; ++i) {
      if (!(velocity_lower_[i] < std::numeric_limits<double>::infinity()) ||
          !(velocity_upper_[i] > -std::numeric_limits<double>::infinity())) {
        bad = "velocity bounds";
      }
    }
  }
  if (bad != nullptr) {
    throw NonFiniteError("data: task '" + name_ + "' is not finite at this configuration (its " + bad +
                         " overflowed: a target, reference, feed-forward or parameter too large?)");
  }
}

}  // namespace aeroqp::tasks
