#include "aeroqp/linalg/householder_qr.hpp"

#include <Eigen/Householder>
#include <algorithm>
#include <cmath>
#include <limits>

#include "aeroqp/errors.hpp"

namespace aeroqp::linalg {

double column_norm(const double* x, Index m) {
  return norm_from_squares(short_dot(x, x, m), m, [x](Index i) { return x[i]; },
                           [x, m] { return Eigen::Map<const Eigen::VectorXd>(x, m).blueNorm(); });
}

void ColumnPivoting::reserve(Index max_cols) {
  norms_.setZero(std::max<Index>(max_cols, 1));
  ref_.setZero(norms_.size());
  perm_.assign(static_cast<std::size_t>(norms_.size()), 0);
}

void HouseholderQr::reserve(Index max_rows, Index max_cols, Index max_rhs_cols) {
  qr_.setZero(std::max<Index>(max_rows, 1), std::max<Index>(max_cols, 1));
  tau_.setZero(std::max<Index>(std::min(max_rows, max_cols), 1));
  work_.setZero(std::max({qr_.rows(), qr_.cols(), max_rhs_cols}));
  pivots_.reserve(qr_.cols());
  rows_ = cols_ = rank_ = reflectors_ = 0;
}

Eigen::Block<Eigen::MatrixXd> HouseholderQr::matrix(Index rows, Index cols) {
  if (rows > qr_.rows() || cols > qr_.cols() || rows < 0 || cols < 0) {
    throw ShapeError("HouseholderQr::matrix: " + std::to_string(rows) + " x " + std::to_string(cols) +
                     " exceeds the reserved capacity " + std::to_string(qr_.rows()) + " x " +
                     std::to_string(qr_.cols()));
  }
  rows_ = rows;
  cols_ = cols;
  return qr_.topLeftCorner(rows, cols);
}

Index HouseholderQr::factorize(bool pivoting, double tol) {
  const Index m = rows_, n = cols_;
  const Index kmax = std::min(m, n);
  auto a = qr_.topLeftCorner(m, n);
  pivots_.start(a, pivoting);
  Index k = 0;
  rank_ = 0;
  for (; k < kmax; ++k) {
    if (pivoting && !pivots_.pivot(a, k, tol)) break;
    double beta = 0.0;
    qr_.col(k).segment(k, m - k).makeHouseholderInPlace(tau_[k], beta);
    qr_(k, k) = beta;
    if (k + 1 < n) {
      qr_.block(k, k + 1, m - k, n - k - 1)
          .applyHouseholderOnTheLeft(qr_.col(k).segment(k + 1, m - k - 1), tau_[k], work_.data());
    }
    if (pivoting) {
      pivots_.downdate(a, k);
      ++rank_;
    } else if (std::abs(beta) > tol) {
      ++rank_;
    }
  }
  reflectors_ = k;
  return rank_;
}

void HouseholderQr::apply_q(Eigen::Ref<Eigen::VectorXd> v) const {
  const Index m = rows_;
  for (Index k = reflectors_ - 1; k >= 0; --k) {
    v.segment(k, m - k).applyHouseholderOnTheLeft(qr_.col(k).segment(k + 1, m - k - 1), tau_[k],
                                                  work_.data());
  }
}

void HouseholderQr::apply_qt(Eigen::Ref<Eigen::VectorXd> v) const {
  const Index m = rows_;
  for (Index k = 0; k < reflectors_; ++k) {
    v.segment(k, m - k).applyHouseholderOnTheLeft(qr_.col(k).segment(k + 1, m - k - 1), tau_[k],
                                                  work_.data());
  }
}

void HouseholderQr::apply_qt_columns(Eigen::Ref<Eigen::MatrixXd> mat) const {
  const Index m = rows_;
  if (mat.cols() > work_.size()) {
    throw ShapeError("HouseholderQr::apply_qt_columns: " + std::to_string(mat.cols()) +
                     " right-hand-side columns exceed the reserved " + std::to_string(work_.size()));
  }
  for (Index k = 0; k < reflectors_; ++k) {
    mat.middleRows(k, m - k).applyHouseholderOnTheLeft(qr_.col(k).segment(k + 1, m - k - 1), tau_[k],
                                                       work_.data());
  }
}

void HouseholderQr::complement_basis(Eigen::Ref<Eigen::MatrixXd> out) const {
  const Index m = rows_, k0 = reflectors_;
  out.setZero();
  for (Index j = 0; j < m - k0; ++j) out(k0 + j, j) = 1.0;
  for (Index k = k0 - 1; k >= 0; --k) {
    out.middleRows(k, m - k).applyHouseholderOnTheLeft(qr_.col(k).segment(k + 1, m - k - 1), tau_[k],
                                                       work_.data());
  }
}

}  // namespace aeroqp::linalg
