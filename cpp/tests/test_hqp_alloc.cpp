// Once sized, Solver::solve() allocates no heap memory: every backend, thousands of solves of a control
// loop whose task matrices and targets change in place every cycle (allocation counter: alloc_counter.hpp).
#include <cmath>
#include <cstdio>
#include <random>

#include "aeroqp/hqp/solver.hpp"
#include "alloc_counter.hpp"
#include "check.hpp"

using namespace aeroqp::hqp;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct Loop {
  Problem problem{8};
  TaskId limits, yaw, ee, posture;
  MatrixXd J_ee = MatrixXd::Zero(6, 8), J_posture = MatrixXd::Zero(4, 8);
  VectorXd b_ee = VectorXd::Zero(6), b_posture = VectorXd::Zero(4), lo = VectorXd::Zero(4), up = VectorXd::Zero(4);

  explicit Loop(bool inequalities) {
    MatrixXd C = MatrixXd::Zero(4, 8);
    for (int j = 0; j < 4; ++j) C(j, 4 + j) = 1.0;
    MatrixXd yaw_row = MatrixXd::Zero(1, 8);
    yaw_row(0, 3) = 1.0;
    for (int j = 0; j < 4; ++j) J_posture(j, 4 + j) = 1.0;
    problem.add_level();
    if (inequalities) {
      limits = problem.add_inequality(0, C, VectorXd::Constant(4, -0.2), VectorXd::Constant(4, 0.2));
    } else {
      limits = problem.add_equality(0, yaw_row, VectorXd::Zero(1));
    }
    problem.add_level();
    yaw = problem.add_equality(1, yaw_row, VectorXd::Zero(1));
    problem.add_level();
    ee = problem.add_equality(2, J_ee + MatrixXd::Identity(6, 8), b_ee);
    problem.add_level();
    posture = problem.add_equality(3, J_posture, b_posture);
    if (inequalities) problem.set_variable_bounds(VectorXd::Constant(8, -1.0), VectorXd::Constant(8, 1.0));
  }

  // A moving target: smooth changes of the end-effector Jacobian and of every right-hand side.
  void cycle(int k, bool inequalities) {
    const double t = 0.01 * k;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 8; ++j) J_ee(i, j) = std::sin(0.3 * i + 0.7 * j + t) + (i == j ? 1.5 : 0.0);
    for (int i = 0; i < 6; ++i) b_ee[i] = 0.5 * std::cos(t + i);
    for (int i = 0; i < 4; ++i) b_posture[i] = 0.1 * std::sin(2 * t + i);
    problem.set_matrix(ee, J_ee);
    problem.set_target(ee, b_ee);
    problem.set_target(posture, b_posture);
    if (inequalities) {
      for (int i = 0; i < 4; ++i) {
        lo[i] = -0.05 - 0.04 * std::sin(t + i);
        up[i] = 0.05 + 0.04 * std::cos(t + i);
      }
      problem.set_bounds(limits, lo, up);
    }
  }
};

long check_backend(Backend backend, bool inequalities, int solves, bool redundancy = false) {
  Loop loop(inequalities);
  Solver solver;
  solver.settings.backend = backend;
  if (backend == Backend::Recursion || backend == Backend::Nsb || backend == Backend::Activation) {
    solver.settings.damping.mode = aeroqp::linalg::DampingMode::Variable;
  }
  if (redundancy) {
    solver.settings.redundancy.enabled = true;
    solver.settings.redundancy.main_level = 2;
    loop.problem.set_vehicle_dofs({true, true, true, true, false, false, false, false});
    loop.problem.set_joint_state(VectorXd::Zero(8), VectorXd::Constant(8, -1.0), VectorXd::Constant(8, 1.0));
  }
  loop.cycle(0, inequalities);
  solver.solve(loop.problem);  // sizes the workspace
  long active_cycles = 0;
  const long before = aeroqp_test::allocations();
  for (int k = 1; k <= solves; ++k) {
    loop.cycle(k, inequalities);
    const Results& r = solver.solve(loop.problem);
    for (auto a : r.active) active_cycles += a != 0;
  }
  const long allocated = aeroqp_test::allocations() - before;
  std::printf("  %-10s %-12s %5d solves: %ld allocations, %ld active inequality rows seen\n", to_string(backend),
              inequalities ? "inequality" : "equality", solves, allocated, active_cycles);
  // The reference cascade goes through proxqp's update(), which copies vectors through temporaries.
  if (backend != Backend::Cascade) CHECK(allocated == 0);
  CHECK(solver.results().x.allFinite());
  if (inequalities && backend != Backend::Activation) CHECK(active_cycles > 0);
  return allocated;
}

