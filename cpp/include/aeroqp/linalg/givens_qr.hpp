#pragma once
// QR of a matrix whose columns come and go one at a time, with Q kept explicitly and updated by Givens
// rotations: appending a column or removing one costs O(rows^2), not a refactorization. Used by the active
// set's EQP on a selection null space, whose least squares changes by one column per iteration.
#include <Eigen/Core>
#include <vector>

namespace aeroqp::linalg {

using Eigen::Index;

/// The factorization M = Q [R; 0] of M (rows x size(), of full column rank): Q (rows x rows) orthogonal, R
/// (size() x size()) upper triangular. Each column carries the caller's id (the column of the matrix it was
/// taken from). Capacity-sized: nothing allocates after reserve().
class GivensQr {
 public:
  /// Capacity (allocates): columns of up to max_rows entries, at most max_cols of them.
  void reserve(Index max_rows, Index max_cols);
  /// Q = I and no columns, for columns of `rows` entries (<= the reserved capacity).
  void reset(Index rows);
  Index rows() const { return rows_; }
  Index size() const { return k_; }
  /// The id given to column pos when it was appended.
  Index id(Index pos) const { return ids_[static_cast<std::size_t>(pos)]; }

  /// Appends column c (rows() contiguous entries) as the last one. Returns false, R unchanged, when the
  /// part of c outside the span of the columns held has norm <= tol, or when size() == rows() or the
  /// capacity is full (Q may then differ in its last rows() - size() columns: still a valid factorization).
  bool append(const double* c, Index id, double tol);
  /// Removes column pos; the others keep their order.
  void remove(Index pos);
  /// x (size() entries) <- the minimiser of |M x - g|, g (rows() entries).
  void solve(const double* g, double* x) const;

 private:
  /// Rotation of rows (i, i + 1) of Q^T (columns i, i + 1 of Q) with cosine c and sine s.
  void rotate_q(Index i, double c, double s);
  Eigen::MatrixXd Q_, R_;
  Eigen::VectorXd w_;
  std::vector<Index> ids_;
  Index rows_ = 0, k_ = 0;
};

}  // namespace aeroqp::linalg
