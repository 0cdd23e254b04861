// Builds the effective hierarchy (user levels + lock level + minimum-norm level), assembles it each cycle
// into scaled, drift-compensated matrices, and evaluates the results common to every backend.
#include <algorithm>
#include <cmath>

#include "aeroqp/errors.hpp"
#include "internal.hpp"

namespace aeroqp::hqp::detail {

namespace {
bool effective_user(const EffectiveLevel& l) { return l.source >= 0; }

double violation(double v, double lo, double up) {
  if (v > up) return v - up;
  if (v < lo) return v - lo;
  return 0.0;
}

/// Euclidean norm of the values added, without overflow or underflow of the squares (the scale / sum of
/// squares accumulation of LAPACK's dnrm2); +inf once an infinite value was added.
class NormAccumulator {
 public:
  void add(double v) {
    const double a = std::abs(v);
    if (a == 0.0) return;
    if (!(a < INFINITY)) {
      scale_ = INFINITY;
    } else if (a > scale_) {
      ssq_ = 1.0 + ssq_ * (scale_ / a) * (scale_ / a);
      scale_ = a;
    } else {
      ssq_ += (a / scale_) * (a / scale_);
    }
  }
  double value() const { return scale_ == INFINITY ? INFINITY : scale_ * std::sqrt(ssq_); }

