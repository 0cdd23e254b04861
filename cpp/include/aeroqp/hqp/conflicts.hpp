#pragma once
// Infeasibility attribution: for every level a solve left unsatisfied, which of its task rows are violated
// and which higher-priority rows (or variable bounds) hold the solution away from them.
//
// At the lexicographic optimum x of level k, the gradient of the level's objective
//   g = sum_{i violated} w_i r_i a_i      (r_i: signed violation of row i, w_i its weight)
// is balanced by the rows that the higher levels freeze: g + sum_b lambda_b c_b = 0, where b runs over the
// equality rows of the levels above, their inequality rows at (or beyond) a bound, the active variable
// bounds, and the level's own satisfied inequality rows at a bound (these make the conflict internal). Sparse multipliers lambda (iteratively reweighted minimum-norm solves, so that redundant frozen rows
// do not share the blame) name the blocking rows: those with |lambda_b| |c_b| above a fraction of |g|. The
// conflict is internal when the violated rows could not all hold even without the higher levels (e.g. two
// equalities asking different values of the same quantity). Lock tasks injected by the redundancy reduction
// are not attributed.
//
// A diagnostic, computed on demand from the problem and the results of the last solve: it allocates.
#include <vector>

#include "aeroqp/hqp/problem.hpp"
#include "aeroqp/hqp/results.hpp"

namespace aeroqp::hqp {

/// One row of the problem: level (-1 for a variable bound), task and row within it (the variable index for a
/// bound), and a value (the violation of a conflicting row, the multiplier share of a blocking one).
struct RowRef {
  int level = -1;
  int task = -1;
  Index row = -1;
  double value = 0.0;
};

struct LevelConflict {
  int level = -1;
  std::vector<RowRef> violated;  ///< the level's rows off their target / outside their bounds, largest first
  std::vector<RowRef> blocking;  ///< higher-level rows and bounds that hold x there, largest share first
                                 ///< (and this level's own inequality rows at a bound, if they take part)
  bool internal = false;         ///< the level's rows contradict each other (even without higher levels)
};

/// The conflicts of every unsatisfied level of `results` (the last solve of `problem`). `tol` is the relative
/// share of |g| below which a multiplier does not count as blocking.
std::vector<LevelConflict> explain_conflicts(const Problem& problem, const Results& results, double tol = 1e-6);

}  // namespace aeroqp::hqp
