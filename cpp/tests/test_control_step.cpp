// Control step: its solution equals an hqp::Problem built by hand from the same tasks (actuated columns,
// J_u zeta_u_dot on the right-hand side, limit bounds), closed-loop convergence of the end effector, position
// and velocity limits respected in a limit-active loop, update_actuated against update, typed errors, and zero
// heap allocations per step once sized (allocation counter: alloc_counter.hpp).
#include <cmath>
#include <cstdio>
#include <memory>

#include "aeroqp/control/control_step.hpp"
#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/limits.hpp"
#include "alloc_counter.hpp"
#include "check.hpp"

using namespace aeroqp;
using Eigen::MatrixXd;
using Eigen::Matrix4d;
using Eigen::VectorXd;
using Twist = Eigen::Matrix<double, 6, 1>;

namespace {

// A vehicle (x, y, z, yaw actuated) with a 4-DOF arm below it: 8 actuated DOF, pitch and roll passive.
std::shared_ptr<const kinematics::Model> uvms() {
  MatrixXd dh(4, 4);
  dh << 0.1, -M_PI / 2, 0.0, 0.0,  //
      0.45, 0.0, 0.0, 0.0,         //
      0.35, 0.0, 0.0, 0.0,         //
      0.0, M_PI / 2, 0.15, 0.0;
  kinematics::DHOptions o;
  o.T_vehicle_base(2, 3) = -0.3;
  o.lower = VectorXd::Constant(4, -2.0);
  o.upper = VectorXd::Constant(4, 2.0);
  o.velocity_limit = VectorXd::Constant(4, 1.0);
  return std::make_shared<const kinematics::Model>(kinematics::from_dh(dh, o));
}

VectorXd start(const kinematics::Model& m) {
  VectorXd zeta = VectorXd::Zero(m.n_dof());
  zeta.tail(4) << 0.2, 0.6, -0.9, 0.1;
  zeta[4] = 0.03;   // pitch
  zeta[5] = -0.02;  // roll
  return zeta;
}

// A target that moves smoothly about the start pose (position m, rotation rad).
Matrix4d moving_target(const Matrix4d& T0, double t) {
  Matrix4d T = T0;
  T.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(0.2 * std::sin(0.7 * t), Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(0.15 * std::sin(0.4 * t), Eigen::Vector3d::UnitZ())).toRotationMatrix() *
      T0.topLeftCorner<3, 3>();
  T.topRightCorner<3, 1>() += Eigen::Vector3d(0.1 * std::sin(0.5 * t), 0.08 * std::sin(t), 0.04 * std::cos(0.3 * t));
  return T;
}

struct Fixture {
  std::shared_ptr<const kinematics::Model> model = uvms();
  control::ControlStep step{model};
  tasks::EndEffectorConfiguration* ee = nullptr;
  tasks::VehicleYaw* yaw = nullptr;
  tasks::ArmPosture* posture = nullptr;
  VectorXd zeta = start(*model);
  Matrix4d T0;

