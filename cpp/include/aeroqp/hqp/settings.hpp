#pragma once
// Settings of the hierarchical solvers (kept apart from the problem, the results and the workspace).
#include <Eigen/Core>
#include <string>

#include "aeroqp/linalg/dls.hpp"

namespace aeroqp::hqp {

using Eigen::Index;

/// Which solver handles the hierarchy.
enum class Backend {
  Auto,        ///< ActiveSet up to Settings::auto_max_variables variables, Cascade above
  ActiveSet,   ///< own primal active-set method over the whole hierarchy, warm-started (default)
  Cascade,     ///< reference: one proxsuite dense proxqp per level, higher optimal slacks frozen
  Recursion,   ///< closed-form task-priority recursion, seed 002 eq 12-14 (equality levels only)
  Nsb,         ///< Null-Space-based Behavioral composition, seed 000 eq 13 (equality levels only)
  Activation,  ///< seed 002 eq 17-18: inequalities as hysteretic activations inside the recursion
};
const char* to_string(Backend backend);
/// "auto", "active_set", "cascade", "recursion", "nsb", "activation"; UnknownNameError otherwise.
Backend backend_from_string(const std::string& name);

/// Seed 002 eq 17-18 (inequality tasks with a hysteretic activation function). An inequality row
/// l <= c x <= u is read as a limit on a task value sigma: u = (sigma_max - sigma) / dt is the room left
/// before the upper limit divided by the control period (and l likewise for the lower limit), which is
/// how a velocity-level joint-limit task is written. The paper gives no numbers: alpha, delta, gain and dt
/// below are plausible choices for arm joint limits in radians (alpha ~ 3 deg, delta ~ 6 deg, 100 Hz).
struct ActivationSettings {
  double alpha = 0.05;  ///< activation margin: the row activates when the room drops to <= alpha (eq 18)
  double delta = 0.10;  ///< deactivation margin (> alpha): it deactivates once the room is >= delta (eq 18)
  double gain = 1.0;    ///< K of eq 16 for the active row: target c x = K (room - delta)   [1/s]
  double dt = 0.01;     ///< control period used to integrate the step and convert bounds to room [s]
};

/// Seed 002 Algorithm 1 (automatic redundancy reduction) and eq 22 (locking cost).
struct RedundancySettings {
  bool enabled = false;
  double epsilon = 0.95;  ///< seed 002: "epsilon ~ 0.95", threshold on the main-task Jacobian entries
  int main_level = -1;    ///< user level of the main task (-1: the last level); locks go just above it
  double lock_gain = 1.0; ///< a lock task drives the DOF back to its position at locking: x_j = gain (q_lock - q_j) [1/s]
};

/// Reference cascade (proxsuite dense proxqp per level).
struct CascadeSettings {
  double eps_abs = 1e-10;  ///< proxqp absolute accuracy
  int max_iter = 500;      ///< proxqp outer (augmented-Lagrangian) iterations per level
  int max_iter_in = 100;   ///< proxqp inner iterations per outer one (its default 1500 lets a badly scaled
                           ///< level run for minutes)
};

struct Settings {
  Backend backend = Backend::Auto;
  Index auto_max_variables = 200;  ///< Auto picks ActiveSet up to this many variables
  /// Exact projectors: a direction counts as independent when its norm relative to the task rows it comes
  /// from exceeds rank_tol (rounding level for well-scaled tasks).
  double rank_tol = 1e-9;
  /// Truncated-SVD / truncated-QR projectors: singular values (or pivots) below this absolute value are
  /// dropped as well; 0 keeps the projectors exact.
  double truncation = 0.0;
  /// Damping of each level's step (projectors stay exact: damping never leaks into higher levels).
  /// Recursion, Nsb and Activation use the SVD of the projected task; ActiveSet and Cascade add
  /// lambda^2 |step|^2 to each level's objective (Variable mode in ActiveSet estimates sigma_min from the
  /// rank-revealing QR of the projected level).
  linalg::DampingSettings damping;
  /// Diagonal metric on the variables (empty = identity): damping and the final minimum-norm choice
  /// use |x|_W^2 = x^T diag(metric) x (e.g. heavier vehicle DOF than arm joints).
  Eigen::VectorXd metric;
  double feasibility_tol = 1e-9;  ///< primal tolerance on constraints, relative to the row norm
  double slack_tol = 1e-7;        ///< a level's inequality row with violation above this is frozen at its value
  double satisfied_tol = 1e-6;    ///< a level whose residual norm is <= this x its scale is Satisfied (relative)
  int max_iterations = 0;         ///< active-set iterations per level (0: automatic, 5 (n + rows) + 20)
  bool minimize_norm = true;      ///< resolve the freedom left after the last level with min |x|_W
  bool warm_start = true;         ///< reuse the previous cycle's active set (ActiveSet) or iterate (Cascade)
  CascadeSettings cascade;
  ActivationSettings activation;
  RedundancySettings redundancy;
};

/// Throws BoundsError naming the offending field of `settings` (prefix "settings.").
void validate(const Settings& settings, Index n);

}  // namespace aeroqp::hqp
