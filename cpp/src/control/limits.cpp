#include "aeroqp/control/limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "aeroqp/errors.hpp"

namespace aeroqp::control {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

ActuationLimits::ActuationLimits(const kinematics::Model& model, double position_gain)
    : actuated_(model.actuated_indices()) {
  const Eigen::Index n = static_cast<Eigen::Index>(actuated_.size());
  q_min_.setConstant(n, -kInf);
  q_max_.setConstant(n, kInf);
  v_max_.setConstant(n, kInf);
  for (Eigen::Index j = 0; j < n; ++j) {
    const int arm = actuated_[static_cast<std::size_t>(j)] - kinematics::kVehicleDof;
    if (arm < 0) continue;
    q_min_[j] = model.lower()[arm];
    q_max_[j] = model.upper()[arm];
    v_max_[j] = model.velocity_limit()[arm];
  }
  lower_.setConstant(n, -kInf);
  upper_.setConstant(n, kInf);
  set_position_gain(position_gain);
}

void ActuationLimits::set_position_limits(const Eigen::Ref<const Eigen::VectorXd>& q_min,
                                          const Eigen::Ref<const Eigen::VectorXd>& q_max) {
  require_shape("q_min", q_min.size(), 1, size(), 1);
  require_shape("q_max", q_max.size(), 1, size(), 1);
  for (int j = 0; j < size(); ++j) {
    if (std::isnan(q_min[j])) throw NonFiniteError("q_min holds NaN");
    if (std::isnan(q_max[j])) throw NonFiniteError("q_max holds NaN");
    if (q_min[j] > q_max[j] || q_min[j] == kInf || q_max[j] == -kInf) {
      throw BoundsError("q_min / q_max: entry " + std::to_string(j) + " needs q_min <= q_max, q_min < +inf and "
                        "q_max > -inf, got [" + std::to_string(q_min[j]) + ", " + std::to_string(q_max[j]) + "]");
    }
  }
  q_min_ = q_min;
  q_max_ = q_max;
}

void ActuationLimits::set_velocity_limits(const Eigen::Ref<const Eigen::VectorXd>& v_max) {
  require_shape("v_max", v_max.size(), 1, size(), 1);
  for (int j = 0; j < size(); ++j) {
    if (!(v_max[j] > 0.0)) {
      throw BoundsError("v_max: entry " + std::to_string(j) + " must be > 0 (+inf: unlimited), got " +
                        std::to_string(v_max[j]));
    }
  }
  v_max_ = v_max;
}

void ActuationLimits::set_position_gain(double gain) {
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    throw BoundsError("position_gain: expected a finite gain > 0 (1/s), got " + std::to_string(gain));
  }
  gain_ = gain;
}

void ActuationLimits::update(const Eigen::Ref<const Eigen::VectorXd>& zeta) {
  for (int j = 0; j < size(); ++j) {
    const double q = zeta[actuated_[static_cast<std::size_t>(j)]];
    // An infinite position limit leaves the velocity limit alone (gain * inf, never inf - inf).
    const double from_lower = std::isinf(q_min_[j]) ? -kInf : gain_ * (q_min_[j] - q);
    const double from_upper = std::isinf(q_max_[j]) ? kInf : gain_ * (q_max_[j] - q);
    lower_[j] = std::clamp(from_lower, -v_max_[j], v_max_[j]);
    upper_[j] = std::max(lower_[j], std::min(v_max_[j], from_upper));
  }
}

}  // namespace aeroqp::control
