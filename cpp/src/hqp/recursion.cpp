// Closed-form hierarchies on equality levels: the task-priority recursion (seed 002 eq 12-14), the
// Null-Space-based Behavioral composition (seed 000 eq 13) and seed 002's activation-function handling of
// inequality tasks (eq 17-18) on top of the recursion. Projectors are exact (or truncated-SVD): damping
// acts only on each level's step, so it never leaks into higher levels.
#include <algorithm>
#include <cmath>

#include "aeroqp/linalg/hysteresis.hpp"
#include "internal.hpp"

namespace aeroqp::hqp::detail {

namespace {

Index level_rows(const EffectiveLevel& e, Backend backend) {
  return e.eq_rows + (backend == Backend::Activation ? e.in_rows : 0);
}

double threshold(const Settings& s, const Eigen::Ref<const VectorXd>& row_norms) {
  const double scale = row_norms.size() ? row_norms.maxCoeff() : 0.0;
  return std::max(s.rank_tol * scale, s.truncation);
}

linalg::DampingSettings level_damping(const Settings& s, const EffectiveLevel& e) {
  return e.source >= 0 ? s.damping : linalg::DampingSettings{};
}

/// Copies the equality rows of every level into J / t (rows of level k from level_row_begin[k]).
void gather_equalities(Workspace& w) {
  RecursionWork& rc = w.rec;
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    const EffectiveLevel& e = w.levels[k];
    const Index b = rc.level_row_begin[k];
    rc.J.middleRows(b, e.eq_rows) = w.E.middleRows(e.eq_begin, e.eq_rows);
    rc.t.segment(b, e.eq_rows) = w.f.segment(e.eq_begin, e.eq_rows);
    rc.norms.segment(b, e.eq_rows) = w.E_norm.segment(e.eq_begin, e.eq_rows);
  }
}

/// seed 002 eq 12-14 on the rows gathered in J / t; fills zeta and each user level's damping.
void task_priority_recursion(const Settings& s, Workspace& w, Results& res) {
  RecursionWork& rc = w.rec;
  rc.zeta.setZero();     // eq 14: zeta_0 = 0
  rc.P.setIdentity();    // eq 14: P_0 = I
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    const EffectiveLevel& e = w.levels[k];
    const Index b = rc.level_row_begin[k], m = rc.level_row_begin[k + 1] - b;
    const auto Jk = rc.J.middleRows(b, m);
    auto Jbar = rc.Jbar.topRows(m);
    Jbar.noalias() = Jk * rc.P;  // eq 13: Jbar_i = J_i P_{i-1}
    linalg::DampedPseudoInverse& dls = rc.dls[k];
    const double lambda = dls.compute(Jbar, level_damping(s, e), threshold(s, rc.norms.segment(b, m)));
    auto err = rc.e.head(m);
    err = rc.t.segment(b, m);
    err.noalias() -= Jk * rc.zeta;  // xdot_i - J_i zeta_{i-1}
    dls.solve(err, rc.step);
    rc.zeta += rc.step;  // eq 12 (damped step)
    const auto V = dls.row_space_basis();
    rc.P.noalias() -= V * V.transpose();  // eq 13: P_i = P_{i-1} - Jbar^+ Jbar (exact: V_r V_r^T)
    if (e.source >= 0) res.level_damping[e.source] = lambda;
  }
}

}  // namespace

void setup_recursion(Workspace& w, Backend backend) {
  RecursionWork& rc = w.rec;
  const Index n = w.n;
  rc.level_row_begin.assign(w.levels.size() + 1, 0);
  Index rows = 0, max_rows = 1;
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    rc.level_row_begin[k] = rows;
    const Index m = level_rows(w.levels[k], backend);
    rows += m;
    max_rows = std::max(max_rows, m);
  }
  rc.level_row_begin[w.levels.size()] = rows;
  rc.J.setZero(rows, n);
  rc.t.setZero(rows);
  rc.norms.setZero(rows);
  rc.values.setZero(std::max<Index>(w.C.rows(), 1));
  rc.Jbar.setZero(max_rows, n);
  rc.P.setIdentity(n, n);
  rc.e.setZero(max_rows);
  rc.step.setZero(n);
  rc.zeta.setZero(n);
  rc.dls.clear();
  rc.dls_aug.clear();
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    rc.dls.emplace_back(rc.level_row_begin[k + 1] - rc.level_row_begin[k], n);
    if (backend == Backend::Nsb) rc.dls_aug.emplace_back(rc.level_row_begin[k + 1], n);
  }
  rc.act.assign(static_cast<std::size_t>(w.C.rows()), 0);
}

SolveStatus solve_recursion(const Settings& s, Workspace& w, Results& res) {
  gather_equalities(w);
  task_priority_recursion(s, w, res);
  w.y = w.rec.zeta;
  res.iterations = 0;
  return SolveStatus::Solved;
}

