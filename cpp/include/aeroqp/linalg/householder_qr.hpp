#pragma once
// Householder QR, optionally with column pivoting, on a capacity-sized buffer: factorizing any
// rows x cols matrix that fits the capacity allocates nothing. Used by the hierarchical solvers to get
// rank, null-space bases and minimum-norm least-squares solutions of small dense blocks.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace aeroqp::linalg {

using Eigen::Index;

/// plain_norm_or's norm from ssq, the plain sum of squares of the m values value(i) however it was summed.
template <typename Value, typename Scaled>
double norm_from_squares(double ssq, Index m, const Value& value, const Scaled& scaled) {
  if (ssq >= 1e-280 && ssq <= 1e280) return std::sqrt(ssq);
  Index zeros = 0;
  while (zeros < m && value(zeros) == 0.0) ++zeros;
  return zeros == m ? 0.0 : scaled();
}

/// The norm of the m values value(i) (a callable) by their plain sum of squares where that is exact to
/// rounding: below 1e280 no square overflowed, above 1e-280 the squares that underflowed (< 1e-307 each) are
/// beneath the rounding of the sum. Otherwise 0 when every value is 0, else scaled(): a norm that is safe
/// at extreme scales (and says what Inf and NaN give).
template <typename Value, typename Scaled>
double plain_norm_or(Index m, const Value& value, const Scaled& scaled) {
  double ssq = 0.0;
  for (Index i = 0; i < m; ++i) {
    const double v = value(i);
    ssq += v * v;
  }
  return norm_from_squares(ssq, m, value, scaled);
}

// Short contiguous vectors (1-8 entries: the active set's reflectors and column norms) two entries at a time
// in Eigen's fixed-size 2-vectors (one SIMD register, unaligned): half the instructions of a scalar loop
// (the kernel compiles without the auto-vectorizer) and none of the set-up of Eigen's dynamic-size
// reductions, which dominates at these lengths.
using PairMap = Eigen::Map<Eigen::Vector2d, Eigen::Unaligned>;
using ConstPairMap = Eigen::Map<const Eigen::Vector2d, Eigen::Unaligned>;

/// The dot product of m entries of a and b.
inline double short_dot(const double* a, const double* b, Index m) {
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();
  Index i = 0;
  for (; i + 2 <= m; i += 2) acc += ConstPairMap(a + i).cwiseProduct(ConstPairMap(b + i));
  double s = acc[0] + acc[1];
  if (i < m) s += a[i] * b[i];
  return s;
}

/// x <- x - s v on m entries.
inline void short_axpy(double s, const double* v, double* x, Index m) {
  Index i = 0;
  for (; i + 2 <= m; i += 2) PairMap(x + i) -= s * ConstPairMap(v + i);
  if (i < m) x[i] -= s * v[i];
}

/// |x| of m contiguous entries: plain_norm_or (summed by pairs) with Eigen's scaled blueNorm (extreme
/// scales, Inf, NaN).
double column_norm(const double* x, Index m);

/// Column pivoting of a Householder QR (LAPACK xGEQP3), shared by HouseholderQr and hqp::WorkingSetQr: the
/// column of largest remaining norm goes first; the norms of the columns' trailing parts are downdated after
/// each reflector and recomputed where the downdate could have lost them to cancellation.
class ColumnPivoting {
 public:
  void reserve(Index max_cols);
  /// Identity permutation over the columns of a, and (norms: for pivot()) their norms.
  void start(Eigen::Ref<Eigen::MatrixXd> a, bool norms = true);
  /// The column of largest remaining norm among k.. of a: false when that norm is <= tol, else it is
  /// swapped into column k (with its norms and permutation entry).
  bool pivot(Eigen::Ref<Eigen::MatrixXd> a, Index k, double tol);
  /// After reflector k has been applied to the columns after k of a: their norms below row k.
  void downdate(Eigen::Ref<Eigen::MatrixXd> a, Index k);
  /// Column j of A P is column perm(j) of A.
  Index perm(Index j) const { return perm_[static_cast<std::size_t>(j)]; }

 private:
  Eigen::VectorXd norms_, ref_;
  std::vector<Index> perm_;
};

// Inline: called once per column and reflector of the small blocks, where a call costs as much as the work.
inline void ColumnPivoting::start(Eigen::Ref<Eigen::MatrixXd> a, bool norms) {
  for (Index j = 0; j < a.cols(); ++j) {
    perm_[static_cast<std::size_t>(j)] = j;
    if (norms) norms_[j] = ref_[j] = column_norm(a.col(j).data(), a.rows());
  }
}

inline bool ColumnPivoting::pivot(Eigen::Ref<Eigen::MatrixXd> a, Index k, double tol) {
  Index best = k;
  for (Index j = k + 1; j < a.cols(); ++j) {
    if (norms_[j] > norms_[best]) best = j;
  }
  if (norms_[best] <= tol) return false;
  if (best != k) {
    a.col(k).swap(a.col(best));
    std::swap(norms_[k], norms_[best]);
    std::swap(ref_[k], ref_[best]);
    std::swap(perm_[static_cast<std::size_t>(k)], perm_[static_cast<std::size_t>(best)]);
  }
  return true;
}

inline void ColumnPivoting::downdate(Eigen::Ref<Eigen::MatrixXd> a, Index k) {
  // A downdated norm below this fraction of its reference is recomputed (the xGEQP3 safeguard).
  const double recompute = std::sqrt(std::numeric_limits<double>::epsilon());
  const Index m = a.rows();
  for (Index j = k + 1; j < a.cols(); ++j) {
    if (norms_[j] == 0.0) continue;
    const double ratio = std::abs(a(k, j)) / norms_[j];
    const double t = std::max(0.0, 1.0 - ratio * ratio);
    const double scaled = norms_[j] / ref_[j];
    if (t * scaled * scaled <= recompute) {
      norms_[j] = ref_[j] = column_norm(a.col(j).data() + k + 1, m - k - 1);
    } else {
      norms_[j] *= std::sqrt(t);
    }
  }
}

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
  Index perm(Index j) const { return pivots_.perm(j); }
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
  mutable Eigen::VectorXd work_;
  ColumnPivoting pivots_;
  Index rows_ = 0, cols_ = 0, rank_ = 0, reflectors_ = 0;
};

}  // namespace aeroqp::linalg
