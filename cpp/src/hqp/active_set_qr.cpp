#include <algorithm>
#include <cmath>

#include "aeroqp/errors.hpp"
#include "aeroqp/hqp/working_set_qr.hpp"

namespace aeroqp::hqp {

using Eigen::Index;

namespace {
// Essential parts up to this length are applied by pairs of entries (linalg::short_dot, short_axpy); longer
// ones by Eigen's vectorized dot and axpy, cheaper from about 9 entries on (a sweep over n = 16 and 32 in
// bench_hqp).
constexpr Index kShortReflector = 8;
}  // namespace

void WorkingSetQr::reserve(Index max_rows, Index max_cols) {
  const Index rows = std::max<Index>(max_rows, 1), cols = std::max<Index>({max_rows, max_cols, 1});
  qr_.setZero(rows, cols);
  tau_.setZero(cols);
  pivots_.reserve(cols);
  single_.assign(static_cast<std::size_t>(cols), -1);
  rows_ = cols_ = k_ = 0;
}

void WorkingSetQr::reset(Index rows) {
  if (rows > qr_.rows() || rows < 0) {
    throw ShapeError("WorkingSetQr::reset: " + std::to_string(rows) + " rows exceed the reserved " +
                     std::to_string(qr_.rows()));
  }
  rows_ = rows;
  k_ = 0;
}

void WorkingSetQr::reflect(Index j, double* x) const {
  // x <- (I - tau v v^T) x with v = [1; essential part stored below R(j, j)], acting on entries j..rows-1.
  const double tau = tau_[j];
  if (tau == 0.0) return;
  const double* v = qr_.col(j).data();
  const Index p = single_[static_cast<std::size_t>(j)];
  if (p >= 0) {  // one nonzero: the same arithmetic as below without the products with zeros
    const double s = tau * (x[j] + v[p] * x[p]);
    x[j] -= s;
    x[p] -= s * v[p];
    return;
  }
  const Index m = rows_ - j - 1;
  if (m > kShortReflector) {
    const Eigen::Map<const Eigen::VectorXd> ve(v + j + 1, m);
    Eigen::Map<Eigen::VectorXd> tail(x + j + 1, m);
    const double s = tau * (x[j] + ve.dot(tail));
    x[j] -= s;
    tail -= s * ve;
    return;
  }
  const double s = tau * (x[j] + linalg::short_dot(v + j + 1, x + j + 1, m));
  x[j] -= s;
  linalg::short_axpy(s, v + j + 1, x + j + 1, m);
}

double WorkingSetQr::make_reflector(Index k) {
  double* x = qr_.col(k).data();
  const Index m = rows_ - k - 1;
  const double x0 = x[k];
  const double tail = linalg::column_norm(x + k + 1, m);
  if (tail == 0.0) {
    tau_[k] = 0.0;
    return x0;
  }
  // |x| from the two norms, scaled by the larger: no overflow or underflow of the squares at extreme
  // scales (entries beyond 1e154 or below 1e-154).
  const double big = std::max(std::abs(x0), tail), small = std::min(std::abs(x0), tail) / big;
  double beta = big * std::sqrt(1.0 + small * small);
  if (x0 >= 0.0) beta = -beta;
  const double inv = 1.0 / (x0 - beta);
  double* v = x + k + 1;
  Index i = 0;
  for (; i + 2 <= m; i += 2) linalg::PairMap(v + i) *= inv;
  if (i < m) v[i] *= inv;
  // The row of the only nonzero entry, if one (a dense column is told from its first two entries).
  Index single = -1;
  for (Index j = k + 1; j < rows_; ++j) {
    if (x[j] == 0.0) continue;
    if (single >= 0) {
      single = -1;
      break;
    }
    single = j;
  }
  single_[static_cast<std::size_t>(k)] = single;
  tau_[k] = (beta - x0) / beta;
  x[k] = beta;
  return beta;
}

bool WorkingSetQr::append(const Eigen::Ref<const Eigen::VectorXd>& c, double tol) {
  if (k_ >= rows_) return false;
  double* x = qr_.col(k_).data();
  qr_.col(k_).head(rows_) = c.head(rows_);
  for (Index j = 0; j < k_; ++j) reflect(j, x);
  if (linalg::column_norm(x + k_, rows_ - k_) <= tol) return false;
  make_reflector(k_);
  ++k_;
  return true;
}

Eigen::Block<Eigen::MatrixXd> WorkingSetQr::matrix(Index rows, Index cols) {
  if (rows > qr_.rows() || cols > qr_.cols() || rows < 0 || cols < 0) {
    throw ShapeError("WorkingSetQr::matrix: " + std::to_string(rows) + " x " + std::to_string(cols) +
                     " exceeds the reserved capacity " + std::to_string(qr_.rows()) + " x " +
                     std::to_string(qr_.cols()));
  }
  rows_ = rows;
  cols_ = cols;
  k_ = 0;
  return qr_.topLeftCorner(rows, cols);
}

Index WorkingSetQr::factorize_pivoted(double tol) {
  const Index kmax = std::min(rows_, cols_);
  auto a = qr_.topLeftCorner(rows_, cols_);
  pivots_.start(a);
  Index k = 0;
  for (; k < kmax && pivots_.pivot(a, k, tol); ++k) {
    make_reflector(k);
    for (Index j = k + 1; j < cols_; ++j) reflect(k, qr_.col(j).data());
    pivots_.downdate(a, k);
  }
  k_ = k;
  return k;
}

void WorkingSetQr::complement_basis(Eigen::Ref<Eigen::MatrixXd> out) const {
  out.setZero();
  for (Index j = 0; j < rows_ - k_; ++j) out(k_ + j, j) = 1.0;
  apply_q_columns(out, 0, k_);
}

void WorkingSetQr::compact_wy(Eigen::Ref<Eigen::MatrixXd> V, Eigen::Ref<Eigen::MatrixXd> T) const {
  const Index m = rows_, k = k_;
  for (Index j = 0; j < k; ++j) {
    V.col(j).head(j).setZero();
    V(j, j) = 1.0;
    V.col(j).tail(m - j - 1) = qr_.col(j).segment(j + 1, m - j - 1);
  }
  T.setZero();
  for (Index i = 0; i < k; ++i) {
    const double tau = tau_[i];
    T(i, i) = tau;
    if (i == 0 || tau == 0.0) continue;
    // T(0:i, i) = -tau T(0:i, 0:i) V(:, 0:i)^T v_i, v_i zero above row i; the triangular product in place
    // from the top row down (row p only reads the entries p.. not yet overwritten).
    auto t = T.col(i).head(i);
    t.noalias() = V.block(i, 0, m - i, i).transpose() * V.col(i).tail(m - i);
    for (Index p = 0; p < i; ++p) t[p] = -tau * T.row(p).segment(p, i - p).dot(t.segment(p, i - p));
  }
}

void WorkingSetQr::apply_qt(Eigen::Ref<Eigen::VectorXd> v, Index from, Index to) const {
  for (Index j = from; j < to; ++j) reflect(j, v.data());
}

void WorkingSetQr::apply_q(Eigen::Ref<Eigen::VectorXd> v, Index from, Index to) const {
  for (Index j = to - 1; j >= from; --j) reflect(j, v.data());
}

void WorkingSetQr::apply_qt_columns(Eigen::Ref<Eigen::MatrixXd> m, Index from, Index to) const {
  for (Index c = 0; c < m.cols(); ++c) {
    for (Index j = from; j < to; ++j) reflect(j, m.col(c).data());
  }
}

void WorkingSetQr::apply_q_columns(Eigen::Ref<Eigen::MatrixXd> m, Index from, Index to) const {
  for (Index c = 0; c < m.cols(); ++c) {
    for (Index j = to - 1; j >= from; --j) reflect(j, m.col(c).data());
  }
}

void WorkingSetQr::solve_rt(Eigen::Ref<Eigen::VectorXd> z, Index k) const {
  // R^T is lower triangular: forward substitution, R(i, j) = qr_(i, j) for i <= j.
  for (Index j = 0; j < k; ++j) {
    double s = z[j];
    for (Index i = 0; i < j; ++i) s -= qr_(i, j) * z[i];
    z[j] = s / qr_(j, j);
  }
}

void WorkingSetQr::solve_r(Eigen::Ref<Eigen::VectorXd> z) const {
  for (Index i = k_ - 1; i >= 0; --i) {
    double s = z[i];
    for (Index j = i + 1; j < k_; ++j) s -= qr_(i, j) * z[j];
    z[i] = s / qr_(i, i);
  }
}

}  // namespace aeroqp::hqp
