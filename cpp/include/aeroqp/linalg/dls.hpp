#pragma once
// Damped least-squares pseudo-inverse of a Jacobian (seed 002 section IV-E: weighted DLS near singular
// configurations), built on a preallocated SVD: plain or weighted with a diagonal metric on the variables,
// constant or variable damping, exact / truncated-SVD pseudo-inverses and null-space projectors.
// After construction for a rows x cols size, compute() and every query allocate nothing.
#include <Eigen/Core>
#include <Eigen/SVD>

namespace aeroqp::linalg {

using Eigen::Index;

enum class DampingMode { None, Constant, Variable };

/// How much to damp the least-squares step min ||J x - b||^2 + lambda^2 ||x||_W^2.
/// Seed 002 uses weighted DLS but gives no formula or numbers; Variable is the classical singular-region
/// rule (Nakamura & Hanafusa): no damping while the smallest singular value is above sigma_threshold,
/// then lambda^2 = (1 - (sigma_min / sigma_threshold)^2) lambda_max^2. The defaults are plausible values
/// for velocity-level control of a UVMS or aerial manipulator in SI units, chosen here.
struct DampingSettings {
  DampingMode mode = DampingMode::None;
  double lambda = 0.0;            ///< Constant mode: the damping factor (units of the singular values)
  double lambda_max = 0.05;       ///< Variable mode: the damping at a singularity
  double sigma_threshold = 0.05;  ///< Variable mode: damping engages below this smallest singular value
};

/// The damping factor lambda (>= 0) that `settings` prescribes for a smallest singular value sigma_min.
double damping_factor(const DampingSettings& settings, double sigma_min);

/// Throws BoundsError naming `what` unless the damping settings are finite and non-negative and, in
/// Variable mode, sigma_threshold > 0.
void validate(const DampingSettings& settings, const char* what);

/// SVD-based damped pseudo-inverse of a rows x cols matrix J.
///
/// With a metric W = diag(w) (w > 0) on the variables, everything is computed for J S with S = W^{-1/2}:
/// the step is x = S (J S)^+_lambda b, i.e. the minimiser of ||J x - b||^2 + lambda^2 x^T W x, and the
/// undamped pseudo-inverse is the weighted one, W^{-1} J^T (J W^{-1} J^T)^+.
/// Singular values <= threshold count as zero (exact projectors use a threshold at rounding level,
/// truncated-SVD ones a larger one); sigma_min is the smallest singular value above the threshold.
class DampedPseudoInverse {
 public:
  DampedPseudoInverse() = default;
  DampedPseudoInverse(Index rows, Index cols) { resize(rows, cols); }
  void resize(Index rows, Index cols);
  Index rows() const { return rows_; }
  Index cols() const { return cols_; }

  /// Diagonal metric on the variables (cols entries > 0); an empty vector restores the identity.
  void set_metric(const Eigen::Ref<const Eigen::VectorXd>& w);

  /// Decomposes J (rows x cols). threshold < 0 selects the rounding-level default
  /// max(rows, cols) * eps * sigma_max. Returns the damping factor that `damping` prescribes.
  double compute(const Eigen::Ref<const Eigen::MatrixXd>& J, const DampingSettings& damping = {},
                 double threshold = -1.0);

  /// x (cols) <- S (J S)^+_lambda b: the damped step for the right-hand side b (rows).
  void solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) const;
  /// out (cols x rows) <- the damped pseudo-inverse S (J S)^+_lambda.
  void damped_inverse(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// out (cols x rows) <- the undamped (truncated) pseudo-inverse S (J S)^+.
  void pseudo_inverse(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// out (cols x cols) <- N = I - J^# J with the undamped weighted pseudo-inverse: J N = 0, N N = N.
  /// With the identity metric N is the orthogonal projector onto the null space of J.
  void null_space_projector(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// out (cols x rank) <- V_r, right singular vectors of J S above the threshold (orthonormal): the
  /// undamped J^# J equals S V_r V_r^T S^{-1}.
  auto row_space_basis() const { return svd_.matrixV().leftCols(rank_); }

  Index rank() const { return rank_; }
  double damping() const { return lambda_; }
  double sigma_min() const { return sigma_min_; }
  double threshold() const { return threshold_; }
  /// The min(rows, cols) singular values of J S, in decreasing order.
  const Eigen::VectorXd& singular_values() const { return svd_.singularValues(); }

 private:
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::MatrixXd js_;
  Eigen::VectorXd scale_;  // S = diag(scale_), empty = identity
  Eigen::VectorXd factors_;
  mutable Eigen::MatrixXd ut_;  // min(rows, cols) x rows: scaled U^T of the products
  mutable Eigen::VectorXd tmp_;
  Index rows_ = 0, cols_ = 0, rank_ = 0;
  double lambda_ = 0.0, sigma_min_ = 0.0, threshold_ = 0.0;
};

}  // namespace aeroqp::linalg
