#include "aeroqp/hqp/conflicts.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

namespace aeroqp::hqp {

namespace {

/// Row i of a task over the decision variables and the shift J_u zeta_u_dot of its targets (seed 000 eq 12).
struct ReducedRow {
  Eigen::VectorXd a;
  double shift = 0.0;
};

ReducedRow reduced_row(const Problem& p, const Task& t, Index i) {
  ReducedRow out;
  if (!t.full_model) {
    out.a = t.matrix.row(i).transpose();
    return out;
  }
  out.a.resize(p.n());
  for (std::size_t c = 0; c < p.actuated().size(); ++c) out.a[static_cast<Index>(c)] = t.matrix(i, p.actuated()[c]);
  for (std::size_t c = 0; c < p.unactuated().size(); ++c) {
    out.shift += t.matrix(i, p.unactuated()[c]) * p.unactuated_velocity()[static_cast<Index>(c)];
  }
  return out;
}

/// Signed violation of a row with value v = a x: v - b (equality), v - u above u, v - l below l, else 0.
double violation(const Task& t, Index i, double v, double shift) {
  if (t.kind == TaskKind::Equality) return v - (t.lower[i] - shift);
  if (v > t.upper[i] - shift) return v - (t.upper[i] - shift);
  if (v < t.lower[i] - shift) return v - (t.lower[i] - shift);
  return 0.0;
}

double row_tol(const Eigen::VectorXd& a, const Eigen::VectorXd& x, double target) {
  return 1e-9 * (1.0 + a.cwiseAbs().dot(x.cwiseAbs()) + std::abs(target));
}

/// An inequality row at (or beyond) one of its bounds.
bool tight(const Task& t, Index i, const ReducedRow& row, const Eigen::VectorXd& x) {
  const double v = row.a.dot(x);
  const double lo = t.lower[i] - row.shift, up = t.upper[i] - row.shift;
  return v >= up - row_tol(row.a, x, up) || v <= lo + row_tol(row.a, x, lo);
}

bool by_magnitude(const RowRef& l, const RowRef& r) { return std::abs(l.value) > std::abs(r.value); }

/// True when rows a_i x = t_i cannot all hold, whatever x (least-squares residual above rounding).
bool contradictory(const std::vector<Eigen::VectorXd>& rows, const std::vector<double>& wanted) {
  Eigen::MatrixXd A(static_cast<Index>(rows.size()), rows.front().size());
  Eigen::VectorXd t(A.rows());
  for (Index i = 0; i < A.rows(); ++i) {
    A.row(i) = rows[static_cast<std::size_t>(i)].transpose();
    t[i] = wanted[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd y = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(A).solve(t);
  return (A * y - t).norm() > 1e-9 * (1.0 + t.norm() + A.cwiseAbs().maxCoeff() * y.norm());
}

/// Multipliers lambda with C_T lambda = -g using as few rows as possible: the minimum-norm solution spreads
/// over redundant rows (x0 frozen twice, x0 + x1 frozen too...), so it is refined by iteratively reweighted
/// minimum-norm solves (FOCUSS: weights |lambda_b|), which converge to a sparse, lowest-l1 balance.
Eigen::VectorXd sparse_multipliers(const Eigen::MatrixXd& C_T, const Eigen::VectorXd& g) {
  Eigen::VectorXd lambda = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(C_T).solve(-g);
  for (int it = 0; it < 50; ++it) {
    const double floor = 1e-12 * lambda.cwiseAbs().maxCoeff();
    const Eigen::VectorXd d = lambda.cwiseAbs().array() + floor;
    const Eigen::MatrixXd M = C_T * d.asDiagonal() * C_T.transpose();
    const Eigen::VectorXd y = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(M).solve(-g);
    const Eigen::VectorXd next = d.asDiagonal() * (C_T.transpose() * y);
    const bool converged = (next - lambda).norm() <= 1e-12 * (1.0 + lambda.norm());
    lambda = next;
    if (converged) break;
  }
  return lambda;
}

}  // namespace

std::vector<LevelConflict> explain_conflicts(const Problem& p, const Results& results, double tol) {
  std::vector<LevelConflict> out;
  const Eigen::VectorXd& x = results.x;
  const int levels = std::min<int>(p.num_levels(), static_cast<int>(results.level_status.size()));
  for (int k = 0; k < levels; ++k) {
    if (results.level_status[k] == LevelStatus::Satisfied) continue;
    LevelConflict conflict;
    conflict.level = k;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p.n());
    double scale = 0.0;  // sum of |w r a|: how large g would be without cancellation
    std::vector<Eigen::VectorXd> violated_rows;
    std::vector<double> wanted;  // the value each violated row asks for (its target or its violated bound)
    std::vector<RowRef> own_candidates;
    std::vector<Eigen::VectorXd> own_normals;
    const Level& level = p.level(k);
    for (int ti = 0; ti < static_cast<int>(level.tasks.size()); ++ti) {
      const Task& t = level.tasks[ti];
      for (Index i = 0; i < t.rows(); ++i) {
        const ReducedRow row = reduced_row(p, t, i);
        const double v = row.a.dot(x);
        const double r = violation(t, i, v, row.shift);
        const double w = t.kind == TaskKind::Equality && t.weight.size() ? t.weight[i] : 1.0;
        if (w == 0.0) continue;
        if (std::abs(r) <= row_tol(row.a, x, t.lower[i])) {
          // A satisfied inequality row of this level exactly at a bound constrains the level's optimum too.
          if (t.kind == TaskKind::Inequality && tight(t, i, row, x)) {
            own_candidates.push_back({k, ti, i, 0.0});
            own_normals.push_back(row.a);
          }
          continue;
        }
        conflict.violated.push_back({k, ti, i, r});
        g += w * r * row.a;
        scale += std::abs(w * r) * row.a.norm();
        violated_rows.push_back(row.a);
        wanted.push_back(v - r);
      }
    }
    if (conflict.violated.empty()) continue;
    // Rows frozen by the higher levels and the active variable bounds: the candidates to balance g.
    std::vector<RowRef> candidates;
    std::vector<Eigen::VectorXd> normals;
    for (int j = 0; j < k; ++j) {
      const Level& above = p.level(j);
      for (int ti = 0; ti < static_cast<int>(above.tasks.size()); ++ti) {
        const Task& t = above.tasks[ti];
        for (Index i = 0; i < t.rows(); ++i) {
          ReducedRow row = reduced_row(p, t, i);
          if (t.kind == TaskKind::Equality) {
            if (t.weight.size() && t.weight[i] == 0.0) continue;
          } else if (!tight(t, i, row, x)) {
            continue;
          }
          candidates.push_back({j, ti, i, 0.0});
          normals.push_back(std::move(row.a));
        }
      }
    }
    candidates.insert(candidates.end(), own_candidates.begin(), own_candidates.end());
    normals.insert(normals.end(), own_normals.begin(), own_normals.end());
    if (p.has_variable_bounds()) {
      for (Index i = 0; i < p.n(); ++i) {
        const double lo = p.variable_lower()[i], up = p.variable_upper()[i];
        const double t = 1e-9 * (1.0 + std::abs(x[i]));
        if (x[i] >= up - t || x[i] <= lo + t) {
          candidates.push_back({-1, -1, i, 0.0});
          normals.push_back(Eigen::VectorXd::Unit(p.n(), i));
        }
      }
    }
    conflict.internal = contradictory(violated_rows, wanted);
    const double g_norm = g.norm();
    if (g_norm > 1e-9 * scale && !candidates.empty()) {
      Eigen::MatrixXd C_T(p.n(), static_cast<Index>(candidates.size()));
      for (std::size_t b = 0; b < candidates.size(); ++b) C_T.col(static_cast<Index>(b)) = normals[b];
      const Eigen::VectorXd lambda = sparse_multipliers(C_T, g);
      for (std::size_t b = 0; b < candidates.size(); ++b) {
        const double share = std::abs(lambda[static_cast<Index>(b)]) * normals[b].norm() / g_norm;
        if (share > tol) {
          candidates[b].value = lambda[static_cast<Index>(b)];
          conflict.blocking.push_back(candidates[b]);
        }
      }
    }
    for (const RowRef& b : conflict.blocking) conflict.internal = conflict.internal || b.level == k;
    std::sort(conflict.violated.begin(), conflict.violated.end(), by_magnitude);
    std::sort(conflict.blocking.begin(), conflict.blocking.end(), by_magnitude);
    out.push_back(std::move(conflict));
  }
  return out;
}

}  // namespace aeroqp::hqp
