#include "aeroqp/hqp/redundancy.hpp"

#include <cmath>
#include <limits>

#include "aeroqp/errors.hpp"

namespace aeroqp::hqp {

double locking_cost(bool vehicle, double q, double q_lower, double q_upper) {
  // seed 002 eq 22
  if (vehicle) return std::numeric_limits<double>::infinity();
  const double mid = 0.5 * (q_lower + q_upper);
  const double half_range = 0.5 * (q_upper - q_lower);
  return -std::abs(q - mid) / half_range;
}

Index select_locks(const Eigen::Ref<const Eigen::MatrixXd>& J, double epsilon,
                   const Eigen::Ref<const Eigen::VectorXd>& cost, std::vector<std::int8_t>& locked,
                   std::vector<Index>& scratch) {
  const Index m = J.rows(), n = J.cols();
  require_shape("cost", cost.size(), 1, n, 1);
  if (static_cast<Index>(locked.size()) != n || static_cast<Index>(scratch.size()) < n) {
    throw ShapeError("select_locks: locked and scratch need " + std::to_string(n) + " entries");
  }
  for (auto& l : locked) l = 0;
  Index count = 0;
  // seed 002 Algorithm 1
  for (Index k = 0; k < m; ++k) {
    Index size = 0;  // A = {(c, j) : J[k, j] > epsilon}, kept sorted by ascending cost (insertion)
    for (Index j = 0; j < n; ++j) {
      if (!(J(k, j) > epsilon)) continue;
      Index pos = size++;
      while (pos > 0 && cost[scratch[static_cast<std::size_t>(pos - 1)]] > cost[j]) {
        scratch[static_cast<std::size_t>(pos)] = scratch[static_cast<std::size_t>(pos - 1)];
        --pos;
      }
      scratch[static_cast<std::size_t>(pos)] = j;
    }
    if (size <= 1) continue;
    for (Index i = 0; i + 1 < size; ++i) {  // InjectTask(A_j, H) for j = 1 .. |A| - 1
      const Index j = scratch[static_cast<std::size_t>(i)];
      if (std::isinf(cost[j]) || locked[static_cast<std::size_t>(j)]) continue;
      locked[static_cast<std::size_t>(j)] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace aeroqp::hqp
