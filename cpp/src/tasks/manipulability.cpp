#include "aeroqp/tasks/manipulability.hpp"

#include <cmath>
#include <limits>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "aeroqp/linalg/manipulability.hpp"

namespace aeroqp::tasks {

Manipulability::Manipulability(const Model& model, int frame, double minimum, bool position_only, double gain)
    : Task(model, "manipulability:" + model.frame_name(frame), 1, 1, TaskKind::Inequality, gain),
      frame_(frame),
      position_only_(position_only),
      J_frame_(Eigen::MatrixXd::Zero(6, model.n_dof())),
      J_c_(Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model.n_actuated())),
      A_inv_J_(Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model.n_actuated())),
      G_(3, model.n_dof()),
      H_(3, model.n_dof()) {
  model.require_frame(frame, "frame");
  if (!(minimum >= 0.0) || !std::isfinite(minimum)) throw BoundsError("minimum: need a finite value >= 0");
  lower_[0] = minimum;
}

void Manipulability::compute(const Data& data) {
  kinematics::frame_jacobian(model_, data, frame_, J_frame_);
  const auto& act = model_.actuated_indices();
  for (std::size_t c = 0; c < act.size(); ++c) J_c_.col(static_cast<long>(c)) = J_frame_.col(act[c]);
  if (position_only_) {
    compute_rows<3>(llt3_);
  } else {
    compute_rows<6>(llt6_);
  }
}

template <int M>
void Manipulability::compute_rows(Eigen::LLT<Eigen::Matrix<double, M, M>>& llt) {
  const auto J_c = J_c_.topRows<M>();
  // seed 002 eq 21 (linalg::manipulability) on the Cholesky factor of J J^T = L L^T: m = prod(diag(L)).
  // lazyProduct: coefficient-wise products, faster than the GEMM kernel at these small sizes.
  const Eigen::Matrix<double, M, M> A = J_c.lazyProduct(J_c.transpose());
  llt.compute(A);
  double mom = 0.0;
  bool regular = false;
  if (llt.info() == Eigen::Success) {
    const auto L_diag = llt.matrixLLT().diagonal();
    mom = linalg::manipulability(L_diag, M, J_c.cols());
    regular = L_diag.minCoeff() > kSingularRatio * L_diag.maxCoeff();
  }
  value_[0] = mom;
  set_error_to_lower_margin();
  J_.setZero();
  if (!regular) return;  // numerically singular: m is rounding noise and has no usable gradient
  auto A_inv_J = A_inv_J_.topRows<M>();
  const Eigen::Matrix<double, M, M> A_inv = llt.solve(Eigen::Matrix<double, M, M>::Identity());
  A_inv_J = A_inv.lazyProduct(J_c);  // (J J^T)^-1 J
  // dm/dzeta_k = m tr((J J^T)^-1 J dJ^T) = m sum_i <B_i, dJ_i / dzeta_k> with B = (J J^T)^-1 J, and dJ_i from
  // kinematics::jacobian_derivative: k < i gives [w_k x v_i; w_k x w_i], k >= i gives [w_i x v_k; 0]. So
  //   <B_i, dJ_i> = w_k . g_i (k < i),  v_k . h_i (k >= i),  g_i = v_i x B_i^v + w_i x B_i^w,  h_i = B_i^v x w_i
  // and the gradient is a suffix sum of g and a prefix sum of h over the actuated columns: O(n_dof).
  const auto& act = model_.actuated_indices();
  G_.setZero();
  H_.setZero();
  for (std::size_t c = 0; c < act.size(); ++c) {
    const int i = act[c];
    const Eigen::Vector3d v_i = J_frame_.block<3, 1>(0, i), w_i = J_frame_.block<3, 1>(3, i);
    const Eigen::Vector3d B_v = A_inv_J.template block<3, 1>(0, static_cast<long>(c));
    G_.col(i) = v_i.cross(B_v);
    if constexpr (M == 6) G_.col(i) += w_i.cross(Eigen::Vector3d(A_inv_J.template block<3, 1>(3, static_cast<long>(c))));
    H_.col(i) = B_v.cross(w_i);
  }
  Eigen::Vector3d suffix_g = G_.rowwise().sum(), prefix_h = Eigen::Vector3d::Zero();
  for (int k = 0; k < model_.n_dof(); ++k) {
    suffix_g -= G_.col(k);  // sum over i > k
    prefix_h += H_.col(k);  // sum over i <= k
    J_(0, k) = mom * (J_frame_.block<3, 1>(3, k).dot(suffix_g) + J_frame_.block<3, 1>(0, k).dot(prefix_h));
  }
}

}  // namespace aeroqp::tasks
