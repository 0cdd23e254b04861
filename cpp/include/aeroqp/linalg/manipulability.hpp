#pragma once
// Measure of manipulability (seed 002 eq 21): m = sqrt(det(J J^T)).
#include <Eigen/Core>
#include <Eigen/SVD>

namespace aeroqp::linalg {

using Eigen::Index;

/// seed 002 eq 21: m = sqrt(det(J J^T)) of a rows x cols J from the diagonal d of a triangular or diagonal
/// square root of J J^T: the singular values of J (SVD) or diag(L) with J J^T = L L^T (Cholesky); then
/// det(J J^T) = prod d_i^2 and m = prod(d_i) when rows <= cols, 0 when rows > cols (J J^T is singular).
template <typename Diagonal>
double manipulability(const Eigen::MatrixBase<Diagonal>& d, Index rows, Index cols) {
  if (rows > cols) return 0.0;
  return d.head(rows).prod();
}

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
