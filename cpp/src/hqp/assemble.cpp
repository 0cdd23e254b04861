// Builds the effective hierarchy (user levels + lock level + minimum-norm level), assembles it each cycle
// into scaled, drift-compensated matrices, and evaluates the results common to every backend.
#include <algorithm>
#include <cmath>

#include "aeroqp/errors.hpp"
#include "aeroqp/linalg/householder_qr.hpp"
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

/// Norm of the m values value(i): linalg::plain_norm_or, else accumulated without overflow
/// (NormAccumulator: NaN and Inf count as +inf).
template <typename Value>
double norm_of(Index m, const Value& value) {
  return linalg::plain_norm_or(m, value, [&] {
    NormAccumulator acc;
    for (Index i = 0; i < m; ++i) acc.add(value(i));
    return acc.value();
  });
}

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
/// out (rows entries) <- the first `rows` rows of A times y, one column at a time in a plain loop: E and C
/// are a few rows tall, where Eigen's general matrix-vector kernel adds its code (fetched every cycle) to
/// the step.
void top_rows_times(const Eigen::MatrixXd& A, Index rows, const VectorXd& y, double* out) {
  std::fill_n(out, rows, 0.0);
  for (Index j = 0; j < A.cols(); ++j) {
    const double* a = A.col(j).data();
    const double yj = y[j];
    for (Index i = 0; i < rows; ++i) out[i] += a[i] * yj;
  }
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
  w.Ey.setZero(eq);
  w.Cy.setZero(in);
  std::size_t tasks = 0;
  for (int l = 0; l < p.num_levels(); ++l) tasks += p.level(l).tasks.size();
  w.task_rows.assign(tasks, Workspace::TaskRows{});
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
  const bool drift_free = p.unactuated_at_rest();
  bool same_scale = true;
  for (Index j = 0; j < n; ++j) {
    const double sj = s.metric.size() == n ? 1.0 / std::sqrt(s.metric[j]) : 1.0;
    same_scale = same_scale && sj == w.scale[j];
    w.scale[j] = sj;
  }
  std::size_t task = 0;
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
      const Index first = eq ? er : ir, m = t.rows();
      (eq ? er : ir) += m;
      auto rows = (eq ? w.E : w.C).middleRows(first, m);
      Workspace::TaskRows& written = w.task_rows[task++];
      written.eq = eq;
      written.first = first;
      written.rows = m;
      // Targets every cycle; seed 000 eq 12: for a full-model task the non-actuated part J_u zeta_u_dot is a
      // known drift moved to the right-hand side (0 while zeta_u_dot is: the rows are finite).
      for (Index i = 0; i < m; ++i) {
        double drift = 0.0;
        if (t.full_model && !drift_free) {
          for (std::size_t k = 0; k < unact.size(); ++k) drift += t.matrix(i, unact[k]) * zu[static_cast<Index>(k)];
        }
        if (eq) {
          w.f[first + i] = (t.weight.size() ? std::sqrt(t.weight[i]) : 1.0) * (t.lower[i] - drift);
        } else {
          w.lo[first + i] = t.lower[i] - drift;
          w.up[first + i] = t.upper[i] - drift;
        }
      }
      // The rows (actuated columns, in scaled variables) are copied column by column, in plain loops (the
      // blocks are a few rows tall), only when the task or the scale changed since the last assembly: a
      // selection task's rows are written once.
      if (same_scale && written.revision == t.revision) continue;
      written.revision = t.revision;
      Eigen::MatrixXd& dst = eq ? w.E : w.C;
      for (Index j = 0; j < n; ++j) {
        const double* from = t.matrix.col(t.full_model ? act[static_cast<std::size_t>(j)] : j).data();
        double* to = dst.col(j).data() + first;
        const double sj = w.scale[j];
        for (Index i = 0; i < m; ++i) to[i] = from[i] * sj;
      }
      for (Index i = 0; i < t.weight.size(); ++i) {
        const double sw = std::sqrt(t.weight[i]);
        if (sw != 1.0) rows.row(i) *= sw;
      }
      // Row norms after the weights.
      (eq ? w.E_norm : w.C_norm).segment(first, m) = rows.rowwise().norm();
      ++written.writes;
    }
  }
  if (w.has_bounds) {
    w.lb = p.variable_lower().cwiseQuotient(w.scale);
    w.ub = p.variable_upper().cwiseQuotient(w.scale);
  }
}

