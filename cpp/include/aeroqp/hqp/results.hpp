#pragma once
// What a hierarchical solve returns. Sized with the problem; filling it allocates nothing.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "aeroqp/hqp/settings.hpp"

namespace aeroqp::hqp {

/// Satisfied: the level's residual norm is <= Settings::satisfied_tol x its scale (Results::level_scale:
/// |A|_F |x| + |b| over its rows, the violated bounds standing for b; relative, so independent of the
/// level's units; 0 for a level of zero rows or at x = 0 with b = 0). BestEffort: its equality rows are
/// minimised in least squares but not met (conflict with higher levels or within the level). Infeasible:
/// some of its inequality rows stay violated (the violation is minimised). Neither is an error.
enum class LevelStatus : std::uint8_t { Satisfied, BestEffort, Infeasible };
const char* to_string(LevelStatus status);

/// Solved; MaxIterations: an active-set or proxqp iteration cap was hit (x is the last feasible iterate);
/// NumericalFailure: a backend reported a numerical problem (x is finite but not certified), or the
/// arithmetic overflowed on extreme inputs (x is then 0, or the point of the bounds closest to 0).
enum class SolveStatus : std::uint8_t { Solved, MaxIterations, NumericalFailure };
const char* to_string(SolveStatus status);

struct Results {
  Eigen::VectorXd x;               ///< the solution, n
  Eigen::VectorXd level_residual;  ///< per level: sqrt(sum_i w_i (a_i x - b_i)^2 + sum_j dist(c_j x, [l_j, u_j])^2)
  Eigen::VectorXd level_scale;     ///< per level: |A|_F |x| + |b| (rows scaled as in level_residual)
  std::vector<LevelStatus> level_status;
  Eigen::VectorXd level_damping;     ///< damping factor used on each level's step
  Eigen::VectorXi level_iterations;  ///< active-set iterations / proxqp iterations / recomputations
  /// Per inequality row, in level and task order: -1 at (or below) its lower bound, +1 at (or above) its
  /// upper bound, 0 strictly inside. In Activation mode: the activation state of eq 18.
  std::vector<std::int8_t> active;
  std::vector<std::int8_t> bound_active;  ///< per variable, same convention, for the variable bounds
  std::vector<Index> locked;              ///< variables locked by seed 002 Algorithm 1 this cycle
  double manipulability = 0.0;            ///< seed 002 eq 21 of the main task (redundancy reduction on)
  int iterations = 0;                     ///< sum of level_iterations
  /// Wall-clock time of the Solver::solve call that filled these results, microseconds (steady_clock, from
  /// entry to return: setup if it ran, assembly, the backend and the result fill).
  double solve_time_us = 0.0;
  SolveStatus status = SolveStatus::Solved;
  Backend backend = Backend::ActiveSet;   ///< the backend that ran
};

}  // namespace aeroqp::hqp
