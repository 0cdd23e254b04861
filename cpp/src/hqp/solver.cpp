#include "aeroqp/hqp/solver.hpp"

#include <chrono>

#include "aeroqp/errors.hpp"
#include "internal.hpp"

namespace aeroqp::hqp {

Backend resolve_backend(const Settings& s, Index n) {
  if (s.backend != Backend::Auto) return s.backend;
  return n <= s.auto_max_variables ? Backend::ActiveSet : Backend::Cascade;
}

bool Solver::needs_setup(const Problem& p) const {
  return work_.problem != &p || work_.problem_version != p.structure_version() ||
         work_.backend != resolve_backend(settings, p.n()) || work_.redundancy != settings.redundancy.enabled ||
         work_.main_level != settings.redundancy.main_level || work_.minimize_norm != settings.minimize_norm ||
         work_.metric_size != settings.metric.size();
}

void Solver::setup(const Problem& p) {
  validate(settings, p.n());
  const Backend backend = resolve_backend(settings, p.n());
  if (backend == Backend::Cascade && settings.damping.mode == linalg::DampingMode::Variable) {
    throw BoundsError("settings.damping.mode: variable damping is not available with the cascade backend");
  }
  Workspace fresh;
  fresh.backend = backend;
  fresh.redundancy = settings.redundancy.enabled;
  fresh.main_level = settings.redundancy.main_level;
  fresh.minimize_norm = settings.minimize_norm;
  fresh.metric_size = settings.metric.size();
  detail::setup_levels(p, settings, backend, fresh);
  if (fresh.redundancy) detail::setup_redundancy(p, fresh);
  switch (backend) {
    case Backend::ActiveSet:
      detail::setup_active_set(fresh);
      break;
    case Backend::Cascade:
      detail::setup_cascade(fresh);
      break;
    case Backend::Recursion:
    case Backend::Nsb:
    case Backend::Activation:
      detail::setup_recursion(fresh, backend);
      break;
    case Backend::Auto:
      break;
  }
  fresh.problem = &p;
  fresh.problem_version = p.structure_version();
  work_ = std::move(fresh);
  detail::size_results(p, work_, results_);
}

const Results& Solver::solve(const Problem& p) {
  const auto start = std::chrono::steady_clock::now();
  if (needs_setup(p)) setup(p);
  validate(settings, p.n());
  if (work_.backend == Backend::Cascade && settings.damping.mode == linalg::DampingMode::Variable) {
    throw BoundsError("settings.damping.mode: variable damping is not available with the cascade backend");
  }
  detail::assemble(p, settings, work_);
  if (work_.redundancy) detail::update_locks(p, settings, work_, results_);
  results_.backend = work_.backend;
  switch (work_.backend) {
    case Backend::ActiveSet:
      results_.status = detail::solve_active_set(settings, work_, results_);
      break;
    case Backend::Cascade:
      results_.status = detail::solve_cascade(settings, work_, results_);
      break;
    case Backend::Recursion:
      results_.status = detail::solve_recursion(settings, work_, results_);
      break;
    case Backend::Nsb:
      results_.status = detail::solve_nsb(settings, work_, results_);
      break;
    case Backend::Activation:
      results_.status = detail::solve_activation(settings, work_, results_);
      break;
    case Backend::Auto:
      break;
  }
  if (!work_.y.allFinite()) {
    // Overflow on extreme inputs (all finite, but products beyond double range): never return NaN or Inf.
    work_.y.setZero();
    if (work_.has_bounds) work_.y = work_.y.cwiseMax(work_.lb).cwiseMin(work_.ub);
    results_.status = SolveStatus::NumericalFailure;
  }
  detail::fill_results(p, settings, work_, results_);
  results_.solve_time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return results_;
}

void Solver::reset() { work_.problem = nullptr; }

Results solve(const Problem& problem, const Settings& settings) {
  Solver solver(settings);
  return solver.solve(problem);
}

}  // namespace aeroqp::hqp
