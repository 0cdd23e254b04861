// Hierarchical-solver microbenchmark: one Solver::solve() per control cycle of a moving-target sequence
// (task matrices and targets updated in place, warm start on), timed one solve at a time after warm-up.
// Problems: an 8-DOF 4-level UVMS-like hierarchy (equality-only, and with joint-limit inequalities kept
// active by narrow limits), the same shape at 50 DOF, and a scaling sweep n = 8..64 with 1-8 levels.
// Prints one JSON array to stdout: per problem and backend, median / p99 in ns and mean iterations.
//
// usage: bench_hqp [--solves N] [--quick] [--only PREFIX] [--backend NAME]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "aeroqp/hqp/solver.hpp"

using namespace aeroqp::hqp;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

/// A hierarchy plus the in-place update that moves it to cycle k.
struct Bench {
  std::string name;
  Problem problem;
  std::function<void(Problem&, int)> cycle;
  bool has_inequalities = false;
};

/// Smooth, well-conditioned pseudo-Jacobian (rows x n) at time t: a fixed dense part plus a slow rotation.
MatrixXd moving_jacobian(int rows, int n, double t, int salt) {
  MatrixXd J(rows, n);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < n; ++j) J(i, j) = std::sin(0.37 * (i + 1) * (j + 1) + salt + 0.3 * t) + (i == j ? 1.5 : 0.0);
  return J;
}

MatrixXd selection(int n, int first, int count) {
  MatrixXd S = MatrixXd::Zero(count, n);
  for (int i = 0; i < count; ++i) S(i, first + i) = 1.0;
  return S;
}

/// n variables = 4 vehicle DOF (x, y, z, yaw) + n - 4 arm joints; levels: [joint limits], yaw, 6-D end
/// effector, arm posture (with_limits), or yaw, end effector, posture, vehicle position (equality-only).
Bench uvms(int n, bool with_limits) {
  Bench b{(with_limits ? "uvms_ineq_" : "uvms_eq_") + std::to_string(n), Problem(n), {}, with_limits};
  Problem& p = b.problem;
  const int arm = n - 4;
  if (with_limits) {
    p.add_level();
    p.add_inequality(0, selection(n, 4, arm), VectorXd::Constant(arm, -0.1), VectorXd::Constant(arm, 0.1));
    p.set_variable_bounds(VectorXd::Constant(n, -1.0), VectorXd::Constant(n, 1.0));
  }
  const int l_yaw = p.add_level();
  p.add_equality(l_yaw, selection(n, 3, 1), VectorXd::Zero(1));
  const int l_ee = p.add_level();
  p.add_equality(l_ee, moving_jacobian(6, n, 0.0, 1), VectorXd::Zero(6));
  const int l_post = p.add_level();
  p.add_equality(l_post, selection(n, 4, arm), VectorXd::Zero(arm));
  if (!with_limits) {
    const int l_pos = p.add_level();
    p.add_equality(l_pos, selection(n, 0, 3), VectorXd::Zero(3));
  }
  b.cycle = [n, arm, with_limits, l_ee, l_post](Problem& q, int k) {
    const double t = 0.01 * k;
    q.set_matrix({l_ee, 0}, moving_jacobian(6, n, t, 1));
    VectorXd ee(6), post(arm);
    for (int i = 0; i < 6; ++i) ee[i] = 0.8 * std::sin(t + 0.5 * i);
    for (int i = 0; i < arm; ++i) post[i] = 0.2 * std::cos(0.5 * t + i);
    q.set_target({l_ee, 0}, ee);
    q.set_target({l_post, 0}, post);
    if (with_limits) {
      VectorXd lo(arm), up(arm);
      for (int i = 0; i < arm; ++i) {
        lo[i] = -0.05 - 0.04 * std::sin(t + i);
        up[i] = 0.05 + 0.04 * std::cos(t + i);
      }
      q.set_bounds({0, 0}, lo, up);
    }
  };
  return b;
}

