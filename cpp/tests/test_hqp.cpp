// The hierarchical solvers from C++ (no Python): backends agree on small hierarchies, priorities hold,
// statuses and typed errors.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "aeroqp/errors.hpp"
#include "aeroqp/hqp/redundancy.hpp"
#include "aeroqp/hqp/solver.hpp"
#include "check.hpp"

using namespace aeroqp::hqp;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
std::mt19937 rng(11);
MatrixXd random(int m, int n) {
  std::normal_distribution<double> g;
  MatrixXd a(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = g(rng);
  return a;
}

template <typename F>
bool throws(F f) {
  try {
    f();
  } catch (const std::invalid_argument&) {
    return true;
  } catch (const std::out_of_range&) {
    return true;
  }
  return false;
}

void test_backends_agree_on_equalities() {
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 6 + trial % 4;
    Problem p(n);
    std::vector<MatrixXd> A;
    std::vector<VectorXd> b;
    for (int l = 0; l < 3; ++l) {
      p.add_level();
      A.push_back(random(2 + (trial + l) % 3, n));
      b.push_back(random(A.back().rows(), 1));
      p.add_equality(l, A.back(), b.back());
    }
    VectorXd x[4];
    const Backend backends[] = {Backend::ActiveSet, Backend::Recursion, Backend::Cascade, Backend::Nsb};
    for (int k = 0; k < 4; ++k) {
      Settings s;
      s.backend = backends[k];
      x[k] = solve(p, s).x;
    }
    CHECK((x[0] - x[1]).norm() < 1e-9);
    CHECK((x[0] - x[2]).norm() < 1e-5);
    // Level 0 is met exactly by every backend (NSB included: it only differs below).
    for (int k = 0; k < 4; ++k) CHECK((A[0] * x[k] - b[0]).norm() < 1e-8);
  }
}

void test_inequalities_and_status() {
  // Level 0: |x_i| <= 0.5; level 1: x_0 + x_1 = 3 (conflicts: best effort 1.0); level 2: x_2 >= 2 (infeasible).
  Problem p(3);
  p.add_level();
  p.add_inequality(0, MatrixXd::Identity(3, 3), VectorXd::Constant(3, -0.5), VectorXd::Constant(3, 0.5));
  p.add_level();
  MatrixXd a(1, 3);
  a << 1, 1, 0;
  p.add_equality(1, a, VectorXd::Constant(1, 3.0));
  p.add_level();
  MatrixXd c(1, 3);
  c << 0, 0, 1;
  p.add_inequality(2, c, VectorXd::Constant(1, 2.0), VectorXd::Constant(1, INFINITY));
  for (Backend b : {Backend::ActiveSet, Backend::Cascade}) {
    Settings s;
    s.backend = b;
    const Results r = solve(p, s);
    CHECK_NEAR(r.x[0], 0.5, 1e-7);
    CHECK_NEAR(r.x[1], 0.5, 1e-7);
    CHECK_NEAR(r.x[2], 0.5, 1e-7);
    CHECK(r.level_status[0] == LevelStatus::Satisfied);
    CHECK(r.level_status[1] == LevelStatus::BestEffort);
    CHECK(r.level_status[2] == LevelStatus::Infeasible);
    CHECK_NEAR(r.level_residual[1], 2.0, 1e-7);
    CHECK_NEAR(r.level_residual[2], 1.5, 1e-7);
    CHECK(r.active[0] == 1 && r.active[1] == 1 && r.active[2] == 1 && r.active[3] == -1);
  }
}

