#pragma once
// Measure of manipulability (seed 002 eq 21) as a task with its analytic gradient.
#include <Eigen/Cholesky>

#include "aeroqp/tasks/task.hpp"

namespace aeroqp::tasks {

/// sigma = m = sqrt(det(J_c J_c^T)) (seed 002 eq 21) with J_c the actuated columns of a frame Jacobian
/// (all 6 rows, or the 3 linear rows with position_only); J = dm/dzeta (1 x n_dof), from
/// dm/dzeta_k = m tr((J_c J_c^T)^-1 J_c dJ_c^T) with dJ of kinematics::jacobian_derivative (in O(n_dof)). Inequality
/// m >= minimum (the "special task" of seed 002 Sec. IV-E). At a numerically singular configuration (the
/// Cholesky factor of J_c J_c^T has a diagonal entry below kSingularRatio times its largest) the gradient is
/// set to zero.
class Manipulability : public Task {
 public:
  static constexpr double kSingularRatio = 1e-7;
  Manipulability(const Model& model, int frame, double minimum, bool position_only = false, double gain = 1.0);
  int frame() const { return frame_; }

 protected:
  void compute(const Data& data) override;

 private:
  template <int M>
  void compute_rows(Eigen::LLT<Eigen::Matrix<double, M, M>>& llt);

  int frame_;
  bool position_only_;
  Eigen::MatrixXd J_frame_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_c_, A_inv_J_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> G_, H_;
  Eigen::LLT<Eigen::Matrix3d> llt3_;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt6_;
};

}  // namespace aeroqp::tasks