// A 40-variable hierarchy whose joint limits keep most rows active: the active set's paths for large
// working sets (column updates of its QR, drops, the objective reflected through the working-set null
// space, selection rows, the row-rotation null-space update, the elimination of the variables its bounds
// and joint limits fix) stay allocation-free as well.
void check_large_active_set(int solves) {
  const int n = 40, arm = n - 4;
  Problem p(n);
  MatrixXd S = MatrixXd::Zero(arm, n), J = MatrixXd::Zero(6, n);
  for (int j = 0; j < arm; ++j) S(j, 4 + j) = 1.0;
  p.add_level();
  const TaskId limits = p.add_inequality(0, S, VectorXd::Constant(arm, -0.1), VectorXd::Constant(arm, 0.1));
  p.add_level();
  const TaskId ee = p.add_equality(1, MatrixXd::Identity(6, n), VectorXd::Zero(6));
  p.add_level();
  const TaskId posture = p.add_equality(2, S, VectorXd::Zero(arm));
  p.set_variable_bounds(VectorXd::Constant(n, -1.0), VectorXd::Constant(n, 1.0));
  VectorXd lo(arm), up(arm), b_ee(6), b_posture(arm);
  auto cycle = [&](int k) {
    const double t = 0.01 * k;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < n; ++j) J(i, j) = std::sin(0.37 * (i + 1) * (j + 1) + 0.3 * t) + (i == j ? 1.5 : 0.0);
    for (int i = 0; i < 6; ++i) b_ee[i] = 0.8 * std::sin(t + 0.5 * i);
    for (int i = 0; i < arm; ++i) {
      b_posture[i] = 0.2 * std::cos(0.5 * t + i);
      lo[i] = -0.05 - 0.04 * std::sin(t + i);
      up[i] = 0.05 + 0.04 * std::cos(t + i);
    }
    p.set_matrix(ee, J);
    p.set_target(ee, b_ee);
    p.set_target(posture, b_posture);
    p.set_bounds(limits, lo, up);
  };
  Solver solver;
  solver.settings.backend = Backend::ActiveSet;
  cycle(0);
  solver.solve(p);
  long active = 0;
  const long before = aeroqp_test::allocations();
  for (int k = 1; k <= solves; ++k) {
    cycle(k);
    const Results& r = solver.solve(p);
    for (auto a : r.active) active += a != 0;
    CHECK(r.status == SolveStatus::Solved);
  }
  const long allocated = aeroqp_test::allocations() - before;
  std::printf("  active_set 40 variables %5d solves: %ld allocations, %ld active inequality rows seen\n", solves,
              allocated, active);
  CHECK(allocated == 0);
  CHECK(active > solves * arm / 2);
}

}  // namespace

int main() {
#if AEROQP_ALLOC_COUNTING
  check_backend(Backend::ActiveSet, false, 5000);
  check_backend(Backend::ActiveSet, true, 5000);
  check_backend(Backend::ActiveSet, true, 2000, true);
  check_large_active_set(500);
  check_backend(Backend::Recursion, false, 5000);
  check_backend(Backend::Nsb, false, 5000);
  check_backend(Backend::Activation, true, 3000);
  check_backend(Backend::Recursion, false, 2000, true);
  // proxqp: only the vector copies of its update() remain (g, b, l, u of each of the 5 levels).
  CHECK(check_backend(Backend::Cascade, true, 1000) <= 1000L * 5 * 4);
#else
  std::printf("allocation counting unavailable under AddressSanitizer: nothing checked\n");
#endif
  return aeroqp_test::report("test_hqp_alloc");
}
