#include "aeroqp/linalg/givens_qr.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "aeroqp/errors.hpp"
#include "aeroqp/linalg/householder_qr.hpp"

namespace aeroqp::linalg {

namespace {
/// (c, s, r) with [c s; -s c] [a; b] = [r; 0] (r >= 0 up to the sign of a when b = 0).
void givens(double a, double b, double& c, double& s, double& r) {
  if (b == 0.0) {
    c = 1.0;
    s = 0.0;
    r = a;
    return;
  }
  const double ss = a * a + b * b;  // hypot's cost only where a square could overflow or underflow
  r = ss >= 1e-280 && ss <= 1e280 ? std::sqrt(ss) : std::hypot(a, b);
  c = a / r;
  s = b / r;
}
}  // namespace

void GivensQr::reserve(Index max_rows, Index max_cols) {
  const Index m = std::max<Index>(max_rows, 1), n = std::max<Index>(std::min(max_rows, max_cols), 1);
  Q_.setZero(m, m);
  R_.setZero(n, n);
  w_.setZero(m);
  ids_.assign(static_cast<std::size_t>(n), -1);
  rows_ = k_ = 0;
}

void GivensQr::reset(Index rows) {
  if (rows > Q_.rows() || rows < 0) {
    throw ShapeError("GivensQr::reset: " + std::to_string(rows) + " rows exceed the reserved " +
                     std::to_string(Q_.rows()));
  }
  rows_ = rows;
  k_ = 0;
  Q_.topLeftCorner(rows, rows).setIdentity();
}

void GivensQr::rotate_q(Index i, double c, double s) {
  double* a = Q_.col(i).data();
  double* b = Q_.col(i + 1).data();
  for (Index r = 0; r < rows_; ++r) {
    const double x = a[r], y = b[r];
    a[r] = c * x + s * y;
    b[r] = c * y - s * x;
  }
}

bool GivensQr::append(const double* c, Index id, double tol) {
  if (k_ >= rows_ || k_ >= R_.cols()) return false;
  double* w = w_.data();
  for (Index i = 0; i < rows_; ++i) w[i] = short_dot(Q_.col(i).data(), c, rows_);  // w = Q^T c
  // Rotations of rows (i - 1, i), bottom up, zero w below row k_ (the held columns are zero there).
  for (Index i = rows_ - 1; i > k_; --i) {
    double cs = 1.0, sn = 0.0, r = 0.0;
    givens(w[i - 1], w[i], cs, sn, r);
    if (sn == 0.0) continue;
    w[i - 1] = r;
    w[i] = 0.0;
    rotate_q(i - 1, cs, sn);
  }
  if (!(std::abs(w[k_]) > tol)) return false;
  for (Index i = 0; i <= k_; ++i) R_(i, k_) = w[i];
  ids_[static_cast<std::size_t>(k_)] = id;
  ++k_;
  return true;
}

void GivensQr::remove(Index pos) {
  // The columns after pos move left, leaving R upper Hessenberg from column pos: one rotation per column
  // restores it, on rows (j, j + 1) of R and of Q^T.
  for (Index j = pos; j + 1 < k_; ++j) {
    for (Index i = 0; i <= j + 1; ++i) R_(i, j) = R_(i, j + 1);
    ids_[static_cast<std::size_t>(j)] = ids_[static_cast<std::size_t>(j + 1)];
  }
  --k_;
  for (Index j = pos; j < k_; ++j) {
    double cs = 1.0, sn = 0.0, r = 0.0;
    givens(R_(j, j), R_(j + 1, j), cs, sn, r);
    if (sn == 0.0) continue;
    R_(j, j) = r;
    R_(j + 1, j) = 0.0;
    for (Index q = j + 1; q < k_; ++q) {
      const double x = R_(j, q), y = R_(j + 1, q);
      R_(j, q) = cs * x + sn * y;
      R_(j + 1, q) = cs * y - sn * x;
    }
    rotate_q(j, cs, sn);
  }
}

void GivensQr::solve(const double* g, double* x) const {
  for (Index i = 0; i < k_; ++i) x[i] = short_dot(Q_.col(i).data(), g, rows_);
  for (Index i = k_ - 1; i >= 0; --i) {
    double s = x[i];
    for (Index j = i + 1; j < k_; ++j) s -= R_(i, j) * x[j];
    x[i] = s / R_(i, i);
  }
}

}  // namespace aeroqp::linalg
