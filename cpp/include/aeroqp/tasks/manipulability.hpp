#pragma once
// Measure of manipulability (seed 002 eq 21) as a task with its analytic gradient.
#include <Eigen/Cholesky>

#include "aeroqp/tasks/task.hpp"

namespace aeroqp::tasks {

/// sigma = m = sqrt(det(J_c J_c^T)) (seed 002 eq 21) with J_c the actuated columns of a frame Jacobian
/// (all 6 rows, or the 3 linear rows with position_only); J = dm/dzeta (1 x n_dof), from
/// dm/dzeta_k = m tr((J_c J_c^T)^-1 J_c dJ_c^T) with dJ = kinematics::jacobian_derivative. Inequality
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
  int frame_;
  bool position_only_;
  Eigen::MatrixXd J_frame_, dJ_, J_c_, dJ_c_, A_, A_inv_J_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace aeroqp::tasks
