// GIRONA500 + 4-DOF arm, closed-loop kinematic control from C++ (no Python), one control-step call per cycle:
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
#include <memory>

#include "aeroqp/control/control_step.hpp"
#include "aeroqp/kinematics/chain_io.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/limits.hpp"

namespace kin = aeroqp::kinematics;
namespace tasks = aeroqp::tasks;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL.chain [steps]\n", argv[0]);
    return 2;
  }
  const int steps = argc > 2 ? std::atoi(argv[2]) : 1000;
  const double dt = 0.01;  // s, a 100 Hz kinematic loop

  const auto model = std::make_shared<const kin::Model>(kin::load_chain(argv[1]));
  const int ee = model->frame_id("ee");

  // Kinematics, tasks, hierarchy and solver workspace in one object; the tasks it constructs are its own.
  aeroqp::control::ControlStep step(model);
  step.emplace_task<tasks::JointLimits>(step.add_level(), /*alpha=*/0.05, /*delta=*/0.1, /*gain=*/1.0);
  auto& yaw = step.emplace_task<tasks::VehicleYaw>(step.add_level(), /*gain=*/1.0);
  auto& pose = step.emplace_task<tasks::EndEffectorConfiguration>(step.add_level(), ee, /*gain=*/1.0);

  // Start: arm in the middle of its range; target: 0.4 m forward, 0.2 m down, tool rotated 0.3 rad.
  Eigen::VectorXd zeta = Eigen::VectorXd::Zero(model->n_dof());
  zeta.tail(model->n_arm()) = 0.5 * (model->lower() + model->upper());
  kin::Data data(*model);
  kin::update(*model, data, zeta);
  Eigen::Matrix4d T_target = data.T_world_frame[ee].matrix();
  T_target.block<3, 1>(0, 3) += Eigen::Vector3d(0.4, 0.0, 0.2);
  T_target.block<3, 3>(0, 0) = T_target.block<3, 3>(0, 0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  step.set_pose_target(pose, T_target);
  step.set_reference(yaw, Eigen::VectorXd::Constant(1, 0.2));

  int limit_violations = 0;
  for (int k = 0; k < steps; ++k) {
    // Forward kinematics, task updates, rows into the hierarchy, solve: allocation-free after the first call.
    // Roll and pitch are passive and at rest here (zeta_u_dot = 0).
    step.step(zeta);
    zeta += dt * step.zeta_dot();
    const Eigen::VectorXd q = zeta.tail(model->n_arm());
    limit_violations += static_cast<int>(((q - model->lower()).array() < -1e-9).count() +
                                         ((model->upper() - q).array() < -1e-9).count());
  }
  step.update(zeta);
  const double pos_err = pose.error().head<3>().norm();
  const double ori_err = pose.error().tail<3>().norm();
  const double yaw_err = std::abs(yaw.reference()[0] - zeta[3]);
  std::printf("steps %d  ee position error %.3e m  orientation error %.3e  yaw error %.3e rad  "
              "limit violations %d\n",
              steps, pos_err, ori_err, yaw_err, limit_violations);
  return (pos_err < 1e-3 && ori_err < 1e-3 && limit_violations == 0) ? 0 : 1;
}
