#include <cmath>
#include <limits>

#include "aeroqp/errors.hpp"
#include "aeroqp/hqp/working_set_qr.hpp"

namespace aeroqp::hqp {

using Eigen::Index;

void WorkingSetQr::reserve(Index max_rows) {
  qr_.setZero(std::max<Index>(max_rows, 1), std::max<Index>(max_rows, 1));
  tau_.setZero(std::max<Index>(max_rows, 1));
  rows_ = k_ = 0;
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
  double s = x[j];
  for (Index i = j + 1; i < rows_; ++i) s += v[i] * x[i];
  s *= tau;
  x[j] -= s;
  for (Index i = j + 1; i < rows_; ++i) x[i] -= s * v[i];
}

bool WorkingSetQr::append(const Eigen::Ref<const Eigen::VectorXd>& c, double tol) {
  if (k_ >= rows_) return false;
  double* x = qr_.col(k_).data();
  for (Index i = 0; i < rows_; ++i) x[i] = c[i];
  for (Index j = 0; j < k_; ++j) reflect(j, x);
  // Householder reflector of x[k..rows-1] onto e_k.
  const Index k = k_;
  double tail = 0.0;
  for (Index i = k + 1; i < rows_; ++i) tail += x[i] * x[i];
  const double x0 = x[k];
  if (tail <= std::numeric_limits<double>::min()) {
    if (std::abs(x0) <= tol) return false;
    tau_[k] = 0.0;
    for (Index i = k + 1; i < rows_; ++i) x[i] = 0.0;
    ++k_;
    return true;
  }
  double beta = std::sqrt(x0 * x0 + tail);
  if (beta <= tol) return false;
  if (x0 >= 0.0) beta = -beta;
  const double inv = 1.0 / (x0 - beta);
  for (Index i = k + 1; i < rows_; ++i) x[i] *= inv;
  tau_[k] = (beta - x0) / beta;
  x[k] = beta;
  ++k_;
  return true;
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

void WorkingSetQr::solve_rt(Eigen::Ref<Eigen::VectorXd> z) const {
  // R^T is lower triangular: forward substitution, R(i, j) = qr_(i, j) for i <= j.
  for (Index j = 0; j < k_; ++j) {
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
