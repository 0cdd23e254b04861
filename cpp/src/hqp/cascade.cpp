// The reference backend: the lexicographic cascade with one proxsuite dense proxqp per level. Level k,
// over z = (y, v) with v the slacks of its inequality rows:
//   min 1/2 |E_k y - f_k|^2 + 1/2 |v|^2 (+ lambda^2/2 |y - y_{k-1}|^2)
//   s.t. E_j y = E_j y_{k-1} (j < k: higher equality rows frozen at their optimal values),
//        higher inequality rows inside their bounds, or frozen at their value when their optimal slack
//        was non-zero, variable bounds, and l_k <= C_k y - v <= u_k.
// Each level keeps its proxqp object, warm-started from the previous control cycle's solution.
// proxqp's update() copies the new vectors through temporaries: this backend allocates a few small vectors
// per level and cycle (the other backends allocate nothing once sized).
// This is the only translation unit that includes proxsuite (it compiles slowly).
#include <proxsuite/proxqp/dense/dense.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "internal.hpp"

namespace aeroqp::hqp {

namespace pq = proxsuite::proxqp;

namespace {
constexpr double kBig = 1e20;  // proxqp's infinity
double clip(double v) { return std::clamp(v, -kBig, kBig); }

/// The divisor of a set of rows that brings the largest row norm to 1, as two factors (v / peak / norm), so
/// that it exists for any finite rows: peak = the largest |entry|, norm = the largest norm of the rows / peak.
/// (The plain row norm overflows from entries ~1e154 on, its square first; with entries near DBL_MAX it is
/// +inf even when the scaled rows are well defined.) Zero or non-finite rows: the divisor 1.
struct Divisor {
  double peak = 1.0, norm = 1.0;
  double of(double v) const { return v / peak / norm; }
  template <typename Rows>
  auto of(const Rows& rows) const {
    return rows / peak / norm;
  }
};

/// The divisor of the union of two blocks of rows over the same columns (either may be empty).
template <typename A, typename B>
Divisor divisor(const A& a, const B& b) {
  double peak = 0.0;
  if (a.size() > 0) peak = a.cwiseAbs().maxCoeff();
  if (b.size() > 0) peak = std::max(peak, b.cwiseAbs().maxCoeff());
  if (!(peak > 0.0) || !std::isfinite(peak)) return {};
  double norm = 0.0;
  if (a.rows() > 0) norm = (a / peak).rowwise().norm().maxCoeff();
  if (b.rows() > 0) norm = std::max(norm, (b / peak).rowwise().norm().maxCoeff());
  return {peak, norm};
}

template <typename Row>
Divisor divisor(const Row& row) {
  return divisor(row, row.topRows(0));
}
}  // namespace

struct CascadeLevel {
  CascadeLevel(Index n, Index n_obj, Index dim, Index n_eq, Index n_in) : qp(dim, n_eq, n_in) {
    E.setZero(n_obj, n);
    f.setZero(n_obj);
    H.setZero(dim, dim);
    g.setZero(dim);
    A.setZero(n_eq, dim);
    b.setZero(n_eq);
    C.setZero(n_in, dim);
    l.setZero(n_in);
    u.setZero(n_in);
  }
  pq::dense::QP<double> qp;
  // proxqp takes row-major matrices: stored that way, they pass without a conversion.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H, A, C;
  Eigen::VectorXd g, b, l, u;
  Eigen::MatrixXd E;  // the level's objective rows and targets, divided by the level's divisor
  Eigen::VectorXd f;
  bool initialized = false;
};

struct CascadeState {
  std::vector<std::unique_ptr<CascadeLevel>> levels;
  std::vector<std::int8_t> frozen;  // per row of C: 1 when frozen at its value by its own level
};

Workspace::Workspace() = default;
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

namespace detail {

namespace {
/// Freezes the level's inequality rows whose slack at y is non-zero (at their value, for the lower levels).
void freeze_violated_rows(const Settings& s, const Workspace& w, CascadeState& cs, const EffectiveLevel& e) {
  for (Index i = 0; i < e.in_rows; ++i) {
    const Index r = e.in_begin + i;
    const double v = w.C.row(r).dot(w.y);
    const double viol = v > w.up[r] ? v - w.up[r] : (v < w.lo[r] ? w.lo[r] - v : 0.0);
    const double bnd = v > w.up[r] ? w.up[r] : w.lo[r];
    cs.frozen[static_cast<std::size_t>(r)] = viol > s.slack_tol * (1.0 + std::abs(bnd)) ? 1 : 0;
  }
}
}  // namespace

void setup_cascade(Workspace& w) {
  auto state = std::make_unique<CascadeState>();
  const Index n = w.n;
  Index eq_above = 0, in_above = 0;
  for (const EffectiveLevel& e : w.levels) {
    const Index dim = n + e.in_rows;
    const Index n_in = (w.has_bounds ? n : 0) + in_above + e.in_rows;
    state->levels.push_back(std::make_unique<CascadeLevel>(n, e.eq_rows, dim, eq_above, n_in));
    eq_above += e.eq_rows;
    in_above += e.in_rows;
  }
  state->frozen.assign(static_cast<std::size_t>(w.C.rows()), 0);
  w.cascade = std::move(state);
}

SolveStatus solve_cascade(const Settings& s, Workspace& w, Results& res) {
  CascadeState& cs = *w.cascade;
  const Index n = w.n;
  w.y.setZero();
  if (w.has_bounds) w.y = w.y.cwiseMax(w.lb).cwiseMin(w.ub);
  SolveStatus status = SolveStatus::Solved;
  res.iterations = 0;
  for (std::size_t k = 0; k < w.levels.size(); ++k) {
    const EffectiveLevel& e = w.levels[k];
    CascadeLevel& L = *cs.levels[k];
    const Index mi = e.in_rows;
    const auto Ek = w.E.middleRows(e.eq_begin, e.eq_rows);
    const double lambda =
        (e.source >= 0 && s.damping.mode == linalg::DampingMode::Constant) ? s.damping.lambda : 0.0;
    const auto Ck = w.C.middleRows(e.in_begin, mi);
    // proxqp's tolerances are absolute: the level's objective is divided by sigma^2 (sigma its largest row
    // norm; the minimiser does not change) and every constraint row brought to unit norm (the feasible set
    // does not change), so that levels of scale 1e-8 are solved as accurately as levels of scale 1. The
    // divisors are taken in two factors: rows near DBL_MAX (norm +inf) are scaled like any other (found by
    // `make fuzz`: left unscaled, proxqp ran to its iteration cap, 0.5 s per solve).
    const Divisor sigma = divisor(Ek, Ck);
    const double damping = sigma.of(lambda);
    L.E = sigma.of(Ek);
    L.f = sigma.of(w.f.segment(e.eq_begin, e.eq_rows));
    L.H.topLeftCorner(n, n).noalias() = L.E.transpose() * L.E;
    L.H.topLeftCorner(n, n).diagonal().array() += damping * damping;
    L.H.bottomRightCorner(mi, mi).setIdentity();
    L.g.head(n).noalias() = -1.0 * (L.E.transpose() * L.f);  // (a scalar times a product: no temporary)
    L.g.head(n) -= (damping * damping) * w.y;
    // A scaled target beyond proxqp's infinity (the level's minimiser is at least as far) cannot be resolved
    // by its absolute tolerance: the level is skipped, as one with a bound there is (below). Found by `make
    // fuzz`: rows ~1e-14 with targets ~4.6e18 put level 0's minimiser at 4e31, where the unit-scaled rows of
    // level 1 had values ~1e26 that their clipped infinite bounds (1e20) cut off: proxqp ran to its cap on
    // level 1 (47000 iterations, 1 s).
    bool beyond_range = L.f.size() > 0 && L.f.cwiseAbs().maxCoeff() > kBig;
    // Higher levels: equality rows frozen at their current (optimal) values.
    const Index n_eq = L.A.rows();
    for (Index i = 0; i < n_eq; ++i) {
      L.A.row(i).head(n) = divisor(w.E.row(i)).of(w.E.row(i));
      L.b[i] = L.A.row(i).head(n).dot(w.y);
    }
    Index row = 0;
    if (w.has_bounds) {
      L.C.block(0, 0, n, n).setIdentity();
      for (Index j = 0; j < n; ++j) {
        L.l[j] = clip(w.lb[j]);
        L.u[j] = clip(w.ub[j]);
      }
      row = n;
    }
    for (Index i = 0; i < e.in_begin; ++i, ++row) {
      const Divisor r = divisor(w.C.row(i));
      L.C.row(row).head(n) = r.of(w.C.row(i));
      if (cs.frozen[static_cast<std::size_t>(i)]) {
        L.l[row] = L.u[row] = L.C.row(row).head(n).dot(w.y);
      } else {
        L.l[row] = clip(r.of(w.lo[i]));
        L.u[row] = clip(r.of(w.up[i]));
      }
    }
    for (Index i = 0; i < mi; ++i, ++row) {  // slack v / sigma: the level's rows scaled by 1 / sigma
      L.C.row(row).head(n) = sigma.of(Ck.row(i));
      L.C(row, n + i) = -1.0;
      const double lo = sigma.of(w.lo[e.in_begin + i]), up = sigma.of(w.up[e.in_begin + i]);
      beyond_range = beyond_range || lo > kBig || up < -kBig;  // a bound beyond proxqp's infinity
      L.l[row] = clip(lo);
      L.u[row] = clip(up);
    }
    L.qp.settings.eps_abs = s.cascade.eps_abs;
    L.qp.settings.eps_rel = 0.0;
    L.qp.settings.check_duality_gap = true;
    L.qp.settings.eps_duality_gap_abs = s.cascade.eps_abs;
    L.qp.settings.eps_duality_gap_rel = 0.0;
    L.qp.settings.max_iter = s.cascade.max_iter;
    L.qp.settings.max_iter_in = s.cascade.max_iter_in;
    L.qp.settings.verbose = false;
    // Every level is feasible by construction (the previous level's solution satisfies its constraints);
    // the frozen rows make the constraint matrices rank-deficient, which proxqp's infeasibility test
    // misreads: turn that test off.
    L.qp.settings.eps_primal_inf = 1e-30;
    L.qp.settings.eps_dual_inf = 1e-30;
    L.qp.settings.initial_guess = s.warm_start ? pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT
                                               : pq::InitialGuessStatus::NO_INITIAL_GUESS;
    // Data that overflowed at assembly (e.g. a target near DBL_MAX times a weight's sqrt): proxqp would
    // spin to its iteration cap on Inf / NaN; the level is skipped (y unchanged) and reported. So is a level
    // with a row whose scaled lower bound is above proxqp's infinity (or upper bound below minus it): clipped,
    // it becomes a slack of ~1e20 that proxqp's absolute tolerance cannot resolve (found by `make fuzz`: a
    // lower bound of 9.5e307 on rows of norm ~1e6, proxqp to its cap, 0.5 s).
    if (beyond_range || !L.H.allFinite() || !L.g.allFinite() || !L.A.allFinite() || !L.b.allFinite() || !L.C.allFinite()) {
      status = SolveStatus::NumericalFailure;
      if (e.source >= 0) {
        res.level_iterations[e.source] = 0;
        res.level_damping[e.source] = lambda;
      }
      // Its rows that y violates are frozen too, else the lower levels inherit them as hard constraints
      // (contradictory ones: proxqp ran to its cap on each lower level, found by `make fuzz`).
      freeze_violated_rows(s, w, cs, e);
      continue;
    }
    if (!L.initialized) {
      L.qp.init(L.H, L.g, L.A, L.b, L.C, L.l, L.u);
      L.initialized = true;
    } else {
      L.qp.update(L.H, L.g, L.A, L.b, L.C, L.l, L.u, true);
    }
    L.qp.solve();
    const auto st = L.qp.results.info.status;
    if (st == pq::QPSolverOutput::PROXQP_MAX_ITER_REACHED) {
      status = SolveStatus::MaxIterations;
    } else if (st != pq::QPSolverOutput::PROXQP_SOLVED) {
      status = SolveStatus::NumericalFailure;
    }
    // Only a converged level moves y: an unconverged proxqp iterate may leave the variable bounds and the
    // higher levels' rows (found by the fuzz campaign), so y stays the last feasible point (status reported).
    if (st == pq::QPSolverOutput::PROXQP_SOLVED && L.qp.results.x.head(n).allFinite()) w.y = L.qp.results.x.head(n);
    freeze_violated_rows(s, w, cs, e);
    const int it = static_cast<int>(L.qp.results.info.iter);
    if (e.source >= 0) {
      res.level_iterations[e.source] = it;
      res.level_damping[e.source] = lambda;
    }
    res.iterations += it;
  }
  return status;
}

}  // namespace detail
}  // namespace aeroqp::hqp