void fill_results(const Problem& p, const Settings& s, Workspace& w, Results& res) {
  const Index n = p.n();
  res.x = w.y.cwiseProduct(w.scale);
  const double y_norm = linalg::column_norm(w.y.data(), n);
  // Every row's value a . y by one product per matrix (the minimum-norm level's rows aside); a value that
  // overflowed is recomputed without overflow.
  const Index eq_end = w.levels.back().source == kNormLevel ? w.levels.back().eq_begin : w.E.rows();
  auto ey = w.Ey.head(eq_end);
  top_rows_times(w.E, eq_end, w.y, ey.data());
  top_rows_times(w.C, w.C.rows(), w.y, w.Cy.data());
  for (Index i = 0; i < eq_end; ++i) {
    if (!std::isfinite(ey[i])) ey[i] = safe_dot(w.E.row(i), w.y);
  }
  for (Index i = 0; i < w.C.rows(); ++i) {
    if (!std::isfinite(w.Cy[i])) w.Cy[i] = safe_dot(w.C.row(i), w.y);
  }
  Index active_row = 0;
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    const EffectiveLevel& e = w.levels[k];
    if (!effective_user(e)) continue;
    // Residual r (equality rows: a x - b; inequality rows: distance to [l, u]) and the level's scale
    // |A|_F |y| + |b| (with the violated bounds as b): the status is decided on r / scale, so it does not
    // depend on the units of the level. A row whose value overflowed counts as an infinite residual.
    const Index me = e.eq_rows, mi = e.in_rows;
    auto eq_residual = [&](Index i) {
      const double r = w.Ey[e.eq_begin + i] - w.f[e.eq_begin + i];
      return std::isnan(r) ? INFINITY : r;
    };
    auto in_violation = [&](Index i) {
      const Index row = e.in_begin + i;
      const double v = w.Cy[row];
      return std::isnan(v) ? INFINITY : violation(v, w.lo[row], w.up[row]);
    };
    auto row_size = [&](Index i) {
      return i < me ? row_norm(w.E.row(e.eq_begin + i), w.E_norm[e.eq_begin + i]) * y_norm
                    : row_norm(w.C.row(e.in_begin + i - me), w.C_norm[e.in_begin + i - me]) * y_norm;
    };
    auto target = [&](Index i) {
      if (i < me) return w.f[e.eq_begin + i];
      const Index row = e.in_begin + i - me;
      const double v = w.Cy[row];
      if (std::isnan(v) || violation(v, w.lo[row], w.up[row]) == 0.0) return 0.0;
      return v > w.up[row] ? w.up[row] : w.lo[row];
    };
    const double eq = norm_of(me, eq_residual), in = norm_of(mi, in_violation);
    if (w.backend != Backend::Activation) {
      for (Index i = 0; i < mi; ++i) {
        const Index row = e.in_begin + i;
        const double v = w.Cy[row], tol = s.slack_tol * (1.0 + w.C_norm[row]);
        std::int8_t a = 0;
        if (v >= w.up[row] - tol) {
          a = 1;
        } else if (v <= w.lo[row] + tol) {
          a = -1;
        }
        res.active[static_cast<std::size_t>(active_row + i)] = a;
      }
    }
    active_row += mi;
    const std::size_t l = static_cast<std::size_t>(e.source);
    NormAccumulator total;
    total.add(eq);
    total.add(in);
    const double residual = total.value(), scale = norm_of(me + mi, row_size) + norm_of(me + mi, target);
    res.level_residual[e.source] = residual;
    res.level_scale[e.source] = scale;
    // An overflowed, infinite residual is never met; an infinite scale vouches for no nonzero residual.
    const double tol = s.satisfied_tol * scale;
    if (!(in <= tol) || in == INFINITY) {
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
