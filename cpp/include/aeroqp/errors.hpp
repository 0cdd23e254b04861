#pragma once
// Typed errors of the kernel. The bindings translate each one to the Python class of the same name in
// aeroqp.errors (ShapeError -> aeroqp.errors.ShapeError, a ValueError, and so on). Messages name the
// offending argument and, for shapes, the expected dimensions.
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace aeroqp {

struct ShapeError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
struct NonFiniteError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
struct BoundsError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
struct EmptyLevelError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
struct UnknownNameError : std::out_of_range {
  using std::out_of_range::out_of_range;
};
struct ModelError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Throws ShapeError("<what>: expected <rows> x <cols>, got <r> x <c>") unless the sizes match.
/// A negative expected size means "any".
void require_shape(const char* what, long rows, long cols, long expected_rows, long expected_cols);

/// True when all values of m are finite; any Eigen expression (strided Refs and blocks too), without a copy.
/// x - x is 0 for a finite x and NaN for +-inf or NaN, so the sum is 0 exactly when every entry is finite:
/// one reduction without a branch per entry, vectorized by Eigen on contiguous data (a plain loop's sum is
/// not, without -ffast-math); about 3x faster than a std::isfinite loop or Eigen's allFinite on a 6 x 12
/// Jacobian: the hot-path check of the control step. Allocates nothing.
template <typename Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  const auto& a = m.derived().array();  // ArrayWrapper temporary (lifetime extended) or the array itself
  return (a - a).sum() == 0.0;
}

/// The same on n contiguous values.
bool all_finite(const double* data, long n);

/// Throws NonFiniteError("<what> holds NaN or Inf"): the one place of that message.
[[noreturn]] void throw_non_finite(const std::string& what);

/// Throws NonFiniteError("<what> holds NaN or Inf") unless all values of m are finite. On a hot path, test
/// all_finite first and build the name only on failure (`if (!all_finite(m)) throw_non_finite(...)`).
template <typename Derived>
void require_finite(const std::string& what, const Eigen::DenseBase<Derived>& m) {
  if (!all_finite(m)) throw_non_finite(what);
}

/// The same on n contiguous values.
void require_finite(const char* what, const double* data, long n);

}  // namespace aeroqp