  explicit Fixture(bool limits_in_level) {
    if (limits_in_level) step.add_limits(step.add_level());
    else step.limits_as_bounds();
    ee = &step.emplace_task<tasks::EndEffectorConfiguration>(step.add_level(), model->frame_id("ee"), 5.0);
    yaw = &step.emplace_task<tasks::VehicleYaw>(step.add_level(), 2.0);
    posture = &step.emplace_task<tasks::ArmPosture>(step.add_level(), 1.0);
    posture->set_reference(zeta.tail(4));
    kinematics::Data d(*model);
    kinematics::update(*model, d, zeta);
    T0 = d.T_world_frame[model->frame_id("ee")].matrix();
  }
};

template <class E, class F>
void throws(F&& f) {
  bool thrown = false;
  try {
    f();
  } catch (const E&) {
    thrown = true;
  }
  CHECK(thrown);
}

// The step's solution against an hqp::Problem assembled by hand from the same task buffers.
void check_against_problem(bool limits_in_level) {
  Fixture f(limits_in_level);
  const kinematics::Model& m = *f.model;
  Twist twist;
  twist << 0.01, -0.02, 0.005, 0.02, 0.0, -0.01;
  f.ee->set_target(moving_target(f.T0, 1.3), twist);
  f.step.set_gain_scale(*f.ee, (VectorXd(6) << 1, 1, 1, 2, 2, 2).finished());
  VectorXd zeta_u_dot(2);
  zeta_u_dot << 0.05, -0.04;
  const VectorXd x = f.step.step(f.zeta, zeta_u_dot).x;

  kinematics::Data d(m);
  kinematics::update(m, d, f.zeta);
  hqp::Problem p(m.n_actuated());
  std::vector<hqp::Index> act(m.actuated_indices().begin(), m.actuated_indices().end());
  p.set_actuation(m.n_dof(), act);
  control::ActuationLimits limits(m);
  limits.update(f.zeta);
  if (limits_in_level) {
    p.add_level();
    p.add_inequality(0, MatrixXd::Identity(8, 8), limits.lower(), limits.upper());
  } else {
    p.set_variable_bounds(limits.lower(), limits.upper());
  }
  const tasks::Task* ts[] = {f.ee, f.yaw, f.posture};
  for (const tasks::Task* t : ts) {
    VectorXd b = t->target_velocity();
    if (t == f.ee) b.tail(3) += t->gain() * t->error().tail(3);  // gain scale 2 on the rotation rows
    p.add_equality(p.add_level(), t->jacobian(), b);
  }
  p.set_unactuated_velocity(zeta_u_dot);
  hqp::Solver solver;
  const VectorXd x_ref = solver.solve(p).x;
  CHECK((x - x_ref).norm() <= 1e-12);
  CHECK(x.norm() > 1e-3);
  // zeta_dot: the command in the actuated entries, zeta_u_dot in pitch and roll.
  CHECK(f.step.zeta_dot()[4] == 0.05 && f.step.zeta_dot()[5] == -0.04);
  for (int j = 0; j < 8; ++j) CHECK(f.step.zeta_dot()[act[j]] == x[j]);
}

// update_actuated(q, zeta_u) is update() at the zeta they make: same kinematics, same command.
void check_update_actuated() {
  Fixture f(false), g(false);
  const kinematics::Model& m = *f.model;
  f.ee->set_target(moving_target(f.T0, 0.7), Twist::Zero());
  g.ee->set_target(moving_target(g.T0, 0.7), Twist::Zero());
  VectorXd q(m.n_actuated()), zeta_u(m.n_dof() - m.n_actuated());
  for (int j = 0; j < q.size(); ++j) q[j] = f.zeta[m.actuated_indices()[j]];
  for (int k = 0; k < zeta_u.size(); ++k) zeta_u[k] = f.zeta[m.unactuated_indices()[k]];
  CHECK(zeta_u.norm() > 0.0);  // the fixture's pitch and roll
  f.step.update(f.zeta);
  g.step.update_actuated(q, zeta_u);
  CHECK(g.step.data().zeta == f.zeta);
  CHECK((g.step.solve().x - f.step.solve().x).norm() <= 1e-15);
  g.step.update_actuated(q);
  CHECK(g.step.data().zeta.tail(4) == f.zeta.tail(4) && g.step.data().zeta[4] == 0.0 && g.step.data().zeta[5] == 0.0);
  throws<ShapeError>([&] { g.step.update_actuated(VectorXd::Zero(3)); });
  throws<ShapeError>([&] { g.step.update_actuated(q, VectorXd::Zero(3)); });
  throws<NonFiniteError>([&] { g.step.update_actuated(VectorXd::Constant(8, NAN)); });
  throws<NonFiniteError>([&] { g.step.update_actuated(q, VectorXd::Constant(2, INFINITY)); });
}

// Closed loop towards a fixed, reachable target (the pose at another configuration): the end effector
// converges.
void check_convergence() {
  Fixture f(false);
  VectorXd zeta_goal = f.zeta;
  zeta_goal.head(4) << 0.3, -0.2, 0.1, 0.4;
  zeta_goal.tail(4) += Eigen::Vector4d(0.3, -0.2, 0.25, -0.4);
  kinematics::Data d(*f.model);
  kinematics::update(*f.model, d, zeta_goal);
  f.ee->set_target(d.T_world_frame[f.model->frame_id("ee")].matrix(), Twist::Zero());
  const double dt = 0.01;
  for (int k = 0; k < 1500; ++k) {
    f.step.step(f.zeta);
    f.zeta += dt * f.step.zeta_dot();
  }
  const Eigen::VectorXd e = f.ee->error();
  f.step.update(f.zeta);
  std::printf("  convergence: |e_p| = %.3g m, |e_o| = %.3g\n", f.ee->error().head(3).norm(),
              f.ee->error().tail(3).norm());
  CHECK(f.ee->error().head(3).norm() < 1e-6);
  CHECK(f.ee->error().tail(3).norm() < 1e-6);
  CHECK(e.allFinite());
}

// Narrow arm ranges and a target the arm cannot follow: the limits hold every step and are active.
void check_limits(bool limits_in_level) {
  Fixture f(limits_in_level);
  const double dt = 0.01;
  VectorXd lo = f.step.limits().position_lower(), hi = f.step.limits().position_upper();
  lo.tail(4) = f.zeta.tail(4).array() - 0.05;
  hi.tail(4) = f.zeta.tail(4).array() + 0.05;
  VectorXd vmax = VectorXd::Constant(8, 0.3);
  f.step.limits().set_position_limits(lo, hi);
  f.step.limits().set_velocity_limits(vmax);
  const std::vector<int>& act = f.model->actuated_indices();
  int at_limit = 0, violations = 0;
  for (int k = 0; k < 800; ++k) {
    f.ee->set_target(moving_target(f.T0, 4.0 * k * dt), Twist::Zero());
    const VectorXd& x = f.step.step(f.zeta).x;
    for (int j = 0; j < 8; ++j) violations += std::abs(x[j]) > vmax[j] + 1e-9;
    f.zeta += dt * f.step.zeta_dot();
    bool on = false;
    for (int j = 0; j < 8; ++j) {
      const double q = f.zeta[act[j]];
      violations += q < lo[j] - 1e-9 || q > hi[j] + 1e-9;
      on = on || q < lo[j] + 1e-3 || q > hi[j] - 1e-3;
    }
    at_limit += on;
  }
  std::printf("  limits (%s): %d of 800 steps on a limit, %d violations\n", limits_in_level ? "level" : "bounds",
              at_limit, violations);
  CHECK(violations == 0);
  CHECK(at_limit > 400);
}

void check_errors() {
  Fixture f(false);
  auto other = uvms();
  tasks::VehicleYaw foreign(*other);
  throws<ModelError>([&] { f.step.add_task(0, foreign); });
  throws<ShapeError>([&] { f.step.add_task(0, *f.yaw); });
  throws<BoundsError>([&] { f.step.limits_as_bounds(); });
  throws<BoundsError>([&] { f.step.add_limits(0); });
  throws<ShapeError>([&] { f.step.step(VectorXd::Zero(3)); });
  throws<NonFiniteError>([&] { f.step.step(VectorXd::Constant(10, NAN)); });
  throws<ShapeError>([&] { f.step.step(f.zeta, VectorXd::Zero(3)); });
  throws<ShapeError>([&] { f.step.set_gain_scale(*f.ee, VectorXd::Ones(3)); });
  throws<UnknownNameError>([&] { f.step.set_gain_scale(foreign, VectorXd::Ones(1)); });
  throws<BoundsError>([&] { f.step.limits().set_velocity_limits(VectorXd::Zero(8)); });
  throws<BoundsError>([&] { f.step.limits().set_position_gain(-1.0); });
  throws<BoundsError>([&] { f.step.limits().set_position_limits(VectorXd::Ones(8), VectorXd::Zero(8)); });
  throws<ModelError>([] { control::ControlStep s(nullptr); });
}

// Thousands of cycles with a moving target, passive motion and limit activity: no heap allocation.
void check_allocations(bool limits_in_level, bool redundancy) {
  Fixture f(limits_in_level);
  if (redundancy) {
    f.step.settings().redundancy.enabled = true;
    f.step.settings().redundancy.main_level = limits_in_level ? 1 : 0;
  }
  VectorXd lo = f.step.limits().position_lower(), hi = f.step.limits().position_upper();
  lo.tail(4) = f.zeta.tail(4).array() - 0.1;
  hi.tail(4) = f.zeta.tail(4).array() + 0.1;
  f.step.limits().set_position_limits(lo, hi);
  f.step.set_gain_scale(*f.ee, (VectorXd(6) << 1, 1, 1, 2, 2, 2).finished());
  VectorXd zeta_u_dot = VectorXd::Zero(2);
  const double dt = 0.01;
  f.ee->set_target(moving_target(f.T0, 0.0), Twist::Zero());
  f.step.step(f.zeta, zeta_u_dot);  // sizes the solver
  const std::vector<int>& act = f.model->actuated_indices();
  VectorXd q(f.step.n());
  long active = 0, locked = 0;
  const long before = aeroqp_test::allocations();
  for (int k = 1; k <= 3000; ++k) {
    const double t = 3.0 * k * dt;
    f.ee->set_target(moving_target(f.T0, t), Twist::Zero());
    zeta_u_dot << 0.02 * std::sin(t), 0.02 * std::cos(t);
    if (k % 2 == 0) {
      f.step.step(f.zeta, zeta_u_dot);
    } else {  // the same cycle from the actuated and non-actuated coordinates
      for (int j = 0; j < q.size(); ++j) q[j] = f.zeta[act[j]];
      f.step.update_actuated(q, f.zeta.segment(4, 2));
      f.step.solve(zeta_u_dot);
    }
    const hqp::Results& r = f.step.results();
    for (auto a : r.active) active += a != 0;
    for (auto a : r.bound_active) active += a != 0;
    locked += static_cast<long>(r.locked.size());
    f.zeta += dt * f.step.zeta_dot();
  }
  const long allocated = aeroqp_test::allocations() - before;
  std::printf("  allocations (%s%s): %ld in 3000 steps, %ld active limit rows, %ld locked DOF seen\n",
              limits_in_level ? "level" : "bounds", redundancy ? ", redundancy" : "", allocated, active, locked);
  CHECK(allocated == 0);
  CHECK((redundancy ? locked : active) > 0);
  CHECK(f.zeta.allFinite());
}

}  // namespace

int main() {
  check_against_problem(false);
  check_against_problem(true);
  check_update_actuated();
  check_convergence();
  check_limits(false);
  check_limits(true);
  check_errors();
#if AEROQP_ALLOC_COUNTING
  check_allocations(false, false);
  check_allocations(true, false);
  check_allocations(true, true);
#else
  std::printf("allocation counting unavailable under AddressSanitizer: nothing checked\n");
#endif
  return aeroqp_test::report("test_control_step");
}
