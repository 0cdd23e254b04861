#include "aeroqp/tasks/manipulability.hpp"

#include <cmath>
#include <limits>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"

namespace aeroqp::tasks {

Manipulability::Manipulability(const Model& model, int frame, double minimum, bool position_only, double gain)
    : Task(model, "manipulability:" + model.frame_name(frame), 1, 1, TaskKind::Inequality, gain),
      frame_(frame),
      position_only_(position_only),
      J_frame_(Eigen::MatrixXd::Zero(6, model.n_dof())),
      dJ_(Eigen::MatrixXd::Zero(6, model.n_dof())),
      J_c_(Eigen::MatrixXd::Zero(position_only ? 3 : 6, model.n_actuated())),
      dJ_c_(Eigen::MatrixXd::Zero(position_only ? 3 : 6, model.n_actuated())),
      A_(Eigen::MatrixXd::Zero(position_only ? 3 : 6, position_only ? 3 : 6)),
      A_inv_J_(Eigen::MatrixXd::Zero(position_only ? 3 : 6, model.n_actuated())),
      llt_(position_only ? 3 : 6) {
  model.require_frame(frame, "frame");
  if (!(minimum >= 0.0) || !std::isfinite(minimum)) throw BoundsError("minimum: need a finite value >= 0");
  lower_[0] = minimum;
}

void Manipulability::compute(const Data& data) {
  kinematics::frame_jacobian(model_, data, frame_, J_frame_);
  const long m = J_c_.rows();
  const auto& act = model_.actuated_indices();
  for (std::size_t c = 0; c < act.size(); ++c) J_c_.col(static_cast<long>(c)) = J_frame_.col(act[c]).head(m);
  // seed 002 eq 21: m = sqrt(det(J J^T)) = prod(diag(L)) with J J^T = L L^T.
  A_.noalias() = J_c_ * J_c_.transpose();
  llt_.compute(A_);
  double mom = 0.0;
  bool regular = false;
  if (llt_.info() == Eigen::Success) {
    const auto L_diag = llt_.matrixLLT().diagonal();
    mom = L_diag.prod();
    regular = L_diag.minCoeff() > kSingularRatio * L_diag.maxCoeff();
  }
  value_[0] = mom;
  error_[0] = lower_[0] - mom;
  J_.setZero();
  if (!regular) return;  // numerically singular: m is rounding noise and has no usable gradient
  A_inv_J_ = J_c_;
  llt_.solveInPlace(A_inv_J_);  // (J J^T)^-1 J
  for (int k = 0; k < model_.n_dof(); ++k) {
    kinematics::jacobian_derivative(J_frame_, k, dJ_);
    for (std::size_t c = 0; c < act.size(); ++c) dJ_c_.col(static_cast<long>(c)) = dJ_.col(act[c]).head(m);
    // dm/dzeta_k = m tr((J J^T)^-1 J dJ^T)
    J_(0, k) = mom * A_inv_J_.cwiseProduct(dJ_c_).sum();
  }
}

}  // namespace aeroqp::tasks