SolveStatus solve_nsb(const Settings& s, Workspace& w, Results& res) {
  RecursionWork& rc = w.rec;
  gather_equalities(w);
  // seed 000 eq 13: zeta = zeta_1 + sum_k N_{1,k-1} zeta_k, each zeta_k computed as if behaviour k acted
  // alone (eq 12, with its drift already on the right-hand side), N_{1,k} the projector onto the null
  // space of the augmented Jacobian [J_1; ...; J_k].
  rc.zeta.setZero();
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    const EffectiveLevel& e = w.levels[k];
    const Index b = rc.level_row_begin[k], m = rc.level_row_begin[k + 1] - b;
    linalg::DampedPseudoInverse& alone = rc.dls[k];
    const double lambda =
        alone.compute(rc.J.middleRows(b, m), level_damping(s, e), threshold(s, rc.norms.segment(b, m)));
    alone.solve(rc.t.segment(b, m), rc.step);
    if (k == 0) {
      rc.zeta = rc.step;
    } else {
      rc.zeta.noalias() += rc.P * rc.step;
    }
    const Index top = b + m;
    rc.dls_aug[k].compute(rc.J.topRows(top), {}, threshold(s, rc.norms.head(top)));
    rc.dls_aug[k].null_space_projector(rc.P);
    if (e.source >= 0) res.level_damping[e.source] = lambda;
  }
  w.y = rc.zeta;
  res.iterations = 0;
  return SolveStatus::Solved;
}

SolveStatus solve_activation(const Settings& s, Workspace& w, Results& res) {
  RecursionWork& rc = w.rec;
  const ActivationSettings& as = s.activation;
  const Index mc = w.C.rows();
  // seed 002 eq 18: hysteretic activation on the room left before each limit (room = bound * dt).
  for (Index i = 0; i < mc; ++i) {
    std::int8_t& a = rc.act[static_cast<std::size_t>(i)];
    a = static_cast<std::int8_t>(linalg::hysteresis_activation(a, w.up[i] * as.dt, -w.lo[i] * as.dt, as.alpha, as.delta));
  }
  gather_equalities(w);
  int recomputations = 0;
  while (true) {
    // seed 002 eq 17 for the active rows: sigma_tilde = limit - delta - sigma, target K sigma_tilde.
    for (std::size_t k = 0; k < w.levels.size(); ++k) {
      const EffectiveLevel& e = w.levels[k];
      const Index b = rc.level_row_begin[k] + e.eq_rows;
      for (Index i = 0; i < e.in_rows; ++i) {
        const Index row = e.in_begin + i;
        const std::int8_t a = rc.act[static_cast<std::size_t>(row)];
        if (a == 0) {
          rc.J.row(b + i).setZero();
          rc.t[b + i] = 0.0;
          rc.norms[b + i] = 0.0;
          continue;
        }
        rc.J.row(b + i) = w.C.row(row);
        rc.norms[b + i] = w.C_norm[row];
        const double recover =
            a > 0 ? as.gain * (w.up[row] * as.dt - as.delta) : as.gain * (w.lo[row] * as.dt + as.delta);
        // The recovery target stays inside the row's own bounds: with little room (e.g. lower = upper = 0)
        // K (room - delta) would push the row past its other bound.
        rc.t[b + i] = std::clamp(recover, w.lo[row], w.up[row]);
      }
    }
    task_priority_recursion(s, w, res);
    // Integrate one step and check: an inactive row whose limit the step would cross is activated and
    // the hierarchy recomputed.
    bool changed = false;
    if (mc > 0) rc.values.head(mc).noalias() = w.C * rc.zeta;
    for (Index i = 0; i < mc; ++i) {
      std::int8_t& a = rc.act[static_cast<std::size_t>(i)];
      if (a != 0) continue;
      const double v = rc.values[i];
      if (v > w.up[i] + s.feasibility_tol * (1.0 + std::abs(w.up[i]))) {
        a = 1;
        changed = true;
      } else if (v < w.lo[i] - s.feasibility_tol * (1.0 + std::abs(w.lo[i]))) {
        a = -1;
        changed = true;
      }
    }
    if (!changed || recomputations >= mc) break;
    ++recomputations;
  }
  w.y = rc.zeta;
  // Results: the activation states (user inequality rows after the bound rows, if any).
  Index first_user = 0;
  for (const EffectiveLevel& e : w.levels) {
    if (e.source == kBoundLevel) {
      first_user = e.in_rows;
      for (Index j = 0; j < e.in_rows; ++j) {
        res.bound_active[static_cast<std::size_t>(j)] = rc.act[static_cast<std::size_t>(e.in_begin + j)];
      }
    }
  }
  for (std::size_t i = 0; i < res.active.size(); ++i) {
    res.active[i] = rc.act[i + static_cast<std::size_t>(first_user)];
  }
  for (const EffectiveLevel& e : w.levels) {
    if (e.source >= 0) res.level_iterations[e.source] = recomputations;
  }
  res.iterations = recomputations;
  return SolveStatus::Solved;
}

}  // namespace aeroqp::hqp::detail
