#pragma once
// Internal interface between the solver front (solver.cpp) and its pieces: assembly, backends, locks.
#include "aeroqp/hqp/problem.hpp"
#include "aeroqp/hqp/results.hpp"
#include "aeroqp/hqp/settings.hpp"
#include "aeroqp/hqp/workspace.hpp"

namespace aeroqp::hqp::detail {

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
