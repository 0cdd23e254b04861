#pragma once
// Preallocated memory of the hierarchical solvers (kept apart from problem, settings and results).
// Solver::setup() sizes it for a problem; afterwards Solver::solve() only reads and writes it. It also
// carries what persists from one control cycle to the next: warm-start active sets, the activation states
// of seed 002 eq 18, the locked DOF of Algorithm 1 and the proxqp objects of the cascade.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "aeroqp/hqp/settings.hpp"
#include "aeroqp/hqp/working_set_qr.hpp"
#include "aeroqp/linalg/dls.hpp"
#include "aeroqp/linalg/givens_qr.hpp"
#include "aeroqp/linalg/householder_qr.hpp"
#include "aeroqp/linalg/manipulability.hpp"

namespace aeroqp::hqp {

/// Where an effective level of the solved hierarchy comes from.
enum LevelSource : int {
  kLockLevel = -1,   ///< seed 002 Algorithm 1 lock tasks, injected just above the main level
  kNormLevel = -2,   ///< final minimum-norm level (Settings::minimize_norm)
  kBoundLevel = -3,  ///< Activation backend: the variable bounds as a top level of activation rows
};

/// One level of the hierarchy as solved: a user level, or one of LevelSource.
struct EffectiveLevel {
  int source = 0;
  Index eq_begin = 0, eq_rows = 0;  ///< rows of Workspace::E (capacity)
  Index eq_used = 0;                ///< rows in use this cycle (lock level: the locked DOF)
  Index in_begin = 0, in_rows = 0;  ///< rows of Workspace::C
};

struct CascadeState;  // proxsuite objects, defined where proxsuite is included (cascade.cpp)

/// Primal active-set method over the hierarchy (active_set.cpp).
struct ActiveSetWork {
  Eigen::MatrixXd Z, Znew;  ///< orthonormal basis (n x r) of the null space of the frozen rows
  Index r = 0;
  /// Orthonormal basis (n x (n - r)) of the span of the frozen rows (the complement of Z), while y_valid.
  Eigen::MatrixXd Y;
  bool y_valid = true;
  /// Variable elimination (a working set of variable bounds and selection rows only): the members fix
  /// their variables; N (n x (r - members), zero rows at the fixed variables) is an orthonormal basis of
  /// the directions of Z that keep them, from the QR of the free rows of Y (qr_y). dp: the step that takes
  /// the fixed variables to their bounds, orthogonal to N. Per member its variable (ws_var); the free ones.
  Eigen::MatrixXd N, CN;  ///< CN: the level's inequality rows times N
  WorkingSetQr qr_y;
  Eigen::VectorXd dp, gy, nu;
  std::vector<Index> ws_var, free_var;
  std::vector<std::int8_t> fixed_var;
  Eigen::VectorXd y0, d, dy, grad, mu, rhs, z, u, hat, g, tmp;
  Eigen::VectorXd Cy, Cd;    ///< values and step of every inequality row
  Eigen::MatrixXd EZ, CZ;    ///< current level rows times Z
  Eigen::MatrixXd OZ;        ///< objective rows (equalities + soft-active inequalities) times Z
  Eigen::MatrixXd MT;        ///< (O Z)^T with the first mt_applied working-set reflectors applied (r x objective rows)
  Index mt_applied = 0;
  Eigen::VectorXd obj_target, obj_norm, res;
  std::vector<Index> obj_rows;  ///< objective row: >= 0 equality row of E, < 0: inequality row ~id of C
  Eigen::MatrixXd GT;           ///< working-set rows times Z, transposed (r x w): the first gt_count are current
  Eigen::VectorXd gt_norm;      ///< their norms
  Index gt_count = 0;
  WorkingSetQr qr_w;            ///< QR of the first qr_w.size() columns of GT, updated column by column
  Eigen::MatrixXd NW;           ///< null space of the working set in Z coordinates (r x (r - w)), when formed
  /// Per row of E and of C: the column of its only nonzero entry (selection rows of joint-limit and posture
  /// tasks: their product with Z is one row of Z), -1 for a row with several, -2 for a zero row.
  std::vector<Index> E_unit, C_unit;
  std::vector<std::uint64_t> unit_writes;  ///< per task: the Workspace::TaskRows::writes they were found at
  std::vector<Index> basis_unit;  ///< per column of N when a signed selection: its nonzero's row (scratch)
  /// While Z is a signed selection of the variables (the levels above froze selection rows only): per column
  /// of Z the row of its nonzero (z_unit), per variable the column whose nonzero it is or -1 (z_col).
  std::vector<Index> z_unit, z_col;
  std::vector<Index> frozen_cols;  ///< the columns of Z that a level of selection rows froze
  std::vector<std::int8_t> frozen_var;  ///< per variable: selected alone by a row the level freezes (scratch)
  WorkingSetQr qr_m, qr_f;      ///< pivoted QR of the reduced objective / of the rows a level freezes
  linalg::HouseholderQr qr_l;   ///< damped or rank-deficient least squares
  /// The selection EQP's least squares: the columns of E_k Z of its free coordinates (ids), updated from one
  /// EQP of the level to the next.
  linalg::GivensQr qr_s;
  std::vector<Index> ws;            ///< working set: hard constraint ids (< n: bound, >= n: row id - n of C)
  std::vector<std::int8_t> ws_side; ///< -1 at lower, +1 at upper
  std::vector<Index> ws_init;       ///< working set inherited from the level above (active at its end)
  std::vector<std::int8_t> ws_init_side;
  std::vector<std::int8_t> in_ws;   ///< per hard id (n + rows of C): side in the working set or 0
  /// Per hard id: 1 once a level froze it at its bound (a working-set member with a nonzero multiplier):
  /// its row is in the span of the frozen rows, so it holds on every level below and is no constraint there.
  std::vector<std::int8_t> pinned;
  std::vector<std::int8_t> ws_strict;  ///< per working-set position: strict at the last multiplier check
  std::vector<Index> coords;  ///< the coordinates of Z a null-space update keeps (scratch)
  std::vector<std::int8_t> hard;    ///< per row of C: 1 when a hard constraint for the current level
  std::vector<std::int8_t> soft;    ///< per row of C: soft state of the current level's rows
  // Warm start: the final working set and soft states of each level at the previous cycle.
  std::vector<std::int8_t> soft_guess;
  std::vector<Index> guess_ws;
  std::vector<std::int8_t> guess_side;
  std::vector<Index> guess_count;  ///< per effective level; level k's entries start at k * n
  bool guess_valid = false;
};

/// Recursion (seed 002 eq 12-14), NSB (seed 000 eq 13) and activation mode (seed 002 eq 17-18).
struct RecursionWork {
  std::vector<linalg::DampedPseudoInverse> dls;      ///< per effective level, projected task (rows x n)
  std::vector<linalg::DampedPseudoInverse> dls_aug;  ///< NSB: augmented Jacobian of levels 0..k
  Eigen::MatrixXd P, Jbar, J, aug;
  Eigen::VectorXd t, e, step, zeta, values, norms;
  std::vector<Index> level_row_begin;  ///< rows of each level in J (equalities then inequalities)
  std::vector<std::int8_t> act;        ///< Activation: per inequality row (then per bound) -1 / 0 / +1
};

/// seed 002 Algorithm 1 state.
struct RedundancyWork {
  Eigen::MatrixXd J_main;  ///< main task Jacobian, actuated columns (rows x n)
  linalg::Manipulability mom;
  Eigen::VectorXd cost, q_lock;
  std::vector<std::int8_t> locked, was_locked;
  std::vector<Index> candidates;
};

struct Workspace {
  Workspace();
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;

