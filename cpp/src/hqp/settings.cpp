#include "aeroqp/hqp/settings.hpp"

#include <cfloat>
#include <cmath>

#include "aeroqp/errors.hpp"
#include "aeroqp/hqp/results.hpp"

namespace aeroqp::hqp {

namespace {
struct BackendName {
  Backend backend;
  const char* name;
};
constexpr BackendName kBackends[] = {
    {Backend::Auto, "auto"},           {Backend::ActiveSet, "active_set"}, {Backend::Cascade, "cascade"},
    {Backend::Recursion, "recursion"}, {Backend::Nsb, "nsb"},              {Backend::Activation, "activation"},
};

// Every solve validates the settings: the checks are two comparisons each (NaN fails both, +inf the
// second), the message is only built on failure, out of line.
[[noreturn]] void fail(const char* field, const char* requirement) {
  throw BoundsError(std::string("settings.") + field + requirement);
}
void require_nonneg(double v, const char* field) {
  if (!(v >= 0.0 && v <= DBL_MAX)) fail(field, " must be finite and >= 0");
}
void require_pos(double v, const char* field) {
  if (!(v > 0.0 && v <= DBL_MAX)) fail(field, " must be finite and > 0");
}
}  // namespace

const char* to_string(Backend backend) {
  for (const auto& b : kBackends) {
    if (b.backend == backend) return b.name;
  }
  return "unknown";
}

Backend backend_from_string(const std::string& name) {
  for (const auto& b : kBackends) {
    if (name == b.name) return b.backend;
  }
  std::string known;
  for (const auto& b : kBackends) known += std::string(known.empty() ? "" : ", ") + b.name;
  throw UnknownNameError("backend: unknown name '" + name + "'; known: " + known);
}

const char* to_string(LevelStatus status) {
  switch (status) {
    case LevelStatus::Satisfied:
      return "satisfied";
    case LevelStatus::BestEffort:
      return "best_effort";
    case LevelStatus::Infeasible:
      return "infeasible";
  }
  return "unknown";
}

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Solved:
      return "solved";
    case SolveStatus::MaxIterations:
      return "max_iterations";
    case SolveStatus::NumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

void validate(const Settings& s, Index n) {
  linalg::validate(s.damping, "settings.damping");
  require_nonneg(s.rank_tol, "rank_tol");
  require_nonneg(s.truncation, "truncation");
  require_nonneg(s.feasibility_tol, "feasibility_tol");
  require_nonneg(s.slack_tol, "slack_tol");
  require_nonneg(s.satisfied_tol, "satisfied_tol");
  if (s.slack_tol < s.feasibility_tol) throw BoundsError("settings.slack_tol must be >= settings.feasibility_tol");
  if (s.max_iterations < 0) throw BoundsError("settings.max_iterations must be >= 0");
  if (s.auto_max_variables < 1) throw BoundsError("settings.auto_max_variables must be >= 1");
  if (s.metric.size() != 0) {
    if (s.metric.size() != n) {
      throw ShapeError("settings.metric: expected " + std::to_string(n) + " weights, got " +
                       std::to_string(s.metric.size()));
    }
    for (Index i = 0; i < n; ++i) {
      if (!std::isfinite(s.metric[i]) || !(s.metric[i] > 0.0)) {
        throw BoundsError("settings.metric[" + std::to_string(i) + "] must be finite and > 0");
      }
    }
  }
  require_pos(s.cascade.eps_abs, "cascade.eps_abs");
  if (s.cascade.max_iter < 1) throw BoundsError("settings.cascade.max_iter must be >= 1");
  if (s.cascade.max_iter_in < 1) throw BoundsError("settings.cascade.max_iter_in must be >= 1");
  require_nonneg(s.activation.alpha, "activation.alpha");
  require_nonneg(s.activation.delta, "activation.delta");
  require_nonneg(s.activation.gain, "activation.gain");
  require_pos(s.activation.dt, "activation.dt");
  if (!(s.activation.delta > s.activation.alpha)) {
    throw BoundsError("settings.activation: seed 002 eq 18 needs delta > alpha to avoid chatter");
  }
  require_nonneg(s.redundancy.epsilon, "redundancy.epsilon");
  require_nonneg(s.redundancy.lock_gain, "redundancy.lock_gain");
}

}  // namespace aeroqp::hqp
