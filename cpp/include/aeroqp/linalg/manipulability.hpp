#pragma once
// Measure of manipulability (seed 002 eq 21): m = sqrt(det(J J^T)).
#include <Eigen/Core>
#include <Eigen/SVD>

namespace aeroqp::linalg {

using Eigen::Index;

/// seed 002 eq 21 from the singular values of a rows x cols J: sqrt(det(J J^T)) = prod(sigma_i) when
/// rows <= cols, and 0 when rows > cols (J J^T is then singular).
double manipulability(const Eigen::Ref<const Eigen::VectorXd>& singular_values, Index rows, Index cols);

/// Preallocated evaluator of seed 002 eq 21 for rows x cols Jacobians (singular values only).
class Manipulability {
 public:
  Manipulability() = default;
  Manipulability(Index rows, Index cols);
  /// m = sqrt(det(J J^T)) of J (rows x cols); allocates nothing.
  double operator()(const Eigen::Ref<const Eigen::MatrixXd>& J);

 private:
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::MatrixXd copy_;
};

}  // namespace aeroqp::linalg