/// Scaling sweep: `levels` levels over n variables, each with n / (2 levels) equality rows and as many
/// inequality rows (narrow bounds: about half of them active), plus variable bounds.
Bench sweep(int n, int levels) {
  Bench b{"sweep_n" + std::to_string(n) + "_l" + std::to_string(levels), Problem(n), {}, true};
  const int m = std::max(1, n / (2 * levels));
  for (int l = 0; l < levels; ++l) {
    b.problem.add_level();
    b.problem.add_inequality(l, moving_jacobian(m, n, 0.0, 10 + l), VectorXd::Constant(m, -0.2),
                             VectorXd::Constant(m, 0.2));
    b.problem.add_equality(l, moving_jacobian(m, n, 0.0, 30 + l), VectorXd::Zero(m));
  }
  b.problem.set_variable_bounds(VectorXd::Constant(n, -1.0), VectorXd::Constant(n, 1.0));
  b.cycle = [n, levels, m](Problem& q, int k) {
    const double t = 0.01 * k;
    for (int l = 0; l < levels; ++l) {
      q.set_matrix({l, 1}, moving_jacobian(m, n, t, 30 + l));
      VectorXd target(m);
      for (int i = 0; i < m; ++i) target[i] = std::sin(t + i + l);
      q.set_target({l, 1}, target);
    }
  };
  return b;
}

struct Timing {
  double median_ns, p99_ns, mean_iterations, active_fraction;
};

Timing run(Bench& b, Backend backend, int solves) {
  Solver solver;
  solver.settings.backend = backend;
  const int warmup = std::max(50, solves / 10);
  std::vector<double> ns;
  ns.reserve(static_cast<std::size_t>(solves));
  double iterations = 0.0, active = 0.0, rows = 0.0;
  for (int k = 0; k < warmup + solves; ++k) {
    b.cycle(b.problem, k);
    const auto t0 = std::chrono::steady_clock::now();
    const Results& r = solver.solve(b.problem);
    const auto t1 = std::chrono::steady_clock::now();
    if (k < warmup) continue;
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    iterations += r.iterations;
    for (auto a : r.active) active += a != 0;
    rows += static_cast<double>(r.active.size());
  }
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) { return ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]; };
  return {at(0.5), at(0.99), iterations / solves, rows > 0 ? active / rows : 0.0};
}

}  // namespace

int main(int argc, char** argv) {
  int solves = 20000;
  bool quick = false;
  std::string only, only_backend;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--solves" && i + 1 < argc) solves = std::stoi(argv[++i]);
    if (a == "--quick") quick = true;
    if (a == "--only" && i + 1 < argc) only = argv[++i];
    if (a == "--backend" && i + 1 < argc) only_backend = argv[++i];
  }
  std::vector<Bench> benches;
  benches.push_back(uvms(8, false));
  benches.push_back(uvms(8, true));
  benches.push_back(uvms(50, true));
  for (int n : {8, 16, 32, 64})
    for (int l : {1, 2, 4, 8}) benches.push_back(sweep(n, l));
  std::printf("[");
  bool first = true;
  for (Bench& b : benches) {
    if (b.name.rfind(only, 0) != 0) continue;
    std::vector<Backend> backends{Backend::ActiveSet};
    const bool headline = b.name.rfind("uvms", 0) == 0;
    if (!b.has_inequalities) {
      backends.push_back(Backend::Recursion);
      backends.push_back(Backend::Nsb);
    } else if (headline) {
      backends.push_back(Backend::Activation);
    }
    if (headline && !quick) backends.push_back(Backend::Cascade);
    for (Backend backend : backends) {
      if (!only_backend.empty() && only_backend != to_string(backend)) continue;
      const int count = backend == Backend::Cascade ? std::max(200, solves / 20) : (headline ? solves : solves / 10);
      const Timing t = run(b, backend, quick ? std::max(100, count / 20) : count);
      std::printf("%s\n {\"problem\": \"%s\", \"backend\": \"%s\", \"n\": %ld, \"levels\": %d, \"median_ns\": %.1f, "
                  "\"p99_ns\": %.1f, \"mean_iterations\": %.2f, \"active_fraction\": %.3f}",
                  first ? "" : ",", b.name.c_str(), to_string(backend), static_cast<long>(b.problem.n()),
                  b.problem.num_levels(), t.median_ns, t.p99_ns, t.mean_iterations, t.active_fraction);
      std::fflush(stdout);
      first = false;
    }
  }
  std::printf("\n]\n");
  return 0;
}
