#pragma once
// Automatic redundancy reduction of seed 002 (Algorithm 1, locking cost eq 22).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace aeroqp::hqp {

using Eigen::Index;

/// seed 002 eq 22: +inf for a vehicle DOF (never locked), otherwise -|q - mid| / half_range with
/// mid = (q_lower + q_upper) / 2 and half_range = (q_upper - q_lower) / 2: the closer a joint is to one of
/// its limits, the lower its cost and the sooner it is locked.
double locking_cost(bool vehicle, double q, double q_lower, double q_upper);

/// seed 002 Algorithm 1 on the main-task Jacobian J (m x n): for every row k, the DOF j with
/// J[k, j] > epsilon are collected with their cost; when there are more than one, they are sorted by
/// ascending cost and all but the last are locked. A DOF of infinite cost (vehicle) is never locked, as
/// eq 22 intends. `locked` (n entries) is set to 1 for locked DOF and 0 otherwise; `scratch` must hold
/// n entries. Allocates nothing. Returns the number of locked DOF.
Index select_locks(const Eigen::Ref<const Eigen::MatrixXd>& J, double epsilon,
                   const Eigen::Ref<const Eigen::VectorXd>& cost, std::vector<std::int8_t>& locked,
                   std::vector<Index>& scratch);

}  // namespace aeroqp::hqp
