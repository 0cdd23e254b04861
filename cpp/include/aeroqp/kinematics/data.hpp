#pragma once
// The preallocated workspace of the kinematics: sized once from a Model, then updated in place by
// aeroqp::kinematics::update() without any heap allocation.
#include <vector>

#include <Eigen/Core>

#include "aeroqp/kinematics/model.hpp"
#include "aeroqp/kinematics/transform.hpp"

namespace aeroqp::kinematics {

struct Data {
  explicit Data(const Model& model);

  Eigen::VectorXd zeta;                 ///< configuration of the last update (n_dof)
  Transform T_world_vehicle;            ///< vehicle pose, seed 000 eq 1
  Eigen::Matrix3d T_euler;              ///< T(phi_V) of seed 000 eq 7 (omega = T_euler * phi_V_dot)
  std::vector<Transform> T_world_joint; ///< output frame of every joint (after its motion)
  std::vector<Eigen::Vector3d> axis_world_joint;  ///< joint axes in world coordinates
  std::vector<Transform> T_world_frame; ///< every model frame
};

}  // namespace aeroqp::kinematics
