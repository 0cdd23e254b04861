#include "aeroqp/linalg/dls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "aeroqp/errors.hpp"

namespace aeroqp::linalg {

double damping_factor(const DampingSettings& s, double sigma_min) {
  switch (s.mode) {
    case DampingMode::None:
      return 0.0;
    case DampingMode::Constant:
      return s.lambda;
    case DampingMode::Variable: {
      // Singular-region damping: lambda^2 = (1 - (sigma_min / eps)^2) lambda_max^2 below eps (Nakamura).
      if (sigma_min >= s.sigma_threshold) return 0.0;
      const double ratio = sigma_min / s.sigma_threshold;
      return s.lambda_max * std::sqrt(std::max(0.0, 1.0 - ratio * ratio));
    }
  }
  return 0.0;
}

void validate(const DampingSettings& s, const char* what) {
  auto bad = [&](const char* field) {
    throw BoundsError(std::string(what) + "." + field + " must be finite and >= 0");
  };
  if (!std::isfinite(s.lambda) || s.lambda < 0.0) bad("lambda");
  if (!std::isfinite(s.lambda_max) || s.lambda_max < 0.0) bad("lambda_max");
  if (!std::isfinite(s.sigma_threshold) || s.sigma_threshold < 0.0) bad("sigma_threshold");
  if (s.mode == DampingMode::Variable && !(s.sigma_threshold > 0.0)) {
    throw BoundsError(std::string(what) + ".sigma_threshold must be > 0 for variable damping");
  }
}

void DampedPseudoInverse::resize(Index rows, Index cols) {
  if (rows < 1 || cols < 1) {
    throw ShapeError("DampedPseudoInverse: size " + std::to_string(rows) + " x " + std::to_string(cols) +
                     " (need rows >= 1, cols >= 1)");
  }
  rows_ = rows;
  cols_ = cols;
  svd_ = Eigen::JacobiSVD<Eigen::MatrixXd>(rows, cols, Eigen::ComputeThinU | Eigen::ComputeThinV);
  js_.setZero(rows, cols);
  factors_.setZero(std::min(rows, cols));
  ut_.setZero(std::min(rows, cols), rows);
  tmp_.setZero(std::max(rows, cols));
  if (scale_.size() != 0) scale_.setOnes(cols);
  rank_ = 0;
  lambda_ = sigma_min_ = threshold_ = 0.0;
}

void DampedPseudoInverse::set_metric(const Eigen::Ref<const Eigen::VectorXd>& w) {
  if (w.size() == 0) {
    scale_.resize(0);
    return;
  }
  require_shape("metric", w.size(), 1, cols_, 1);
  require_finite("metric", w.data(), w.size());
  if ((w.array() <= 0.0).any()) throw BoundsError("metric: every weight must be > 0");
  scale_ = w.cwiseSqrt().cwiseInverse();
}

double DampedPseudoInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& J, const DampingSettings& damping,
                                    double threshold) {
  require_shape("J", J.rows(), J.cols(), rows_, cols_);
  if (scale_.size() != 0) {
    js_.noalias() = J * scale_.asDiagonal();
  } else {
    js_ = J;
  }
  svd_.compute(js_);
  const auto& s = svd_.singularValues();
  const Index p = s.size();
  const double smax = p > 0 ? s[0] : 0.0;
  threshold_ = threshold >= 0.0
                   ? threshold
                   : static_cast<double>(std::max(rows_, cols_)) * std::numeric_limits<double>::epsilon() * smax;
  rank_ = 0;
  while (rank_ < p && s[rank_] > threshold_) ++rank_;
  sigma_min_ = rank_ > 0 ? s[rank_ - 1] : 0.0;
  lambda_ = damping_factor(damping, sigma_min_);
  const double l2 = lambda_ * lambda_;
  // s / (s^2 + lambda^2) written as 1 / (s + lambda^2 / s): s^2 underflows to 0 for s < 1e-154 and the
  // undamped quotient would then be s / 0 = Inf (NaN in the step).
  for (Index i = 0; i < p; ++i) factors_[i] = i < rank_ ? 1.0 / (s[i] + l2 / s[i]) : 0.0;
  return lambda_;
}

void DampedPseudoInverse::solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) const {
  require_shape("b", b.size(), 1, rows_, 1);
  require_shape("x", x.size(), 1, cols_, 1);
  auto t = tmp_.head(rank_);
  t.noalias() = svd_.matrixU().leftCols(rank_).transpose() * b;
  t.array() *= factors_.head(rank_).array();
  x.noalias() = svd_.matrixV().leftCols(rank_) * t;
  if (scale_.size() != 0) x.array() *= scale_.array();
}

void DampedPseudoInverse::damped_inverse(Eigen::Ref<Eigen::MatrixXd> out) const {
  require_shape("out", out.rows(), out.cols(), cols_, rows_);
  auto left = ut_.topRows(rank_);
  left.noalias() = factors_.head(rank_).asDiagonal() * svd_.matrixU().leftCols(rank_).transpose();
  out.noalias() = svd_.matrixV().leftCols(rank_) * left;
  if (scale_.size() != 0) out = scale_.asDiagonal() * out;
}

void DampedPseudoInverse::pseudo_inverse(Eigen::Ref<Eigen::MatrixXd> out) const {
  require_shape("out", out.rows(), out.cols(), cols_, rows_);
  auto left = ut_.topRows(rank_);
  left.noalias() = svd_.singularValues().head(rank_).cwiseInverse().asDiagonal() *
                   svd_.matrixU().leftCols(rank_).transpose();
  out.noalias() = svd_.matrixV().leftCols(rank_) * left;
  if (scale_.size() != 0) out = scale_.asDiagonal() * out;
}

void DampedPseudoInverse::null_space_projector(Eigen::Ref<Eigen::MatrixXd> out) const {
  require_shape("out", out.rows(), out.cols(), cols_, cols_);
  const auto V = svd_.matrixV().leftCols(rank_);
  out.noalias() = -V * V.transpose();
  if (scale_.size() != 0) out = scale_.asDiagonal() * out * scale_.cwiseInverse().asDiagonal();
  out.diagonal().array() += 1.0;
}

}  // namespace aeroqp::linalg
