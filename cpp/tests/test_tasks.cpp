// Task layer: every task's Jacobian against central finite differences of its value (C++ side of the shared
// Python checker), the velocity-level rows, and zero heap allocations across many updates of all tasks.
#include <memory>
#include <vector>

#include "aeroqp/kinematics/kinematics.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/limits.hpp"
#include "aeroqp/tasks/manipulability.hpp"
#include "aeroqp/tasks/relative.hpp"
#include "alloc_counter.hpp"
#include "check.hpp"

using namespace aeroqp;
using namespace aeroqp::tasks;
using Eigen::VectorXd;

namespace {

kinematics::Model arm_model() {
  Eigen::MatrixXd dh(5, 4);
  dh << 0.0, -M_PI / 2, 0.1, 0.0,  //
      0.3, 0.0, 0.0, -M_PI / 2,    //
      0.25, 0.0, 0.0, 0.3,         //
      0.0, M_PI / 2, 0.0, 0.0,     //
      0.0, 0.0, 0.12, 0.0;
  kinematics::DHOptions o;
  o.T_vehicle_base(2, 3) = -0.2;
  o.lower = VectorXd::Constant(5, -1.5);
  o.upper = VectorXd::Constant(5, 1.5);
  return kinematics::from_dh(dh, o);
}

// Column-wise central differences of a vector-valued task (rows == value_size).
void check_fd(const kinematics::Model& m, kinematics::Data& d, Task& t, const VectorXd& zeta) {
  kinematics::update(m, d, zeta);
  t.update(d);
  const Eigen::MatrixXd J = t.jacobian();
  const double h = 1e-6;
  double worst = 0.0;
  for (int k = 0; k < m.n_dof(); ++k) {
    VectorXd z = zeta;
    z[k] += h;
    kinematics::update(m, d, z);
    t.update(d);
    const VectorXd vp = t.value();
    z[k] -= 2 * h;
    kinematics::update(m, d, z);
    t.update(d);
    const VectorXd fd = (vp - t.value()) / (2 * h);
    worst = std::max(worst, (fd - J.col(k)).cwiseAbs().maxCoeff());
  }
  CHECK(worst < 1e-7);
  if (!(worst < 1e-7)) std::printf("  task %s: worst FD mismatch %g\n", t.name().c_str(), worst);
}

}  // namespace

int main() {
  const kinematics::Model m = arm_model();
  kinematics::Data d(m);
  const int ee = m.frame_id("ee");
  std::vector<std::unique_ptr<Task>> all;
  auto* eec = new EndEffectorConfiguration(m, ee, 2.0);
  all.emplace_back(eec);
  all.emplace_back(new VehiclePosition(m));
  all.emplace_back(new VehicleYaw(m));
  all.emplace_back(new JointLocks(m, {6, 8}));
  all.emplace_back(new ArmPosture(m));
  all.emplace_back(new JointLimits(m, 0.02, 0.1));
  all.emplace_back(new MechanicalJointLimits(m));
  auto* iv = new InterVehicleDistance(m, 12, 6.0, TaskKind::Inequality);
  all.emplace_back(iv);
  auto* fov = new FieldOfView(m, ee);
  all.emplace_back(fov);
  auto* obstacle = new ObstacleSphere(m, ee, 0.4, 0.2);
  all.emplace_back(obstacle);
  all.emplace_back(new Manipulability(m, ee, 0.01));
  iv->set_other(Eigen::Vector3d(3, 4, 1), Eigen::Vector3d(0.1, 0, 0));
  fov->set_target(Eigen::Vector3d(4, 1, -2), Eigen::Vector3d(0, 0.2, 0));
  obstacle->set_obstacle(Eigen::Vector3d(-2, 2, 1), Eigen::Vector3d::Zero(), 0.4);

  VectorXd zeta = VectorXd::LinSpaced(m.n_dof(), -0.4, 1.9);  // the last joints beyond the soft limits
  for (auto& t : all) {
    if (t.get() != eec) check_fd(m, d, *t, zeta);
  }
  // Equality rows: b = feed-forward + gain * error - drift.
  kinematics::update(m, d, zeta);
  eec->set_target(Eigen::Matrix4d::Identity(), Eigen::Matrix<double, 6, 1>::Constant(0.5));
  eec->update(d);
  CHECK((eec->target_velocity() - (Eigen::VectorXd::Constant(6, 0.5) + 2.0 * eec->error())).norm() < 1e-14);
  iv->update(d);
  CHECK(std::abs(iv->velocity_lower()[0] - (iv->lower()[0] - iv->value()[0] - iv->drift()[0])) < 1e-12);
  CHECK(std::isinf(iv->velocity_upper()[0]));

  // Zero heap allocations once sized.
#if AEROQP_ALLOC_COUNTING
  const long before = aeroqp_test::allocations();
  for (int i = 0; i < 5000; ++i) {
    zeta[i % m.n_dof()] += 1e-4;
    kinematics::update(m, d, zeta);
    for (auto& t : all) t->update(d);
  }
  CHECK(before > 0);
  CHECK(aeroqp_test::allocations() == before);
#endif
  return aeroqp_test::report("test_tasks");
}