void test_errors() {
  Problem p(3);
  CHECK(throws([&] { p.add_equality(0, MatrixXd::Identity(3, 3), VectorXd::Zero(3)); }));  // no level yet
  p.add_level();
  CHECK(throws([&] { p.add_equality(0, MatrixXd::Identity(2, 2), VectorXd::Zero(2)); }));
  CHECK(throws([&] { p.add_equality(0, MatrixXd::Identity(3, 3), VectorXd::Zero(2)); }));
  CHECK(throws([&] {
    p.add_inequality(0, MatrixXd::Identity(3, 3), VectorXd::Ones(3), VectorXd::Zero(3));
  }));
  MatrixXd bad = MatrixXd::Identity(3, 3);
  bad(1, 1) = NAN;
  bool nonfinite = false;
  try {
    p.add_equality(0, bad, VectorXd::Zero(3));
  } catch (const aeroqp::NonFiniteError&) {
    nonfinite = true;
  }
  CHECK(nonfinite);
  bool empty = false;
  try {
    Solver().solve(p);  // level 0 has no task
  } catch (const aeroqp::EmptyLevelError&) {
    empty = true;
  }
  CHECK(empty);
  p.add_inequality(0, MatrixXd::Identity(3, 3), -VectorXd::Ones(3), VectorXd::Ones(3));
  Solver s;
  s.settings.backend = Backend::Recursion;
  bool bounds = false;
  try {
    s.solve(p);
  } catch (const aeroqp::BoundsError&) {
    bounds = true;
  }
  CHECK(bounds);
  CHECK(throws([] { backend_from_string("simplex"); }));
}

void test_strided_inputs_are_checked_where_they_point() {
  // The finiteness check reads strided views (every other column and row of a larger array, as numpy
  // slices arrive) at their own entries: a NaN between them is not part of the input, one on them is.
  Problem p(3);
  p.add_level();
  const TaskId id = p.add_equality(0, MatrixXd::Identity(3, 3), VectorXd::Zero(3));
  MatrixXd big = MatrixXd::Identity(6, 6);
  big(1, 1) = NAN;
  using Strided = Eigen::Map<const MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
  const Strided every_other(big.data(), 3, 3, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(12, 2));
  p.set_matrix(id, every_other);
  CHECK(p.task(id).matrix.allFinite());
  big(2, 2) = NAN;
  bool nonfinite = false;
  try {
    p.set_matrix(id, every_other);
  } catch (const aeroqp::NonFiniteError& e) {
    nonfinite = std::string(e.what()) == "A (level 0 task 0) holds NaN or Inf";
  }
  CHECK(nonfinite);
}

/// The solver kept across updates gives the x of a fresh solver with its settings on p (names the step if not).
void agrees_with_fresh(Solver& kept, const Problem& p, const char* what) {
  Solver fresh;
  fresh.settings = kept.settings;
  const VectorXd x = kept.solve(p).x;
  const VectorXd ref = fresh.solve(p).x;
  CHECK((x - ref).norm() <= 1e-12 * (1.0 + ref.norm()));
  if ((x - ref).norm() > 1e-12 * (1.0 + ref.norm())) std::printf("  a kept solver differs from a fresh one: %s\n", what);
}

void test_updates_between_solves() {
  // One solver across in-place updates (the assembly copies a task's rows again only when the task or the
  // scale changed) equals a fresh solver on the same data after each update.
  for (Backend backend : {Backend::ActiveSet, Backend::Recursion}) {
    const int n = 7;
    Problem p(n);
    const int l0 = p.add_level(), l1 = p.add_level();
    const TaskId t0 = p.add_equality(l0, random(2, n), random(2, 1).col(0));
    const TaskId t1 = p.add_equality(l1, random(3, n), random(3, 1).col(0), VectorXd::Constant(3, 2.0));
    Solver kept;
    kept.settings.backend = backend;
    kept.settings.metric = VectorXd::Constant(n, 1.0);
    auto agrees = [&](const char* what) { agrees_with_fresh(kept, p, what); };
    agrees("first solve");
    kept.settings.metric = VectorXd::LinSpaced(n, 0.5, 2.0);  // same size: no new setup, a new scale
    agrees("metric");
    p.set_weight(t1, VectorXd::LinSpaced(3, 0.5, 3.0));
    agrees("weight");
    p.set_matrix(t0, random(2, n));
    agrees("matrix");
    p.set_target(t1, random(3, 1).col(0));
    agrees("target");
    Problem copy = p;  // same structure and revisions at another address, then updated there
    copy.set_matrix(t1, random(3, n));
    Solver fresh;
    fresh.settings = kept.settings;
    const VectorXd x = kept.solve(copy).x;
    CHECK((x - fresh.solve(copy).x).norm() <= 1e-12 * (1.0 + x.norm()));
    agrees("back to the original");
  }
}

