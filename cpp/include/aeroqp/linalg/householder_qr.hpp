#pragma once
// Householder QR, optionally with column pivoting, on a capacity-sized buffer: factorizing any
// rows x cols matrix that fits the capacity allocates nothing. Used by the hierarchical solvers to get
// rank, null-space bases and minimum-norm least-squares solutions of small dense blocks.
#include <Eigen/Core>
#include <vector>

namespace aeroqp::linalg {

using Eigen::Index;

class HouseholderQr {
 public:
  HouseholderQr() = default;
  HouseholderQr(Index max_rows, Index max_cols, Index max_rhs_cols = 0) {
    reserve(max_rows, max_cols, max_rhs_cols);
  }

  /// Sizes the buffers (allocates): afterwards any matrix up to max_rows x max_cols factorizes in place
  /// and apply_qt() takes right-hand sides of up to max(max_rows, max_cols, max_rhs_cols) columns.
  void reserve(Index max_rows, Index max_cols, Index max_rhs_cols = 0);
  Index max_rows() const { return qr_.rows(); }
  Index max_cols() const { return qr_.cols(); }

  /// The rows x cols block the caller fills before factorize(); factorize() overwrites it with the factors.
  Eigen::Block<Eigen::MatrixXd> matrix(Index rows, Index cols);

  /// Factorizes the filled block as A P = Q R (P = identity without pivoting) and returns the rank.
  /// With pivoting, the column of largest remaining norm is taken next and the factorization stops once
  /// every remaining column norm is <= tol, so the number of Householder reflectors is the numerical rank.
  /// Without pivoting, min(rows, cols) reflectors are built and the rank counts the |R_kk| > tol.
  Index factorize(bool pivoting, double tol);

  Index rows() const { return rows_; }
  Index cols() const { return cols_; }
  Index rank() const { return rank_; }
  Index reflectors() const { return reflectors_; }
  /// Column j of A P is column perm(j) of A.
  Index perm(Index j) const { return perm_[static_cast<std::size_t>(j)]; }
  /// The upper-triangular factor: R(i, j) for i <= j, i < reflectors().
  auto r() const { return qr_.topLeftCorner(reflectors_, cols_).triangularView<Eigen::Upper>(); }
  double r(Index i, Index j) const { return qr_(i, j); }
  /// Top-left k x k block of R (k <= reflectors()), for triangular solves.
  auto r_block(Index k) const { return qr_.topLeftCorner(k, k).triangularView<Eigen::Upper>(); }
  /// Its transpose (lower triangular), for solves with R^T.
  auto r_block_transpose(Index k) const {
    return qr_.topLeftCorner(k, k).transpose().triangularView<Eigen::Lower>();
  }

  /// v (rows) <- Q v.
  void apply_q(Eigen::Ref<Eigen::VectorXd> v) const;
  /// v (rows) <- Q^T v.
  void apply_qt(Eigen::Ref<Eigen::VectorXd> v) const;
  /// Each column of m (rows x k) <- Q^T column.
  void apply_qt_columns(Eigen::Ref<Eigen::MatrixXd> m) const;
  /// out (rows x (rows - reflectors())) <- the last columns of Q. With pivoting this is an orthonormal
  /// basis of the orthogonal complement of the (numerical) range of A.
  void complement_basis(Eigen::Ref<Eigen::MatrixXd> out) const;

 private:
  Eigen::MatrixXd qr_;
  Eigen::VectorXd tau_;
  Eigen::VectorXd norms_;
  Eigen::VectorXd norms_ref_;
  mutable Eigen::VectorXd work_;
  std::vector<Index> perm_;
  Index rows_ = 0, cols_ = 0, rank_ = 0, reflectors_ = 0;
};

}  // namespace aeroqp::linalg