 private:
  double scale_ = 0.0, ssq_ = 0.0;
};

/// a . y with finite a and y: when the plain sum overflows (+-inf, or NaN from inf - inf), it is recomputed
/// on a / max|a| and y / max|y| (each term <= 1), giving the true value or +-inf, never NaN. NaN only when a
/// itself holds Inf (a row overflowed at assembly).
template <typename Row>
double safe_dot(const Row& a, const VectorXd& y) {
  const double v = a.dot(y);
  if (std::isfinite(v)) return v;
  const double sa = a.cwiseAbs().maxCoeff(), sy = y.cwiseAbs().maxCoeff();
  if (!std::isfinite(sa) || !std::isfinite(sy)) return NAN;
  double scaled = 0.0;
  for (Index j = 0; j < y.size(); ++j) scaled += (a[j] / sa) * (y[j] / sy);
  return scaled * sa * sy;
}
/// |a| of an assembled row: the norm cached at assembly, or, when that overflowed (finite entries near
/// DBL_MAX: their squares overflow), the norm accumulated without overflow (+inf only when it is > DBL_MAX).
template <typename Row>
double row_norm(const Row& a, double cached) {
  if (cached < INFINITY) return cached;
  NormAccumulator acc;
  for (Index j = 0; j < a.size(); ++j) acc.add(a[j]);
  return acc.value();
}
}  // namespace

void setup_levels(const Problem& p, const Settings& s, Backend backend, Workspace& w) {
  const Index n = p.n();
  if (p.num_levels() < 1) throw EmptyLevelError("problem: the hierarchy has no level (call add_level)");
  for (int l = 0; l < p.num_levels(); ++l) {
    if (p.level(l).tasks.empty()) throw EmptyLevelError("level " + std::to_string(l) + " has no task");
  }
  const bool equality_only = backend == Backend::Recursion || backend == Backend::Nsb;
  if (equality_only) {
    for (int l = 0; l < p.num_levels(); ++l) {
      if (p.inequality_rows(l) > 0) {
        throw BoundsError(std::string("backend '") + to_string(backend) + "' handles equality levels only; level " +
                          std::to_string(l) + " holds an inequality task (use active_set, cascade or activation)");
      }
    }
    if (p.has_variable_bounds()) {
      throw BoundsError(std::string("backend '") + to_string(backend) +
                        "' cannot use variable bounds (use active_set, cascade or activation)");
    }
  }
  const int main = s.redundancy.main_level < 0 ? p.num_levels() - 1 : s.redundancy.main_level;
  if (s.redundancy.enabled && main >= p.num_levels()) {
    throw BoundsError("settings.redundancy.main_level: " + std::to_string(main) + " but the problem has " +
                      std::to_string(p.num_levels()) + " levels");
  }
  w.n = n;
  w.levels.clear();
  w.user_level.assign(static_cast<std::size_t>(p.num_levels()), -1);
  w.lock_level = -1;
  Index eq = 0, in = 0;
  auto push = [&](int source, Index eq_rows, Index in_rows) {
    EffectiveLevel e;
    e.source = source;
    e.eq_begin = eq;
    e.eq_rows = e.eq_used = eq_rows;
    e.in_begin = in;
    e.in_rows = in_rows;
    eq += eq_rows;
    in += in_rows;
    w.levels.push_back(e);
  };
  const bool bound_rows = backend == Backend::Activation && p.has_variable_bounds();
  if (bound_rows) push(kBoundLevel, 0, n);
  for (int l = 0; l < p.num_levels(); ++l) {
    if (s.redundancy.enabled && l == main) {
      w.lock_level = static_cast<int>(w.levels.size());
      push(kLockLevel, n, 0);
    }
    w.user_level[static_cast<std::size_t>(l)] = static_cast<int>(w.levels.size());
    push(l, p.equality_rows(l), p.inequality_rows(l));
  }
  if (s.minimize_norm && (backend == Backend::ActiveSet || backend == Backend::Cascade)) push(kNormLevel, n, 0);
  w.E.setZero(eq, n);
  w.f.setZero(eq);
  w.E_norm.setZero(eq);
  w.C.setZero(in, n);
  w.lo.setZero(in);
  w.up.setZero(in);
  w.C_norm.setZero(in);
  w.scale.setOnes(n);
  w.lb.setConstant(n, -INFINITY);
  w.ub.setConstant(n, INFINITY);
  w.has_bounds = p.has_variable_bounds() && !bound_rows;
  w.y.setZero(n);
  w.drift.setZero(std::max<Index>(p.n_full() - n, 1));
  for (const EffectiveLevel& e : w.levels) {
    if (e.source == kNormLevel) {
      w.E.middleRows(e.eq_begin, n).setIdentity();
      w.E_norm.segment(e.eq_begin, n).setOnes();
    }
  }
}

void size_results(const Problem& p, const Workspace& w, Results& res) {
  const Index n = p.n();
  const std::size_t levels = static_cast<std::size_t>(p.num_levels());
  res.x.setZero(n);
  res.level_residual.setZero(static_cast<Index>(levels));
  res.level_scale.setZero(static_cast<Index>(levels));
  res.level_status.assign(levels, LevelStatus::Satisfied);
  res.level_damping.setZero(static_cast<Index>(levels));
  res.level_iterations.setZero(static_cast<Index>(levels));
  res.active.assign(static_cast<std::size_t>(p.total_inequality_rows()), 0);
  res.bound_active.assign(static_cast<std::size_t>(n), 0);
  res.locked.clear();
  res.locked.reserve(static_cast<std::size_t>(n));
  res.manipulability = 0.0;
  res.iterations = 0;
  res.status = SolveStatus::Solved;
  res.backend = w.backend;
}

int iteration_cap(const Settings& s, const Workspace& w, Index level_rows) {
  if (s.max_iterations > 0) return s.max_iterations;
  return static_cast<int>(5 * (w.n + level_rows + w.C.rows()) + 20);
}

void assemble(const Problem& p, const Settings& s, Workspace& w) {
  const Index n = p.n();
  const auto& act = p.actuated();
  const auto& unact = p.unactuated();
  const VectorXd& zu = p.unactuated_velocity();
  if (s.metric.size() == n) {
    w.scale = s.metric.cwiseSqrt().cwiseInverse();
  } else {
    w.scale.setOnes();
  }
  for (const EffectiveLevel& e : w.levels) {
    if (e.source == kBoundLevel) {
      // Activation backend: the bounds lb <= x_j <= ub as inequality rows (x_j = scale_j y_j).
      for (Index j = 0; j < n; ++j) {
        w.C.row(e.in_begin + j).setZero();
        w.C(e.in_begin + j, j) = w.scale[j];
        w.lo[e.in_begin + j] = p.variable_lower()[j];
        w.up[e.in_begin + j] = p.variable_upper()[j];
        w.C_norm[e.in_begin + j] = w.scale[j];
      }
    }
    if (!effective_user(e)) continue;
    Index er = e.eq_begin, ir = e.in_begin;
    for (const Task& t : p.level(e.source).tasks) {
      const bool eq = t.kind == TaskKind::Equality;
      // A tall task on the actuated columns (a posture, joint limits) is copied as a block, column by column
      // (contiguous), and its row norms taken after the weights; short ones row by row.
      const bool tall = !t.full_model && t.rows() >= 8;
      const Index first = eq ? er : ir;
      auto rows = (eq ? w.E : w.C).middleRows(first, t.rows());
      if (tall) rows = t.matrix * w.scale.asDiagonal();
      for (Index i = 0; i < t.rows(); ++i) {
        // Actuated columns in scaled variables; seed 000 eq 12: the non-actuated part J_u zeta_u_dot is a
        // known drift moved to the right-hand side.
        double drift = 0.0;
        auto row = rows.row(i);
        if (t.full_model) {
          for (Index j = 0; j < n; ++j) row[j] = t.matrix(i, act[static_cast<std::size_t>(j)]) * w.scale[j];
          for (std::size_t k = 0; k < unact.size(); ++k) drift += t.matrix(i, unact[k]) * zu[static_cast<Index>(k)];
        } else if (!tall) {
          row = t.matrix.row(i).cwiseProduct(w.scale.transpose());
        }
        if (eq) {
          const double sw = t.weight.size() ? std::sqrt(t.weight[i]) : 1.0;
          if (sw != 1.0) row *= sw;
          w.f[er] = sw * (t.lower[i] - drift);
          if (!tall) w.E_norm[er] = row.norm();
          ++er;
        } else {
          w.lo[ir] = t.lower[i] - drift;
          w.up[ir] = t.upper[i] - drift;
          if (!tall) w.C_norm[ir] = row.norm();
          ++ir;
        }
      }
      if (tall) (eq ? w.E_norm : w.C_norm).segment(first, t.rows()) = rows.rowwise().norm();
    }
  }
  if (w.has_bounds) {
    w.lb = p.variable_lower().cwiseQuotient(w.scale);
    w.ub = p.variable_upper().cwiseQuotient(w.scale);
  }
}

void fill_results(const Problem& p, const Settings& s, const Workspace& w, Results& res) {
  const Index n = p.n();
  res.x = w.y.cwiseProduct(w.scale);
  const double y_norm = w.y.stableNorm();
  Index active_row = 0;
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    const EffectiveLevel& e = w.levels[k];
    if (!effective_user(e)) continue;
    // Residual r (equality rows: a x - b; inequality rows: distance to [l, u]) and the level's scale
    // |A|_F |y| + |b| (with the violated bounds as b): the status is decided on r / scale, so it does not
    // depend on the units of the level. A row whose value overflowed counts as an infinite residual.
    NormAccumulator eq, in, row_size, target;
    for (Index i = 0; i < e.eq_rows; ++i) {
      const Index row = e.eq_begin + i;
      const double r = safe_dot(w.E.row(row), w.y) - w.f[row];
      eq.add(std::isnan(r) ? INFINITY : r);
      row_size.add(row_norm(w.E.row(row), w.E_norm[row]) * y_norm);
      target.add(w.f[row]);
    }
    for (Index i = 0; i < e.in_rows; ++i) {
      const Index row = e.in_begin + i;
      const double v = safe_dot(w.C.row(row), w.y);
      const double viol = std::isnan(v) ? INFINITY : violation(v, w.lo[row], w.up[row]);
      in.add(viol);
      row_size.add(row_norm(w.C.row(row), w.C_norm[row]) * y_norm);
      if (viol != 0.0 && !std::isnan(v)) target.add(v > w.up[row] ? w.up[row] : w.lo[row]);
      if (w.backend != Backend::Activation) {
        const double tol = s.slack_tol * (1.0 + w.C_norm[row]);
        std::int8_t a = 0;
        if (v >= w.up[row] - tol) {
          a = 1;
        } else if (v <= w.lo[row] + tol) {
          a = -1;
        }
        res.active[static_cast<std::size_t>(active_row)] = a;
      }
      ++active_row;
    }
    const std::size_t l = static_cast<std::size_t>(e.source);
    NormAccumulator total;
    total.add(eq.value());
    total.add(in.value());
    const double residual = total.value(), scale = row_size.value() + target.value();
    res.level_residual[e.source] = residual;
    res.level_scale[e.source] = scale;
    // An overflowed, infinite residual is never met; an infinite scale vouches for no nonzero residual.
    const double tol = s.satisfied_tol * scale;
    if (!(in.value() <= tol) || in.value() == INFINITY) {
      res.level_status[l] = LevelStatus::Infeasible;
    } else if (!(residual <= tol) || residual == INFINITY || (scale == INFINITY && residual != 0.0)) {
      res.level_status[l] = LevelStatus::BestEffort;
    } else {
      res.level_status[l] = LevelStatus::Satisfied;
    }
  }
  if (w.has_bounds) {
    for (Index j = 0; j < n; ++j) {
      const double tol = s.slack_tol * (1.0 + std::abs(w.y[j]));
      std::int8_t a = 0;
      if (w.y[j] >= w.ub[j] - tol) {
        a = 1;
      } else if (w.y[j] <= w.lb[j] + tol) {
        a = -1;
      }
      res.bound_active[static_cast<std::size_t>(j)] = a;
    }
  }
}

}  // namespace aeroqp::hqp::detail
