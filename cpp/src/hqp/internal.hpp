#pragma once
// Internal interface between the solver front (solver.cpp) and its pieces: assembly, backends, locks.
#include "aeroqp/hqp/problem.hpp"
#include "aeroqp/hqp/results.hpp"
#include "aeroqp/hqp/settings.hpp"
#include "aeroqp/hqp/workspace.hpp"

namespace aeroqp::hqp::detail {

// Small products (the active set's blocks, the result fill).
// Below these sizes a product is coefficient-based (inlined): on the active set's small blocks the set-up
// of Eigen's kernels costs more than their arithmetic, and a step that never enters them keeps them out of
// the instruction cache; larger blocks (50 variables) use them. With a vector: matrix entries; with a
// matrix: multiply-adds (a 6-D task over 50 variables pays for the blocked kernel's packing).
constexpr Index kInlineProduct = 256;
constexpr Index kInlineBlockProduct = 4096;

/// dst <- A x (accumulate: dst + alpha A x); x a vector or a matrix.
template <class Dst, class Lhs, class Rhs>
void times(Dst&& dst, const Lhs& A, const Rhs& x, bool accumulate = false, double alpha = 1.0) {
  if (x.cols() == 1 ? A.size() < kInlineProduct : A.size() * x.cols() < kInlineBlockProduct) {
    if (accumulate) {
      dst.noalias() += alpha * A.lazyProduct(x);
    } else {
      dst.noalias() = A.lazyProduct(x);
    }
  } else if (accumulate) {
    dst.noalias() += alpha * A * x;
  } else {
    dst.noalias() = A * x;
  }
}

// assemble.cpp
void setup_levels(const Problem& problem, const Settings& settings, Backend backend, Workspace& w);
void size_results(const Problem& problem, const Workspace& w, Results& res);
void assemble(const Problem& problem, const Settings& settings, Workspace& w);
void fill_results(const Problem& problem, const Settings& settings, Workspace& w, Results& res);
/// Automatic iteration cap of an active-set level (Settings::max_iterations == 0).
int iteration_cap(const Settings& settings, const Workspace& w, Index level_rows);

// redundancy_step.cpp (seed 002 Algorithm 1 applied each cycle)
void setup_redundancy(const Problem& problem, Workspace& w);
void update_locks(const Problem& problem, const Settings& settings, Workspace& w, Results& res);

// active_set.cpp
void setup_active_set(Workspace& w);
SolveStatus solve_active_set(const Settings& settings, Workspace& w, Results& res);

// recursion.cpp
void setup_recursion(Workspace& w, Backend backend);
SolveStatus solve_recursion(const Settings& settings, Workspace& w, Results& res);
SolveStatus solve_nsb(const Settings& settings, Workspace& w, Results& res);
SolveStatus solve_activation(const Settings& settings, Workspace& w, Results& res);

// cascade.cpp (the only file that includes proxsuite)
void setup_cascade(Workspace& w);
SolveStatus solve_cascade(const Settings& settings, Workspace& w, Results& res);

}  // namespace aeroqp::hqp::detail
