// GIRONA500 + 4-DOF arm, closed-loop kinematic control from C++ (no Python):
//   level 0  arm joint limits            (inequality, seed 002 eq 17-18 bounds)
//   level 1  vehicle yaw                 (nominal task, seed 002 eq 19)
//   level 2  end-effector configuration  (quaternion error, seed 002 eq 20)
// The model comes from an aeroqp-chain file written in Python by
//   aeroqp.models.load("girona500").save_chain("girona500.chain")
// Usage: girona500_loop girona500.chain [steps]. Prints the final errors; exits 1 if the loop did not
// converge or a joint left its limits.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "aeroqp/hqp/solver.hpp"
#include "aeroqp/kinematics/chain_io.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/limits.hpp"

namespace kin = aeroqp::kinematics;
namespace tasks = aeroqp::tasks;
namespace hqp = aeroqp::hqp;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL.chain [steps]\n", argv[0]);
    return 2;
  }
  const int steps = argc > 2 ? std::atoi(argv[2]) : 1000;
  const double dt = 0.01;  // s, a 100 Hz kinematic loop

  const kin::Model model = kin::load_chain(argv[1]);
  kin::Data data(model);
  const int ee = model.frame_id("ee");

  tasks::JointLimits limits(model, /*alpha=*/0.05, /*delta=*/0.1, /*gain=*/1.0);
  tasks::VehicleYaw yaw(model, /*gain=*/1.0);
  tasks::EndEffectorConfiguration pose(model, ee, /*gain=*/1.0);

  // Start: arm in the middle of its range; target: 0.4 m forward, 0.2 m down, tool rotated 0.3 rad.
  Eigen::VectorXd zeta = Eigen::VectorXd::Zero(model.n_dof());
  zeta.tail(model.n_arm()) = 0.5 * (model.lower() + model.upper());
  kin::update(model, data, zeta);
  Eigen::Matrix4d T_target = data.T_world_frame[ee].matrix();
  T_target.block<3, 1>(0, 3) += Eigen::Vector3d(0.4, 0.0, 0.2);
  T_target.block<3, 3>(0, 0) = T_target.block<3, 3>(0, 0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  pose.set_target(T_target, Eigen::Matrix<double, 6, 1>::Zero());
  yaw.set_reference(Eigen::VectorXd::Constant(1, 0.2));

  // The hierarchy over the actuated velocities; tasks come with full-model Jacobians (seed 000 eq 12).
  hqp::Problem problem(model.n_actuated());
  std::vector<Eigen::Index> actuated(model.actuated_indices().begin(), model.actuated_indices().end());
  problem.set_actuation(model.n_dof(), actuated);
  const Eigen::VectorXd zero_u = Eigen::VectorXd::Zero(model.n_dof() - model.n_actuated());
  problem.set_unactuated_velocity(zero_u);
  for (const tasks::Task* t : {static_cast<const tasks::Task*>(&limits), static_cast<const tasks::Task*>(&yaw),
                               static_cast<const tasks::Task*>(&pose)}) {
    const int level = problem.add_level();
    const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(t->rows());
    const Eigen::MatrixXd J = Eigen::MatrixXd::Zero(t->rows(), model.n_dof());
    if (t->kind() == tasks::TaskKind::Inequality) {
      problem.add_inequality(level, J, zeros, zeros, t->name());
    } else {
      problem.add_equality(level, J, zeros, Eigen::VectorXd(), t->name());
    }
  }
  hqp::Solver solver;

  int limit_violations = 0;
  for (int k = 0; k < steps; ++k) {
    kin::update(model, data, zeta);
    limits.update(data);
    yaw.update(data);
    pose.update(data);
    problem.set_matrix({0, 0}, limits.jacobian());
    problem.set_bounds({0, 0}, limits.velocity_lower(), limits.velocity_upper());
    problem.set_matrix({1, 0}, yaw.jacobian());
    problem.set_target({1, 0}, yaw.target_velocity());
    problem.set_matrix({2, 0}, pose.jacobian());
    problem.set_target({2, 0}, pose.target_velocity());
    const hqp::Results& res = solver.solve(problem);
    for (std::size_t i = 0; i < actuated.size(); ++i) zeta[actuated[i]] += dt * res.x[static_cast<Eigen::Index>(i)];
    const Eigen::VectorXd q = zeta.tail(model.n_arm());
    limit_violations += static_cast<int>(((q - model.lower()).array() < -1e-9).count() +
                                         ((model.upper() - q).array() < -1e-9).count());
  }
  kin::update(model, data, zeta);
  pose.update(data);
  const double pos_err = pose.error().head<3>().norm();
  const double ori_err = pose.error().tail<3>().norm();
  const double yaw_err = std::abs(yaw.reference()[0] - zeta[3]);
  std::printf("steps %d  ee position error %.3e m  orientation error %.3e  yaw error %.3e rad  "
              "limit violations %d\n",
              steps, pos_err, ori_err, yaw_err, limit_violations);
  return (pos_err < 1e-3 && ori_err < 1e-3 && limit_violations == 0) ? 0 : 1;
}
