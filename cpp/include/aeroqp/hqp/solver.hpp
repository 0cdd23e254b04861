#pragma once
// The hierarchical solver: Problem + Settings in, Results out, Workspace kept inside (proxsuite style).
//
//   aeroqp::hqp::Problem p(8);
//   int l0 = p.add_level();
//   p.add_inequality(l0, C, lower, upper);
//   int l1 = p.add_level();
//   p.add_equality(l1, A, b);
//   aeroqp::hqp::Solver s;          // s.settings.backend = Backend::ActiveSet ...
//   const auto& res = s.solve(p);   // sizes on the first call, then allocation-free
//   p.set_target({l1, 0}, b_new);   // next cycle: update in place and solve again (warm start)
#include "aeroqp/hqp/problem.hpp"
#include "aeroqp/hqp/results.hpp"
#include "aeroqp/hqp/settings.hpp"
#include "aeroqp/hqp/workspace.hpp"

namespace aeroqp::hqp {

class Solver {
 public:
  Solver() = default;
  explicit Solver(const Settings& s) : settings(s) {}

  Settings settings;

  /// Sizes workspace and results for `problem` and the structural settings (allocates). solve() calls it
  /// whenever the problem structure, the backend, the redundancy or minimum-norm options changed.
  void setup(const Problem& problem);
  /// Lexicographic solve. Once sized, allocates no heap memory. Infeasible or conflicting levels are
  /// reported in the results, not thrown; bad settings throw BoundsError.
  const Results& solve(const Problem& problem);
  const Results& results() const { return results_; }
  const Workspace& workspace() const { return work_; }
  /// Forgets what persists between cycles: warm starts, activation states, locks.
  void reset();

 private:
  bool needs_setup(const Problem& problem) const;
  Workspace work_;
  Results results_;
};

/// Backend that Backend::Auto resolves to for n variables.
Backend resolve_backend(const Settings& settings, Index n);

/// One-shot solve (allocates; convenient outside control loops).
Results solve(const Problem& problem, const Settings& settings = {});

}  // namespace aeroqp::hqp
