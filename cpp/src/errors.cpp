#include "aeroqp/errors.hpp"

#include <string>

namespace aeroqp {

void require_shape(const char* what, long rows, long cols, long expected_rows, long expected_cols) {
  const bool ok = (expected_rows < 0 || rows == expected_rows) && (expected_cols < 0 || cols == expected_cols);
  if (ok) return;
  auto dim = [](long d) { return d < 0 ? std::string("any") : std::to_string(d); };
  throw ShapeError(std::string(what) + ": expected " + dim(expected_rows) + " x " + dim(expected_cols) +
                   ", got " + std::to_string(rows) + " x " + std::to_string(cols));
}

void throw_non_finite(const std::string& what) { throw NonFiniteError(what + " holds NaN or Inf"); }

void require_finite(const char* what, const double* data, long n) {
  if (!all_finite(data, n)) throw_non_finite(what);
}

bool all_finite(const double* data, long n) { return all_finite(Eigen::Map<const Eigen::ArrayXd>(data, n)); }

}  // namespace aeroqp