void test_selection_rows_between_solves() {
  // A task whose rows turn from selection rows (one nonzero each) into dense ones and back between solves:
  // the active set finds the unit columns of the rewritten rows again (it keeps those of unchanged tasks),
  // so one solver equals a fresh one at each step.
  const int n = 6;
  Problem p(n);
  const int l0 = p.add_level(), l1 = p.add_level(), l2 = p.add_level();
  p.add_equality(l0, random(2, n), random(2, 1).col(0));
  MatrixXd S = MatrixXd::Zero(2, n);
  S(0, 1) = 1.0;
  S(1, 4) = -2.0;
  const TaskId t1 = p.add_equality(l1, S, random(2, 1).col(0));
  p.add_equality(l2, random(1, n), random(1, 1).col(0));
  Solver kept;
  kept.settings.backend = Backend::ActiveSet;
  auto agrees = [&](const char* what) { agrees_with_fresh(kept, p, what); };
  agrees("selection rows");
  p.set_matrix(t1, random(2, n));
  agrees("dense rows");
  p.set_matrix(t1, S);
  agrees("selection rows again");
}

void test_settings_checked_at_every_solve() {
  // NaN, +inf and out-of-range settings throw BoundsError naming the field, also on a solver that has
  // solved before with good ones.
  Problem p(2);
  p.add_equality(p.add_level(), MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  Solver solver;
  solver.solve(p);
  auto refused = [&](void (*set)(Settings&), const char* message) {
    Settings good = solver.settings;
    set(solver.settings);
    bool named = false;
    try {
      solver.solve(p);
    } catch (const aeroqp::BoundsError& e) {
      named = std::string(e.what()).find(message) != std::string::npos;
    }
    solver.settings = good;
    CHECK(named);
    if (!named) std::printf("  settings not refused: %s\n", message);
  };
  refused([](Settings& s) { s.rank_tol = INFINITY; }, "settings.rank_tol must be finite and >= 0");
  refused([](Settings& s) { s.slack_tol = NAN; }, "settings.slack_tol must be finite and >= 0");
  refused([](Settings& s) { s.truncation = -1.0; }, "settings.truncation must be finite and >= 0");
  refused([](Settings& s) { s.cascade.eps_abs = 0.0; }, "settings.cascade.eps_abs must be finite and > 0");
  refused([](Settings& s) { s.activation.dt = INFINITY; }, "settings.activation.dt must be finite and > 0");
  CHECK(solver.solve(p).status == SolveStatus::Solved);
}

void test_algorithm1() {
  MatrixXd J = MatrixXd::Zero(2, 5);
  J(0, 0) = J(0, 2) = J(0, 3) = 1.0;  // vehicle DOF 0 aligned with joints 2, 3
  J(1, 1) = J(1, 4) = 0.99;
  VectorXd cost(5);
  cost << INFINITY, INFINITY, locking_cost(false, 0.9, -1, 1), locking_cost(false, 0.1, -1, 1),
      locking_cost(false, 0.0, -1, 1);
  std::vector<std::int8_t> locked(5);
  std::vector<Eigen::Index> scratch(5);
  CHECK(select_locks(J, 0.95, cost, locked, scratch) == 3);
  CHECK(!locked[0] && !locked[1] && locked[2] && locked[3] && locked[4]);
}
}  // namespace

int main() {
  test_backends_agree_on_equalities();
  test_inequalities_and_status();
  test_errors();
  test_strided_inputs_are_checked_where_they_point();
  test_updates_between_solves();
  test_selection_rows_between_solves();
  test_settings_checked_at_every_solve();
  test_algorithm1();
  return aeroqp_test::report("test_hqp");
}