  // What the sizes were computed for; solve() re-runs setup when any of these changes.
  std::uint64_t problem_version = ~std::uint64_t{0};
  const void* problem = nullptr;
  Backend backend = Backend::ActiveSet;
  bool redundancy = false, minimize_norm = true;
  int main_level = -1;
  Index metric_size = 0;

  Index n = 0;
  std::vector<EffectiveLevel> levels;
  std::vector<int> user_level;  ///< effective index of each user level
  int lock_level = -1;          ///< effective index of the lock level, or -1

  // The hierarchy assembled each cycle in scaled variables y = x ./ scale (scale = metric^-1/2):
  // actuated columns, weights applied (sqrt(w) on equality rows), drift J_u zeta_u_dot removed.
  Eigen::VectorXd scale;
  Eigen::MatrixXd E, C;
  Eigen::VectorXd f, lo, up, E_norm, C_norm;
  Eigen::VectorXd lb, ub;
  bool has_bounds = false;
  Eigen::VectorXd y, drift;
  Eigen::VectorXd Ey, Cy;  ///< row values E y, C y at the solution (fill_results)
  /// Per task of the user levels (in assembly order): where its rows are in E or C, how many assemblies
  /// rewrote them (what is derived from the rows, the active set's unit columns, is kept against that
  /// count) and the Task::revision they were copied from (0: none; valid while the scale is unchanged).
  struct TaskRows {
    bool eq = true;
    Index first = 0, rows = 0;
    std::uint64_t writes = 0;
    std::uint64_t revision = 0;
  };
  std::vector<TaskRows> task_rows;

  ActiveSetWork as;
  RecursionWork rec;
  RedundancyWork red;
  std::unique_ptr<CascadeState> cascade;
};

}  // namespace aeroqp::hqp
