#pragma once
// Typed errors of the kernel. The bindings translate each one to the Python class of the same name in
// aeroqp.errors (ShapeError -> aeroqp.errors.ShapeError, a ValueError, and so on). Messages name the
// offending argument and, for shapes, the expected dimensions.
#include <stdexcept>
#include <string>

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

/// Throws NonFiniteError("<what> holds NaN or Inf") unless all n values are finite.
void require_finite(const char* what, const double* data, long n);

/// True when all n values are finite (branch-free: the hot-path check of the control step).
bool all_finite(const double* data, long n);

}  // namespace aeroqp
