#pragma once
// QR factorization of the active-set method's working set, updated one column at a time. The columns are
// the working-set constraint normals in null-space coordinates (rows() entries each); W = Q R with Q the
// product H_0 H_1 ... H_{k-1} of Householder reflectors. Appending a constraint costs O(rows k) instead of
// a refactorization; dropping member p keeps the reflectors of the members before p (the Householder QR
// of the leading columns does not depend on the later ones) and the caller re-appends the rest.
// It also factorizes a whole block with column pivoting (rank-revealing: the level objectives and the rows
// a level freezes), in plain loops: the active set's blocks are small, where Eigen's blocked Householder
// kernels cost more in dispatch than in arithmetic.
#include <Eigen/Core>
#include <vector>

#include "aeroqp/linalg/householder_qr.hpp"

namespace aeroqp::hqp {

class WorkingSetQr {
 public:
  /// Capacity (allocates): columns of up to max_rows entries, up to max(max_rows, max_cols) of them.
  void reserve(Eigen::Index max_rows, Eigen::Index max_cols = 0);
  /// Empties the factorization for columns of `rows` entries (<= the reserved capacity).
  void reset(Eigen::Index rows);
  Eigen::Index rows() const { return rows_; }
  Eigen::Index size() const { return k_; }

  /// Appends column c (rows() entries). Returns false and keeps nothing when the part of c outside the
  /// span of the columns held has norm <= tol (|R_kk| <= tol), or when size() == rows().
  bool append(const Eigen::Ref<const Eigen::VectorXd>& c, double tol);
  /// Keeps the first k columns.
  void truncate(Eigen::Index k) { k_ = k < k_ ? k : k_; }

  /// Block form. The rows x cols block to fill before factorize_pivoted() (which overwrites it).
  Eigen::Block<Eigen::MatrixXd> matrix(Eigen::Index rows, Eigen::Index cols);
  /// A P = Q R with column pivoting (largest remaining norm first), stopping once every remaining column
  /// norm is <= tol: size() = the numerical rank. Column j of A P is column perm(j) of A.
  Eigen::Index factorize_pivoted(double tol);
  Eigen::Index cols() const { return cols_; }
  Eigen::Index perm(Eigen::Index j) const { return pivots_.perm(j); }
  /// R(i, j) for i <= j, i < size(), j < cols().
  double r(Eigen::Index i, Eigen::Index j) const { return qr_(i, j); }
  /// out (rows() x (rows() - size())) <- the last columns of Q: an orthonormal basis of the complement
  /// of the span of the columns.
  void complement_basis(Eigen::Ref<Eigen::MatrixXd> out) const;

  /// Compact WY form Q = H_0 ... H_{k-1} = I - V T V^T (k = size(); LAPACK xLARFT, forward, columnwise):
  /// V (rows() x k) unit lower trapezoidal, T (k x k) upper triangular.
  void compact_wy(Eigen::Ref<Eigen::MatrixXd> V, Eigen::Ref<Eigen::MatrixXd> T) const;

  /// v (rows()) <- H_{to-1} ... H_from v: with from = 0 and to = size(), v <- Q^T v.
  void apply_qt(Eigen::Ref<Eigen::VectorXd> v, Eigen::Index from, Eigen::Index to) const;
  void apply_qt(Eigen::Ref<Eigen::VectorXd> v) const { apply_qt(v, 0, k_); }
  /// v <- H_from ... H_{to-1} v: undoes apply_qt(v, from, to); with from = 0 and to = size(), v <- Q v.
  void apply_q(Eigen::Ref<Eigen::VectorXd> v, Eigen::Index from, Eigen::Index to) const;
  void apply_q(Eigen::Ref<Eigen::VectorXd> v) const { apply_q(v, 0, k_); }
  /// Each column of m (rows() x c) <- H_{to-1} ... H_from column.
  void apply_qt_columns(Eigen::Ref<Eigen::MatrixXd> m, Eigen::Index from, Eigen::Index to) const;
  /// Each column of m <- H_from ... H_{to-1} column (undoes apply_qt_columns over the same range).
  void apply_q_columns(Eigen::Ref<Eigen::MatrixXd> m, Eigen::Index from, Eigen::Index to) const;
  /// z (k entries, k <= size(); default size()) <- R_k^-T z with R_k the leading k x k block of R.
  void solve_rt(Eigen::Ref<Eigen::VectorXd> z, Eigen::Index k) const;
  void solve_rt(Eigen::Ref<Eigen::VectorXd> z) const { solve_rt(z, k_); }
  /// z (size()) <- R^-1 z.
  void solve_r(Eigen::Ref<Eigen::VectorXd> z) const;

 private:
  void reflect(Eigen::Index j, double* x) const;
  /// Householder reflector of column k's entries k..rows-1 onto e_k (stored in place). Returns beta = R_kk.
  double make_reflector(Eigen::Index k);
  Eigen::MatrixXd qr_;  ///< R on and above the diagonal, reflector j's essential part below (j, j)
  Eigen::VectorXd tau_;
  linalg::ColumnPivoting pivots_;
  /// Per reflector: the row of the only nonzero entry of its essential part, or -1. Constraint normals
  /// that are rows of a selection matrix give such reflectors (variable bounds, joint limits while the
  /// null space is still a selection of the variables); applying one costs O(1) instead of O(rows).
  std::vector<Eigen::Index> single_;
  Eigen::Index rows_ = 0, cols_ = 0, k_ = 0;
};

}  // namespace aeroqp::hqp
