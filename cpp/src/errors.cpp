#include "aeroqp/errors.hpp"

#include <cmath>

namespace aeroqp {

void require_shape(const char* what, long rows, long cols, long expected_rows, long expected_cols) {
  const bool ok = (expected_rows < 0 || rows == expected_rows) && (expected_cols < 0 || cols == expected_cols);
  if (ok) return;
  auto dim = [](long d) { return d < 0 ? std::string("any") : std::to_string(d); };
  throw ShapeError(std::string(what) + ": expected " + dim(expected_rows) + " x " + dim(expected_cols) +
                   ", got " + std::to_string(rows) + " x " + std::to_string(cols));
}

void require_finite(const char* what, const double* data, long n) {
  for (long i = 0; i < n; ++i) {
    if (!std::isfinite(data[i])) throw NonFiniteError(std::string(what) + " holds NaN or Inf");
  }
}

}  // namespace aeroqp
