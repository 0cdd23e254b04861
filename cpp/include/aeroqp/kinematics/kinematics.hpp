#pragma once
// Forward kinematics and Jacobians of a vehicle-manipulator (seed 000 eq 1-7). All functions write into
// preallocated storage and allocate nothing.
//
// Jacobians are world-aligned, rows [v; w]: v = linear velocity of the frame origin, w = angular velocity,
// both in world coordinates. Two velocity parametrisations:
//   * zeta_dot = [p_V_dot, phi_V_dot (yaw, pitch, roll rates), q_dot]       (seed 000 eq 7)
//   * body twist [nu_linear, nu_angular (both in the vehicle frame), q_dot] (seed 002 eq 4)
#include <Eigen/Core>

#include "aeroqp/kinematics/data.hpp"
#include "aeroqp/kinematics/model.hpp"

namespace aeroqp::kinematics {

/// Forward kinematics of every joint and frame at zeta (n_dof). Throws ShapeError / NonFiniteError.
void update(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& zeta);

/// J (6 x n_dof) of frame `frame` w.r.t. zeta_dot, seed 000 eq 7: J = [G_V^T Tbar(phi_V), J_EV].
/// Uses the data of the last update().
void frame_jacobian(const Model& model, const Data& data, int frame, Eigen::Ref<Eigen::MatrixXd> J);

/// J (6 x n_dof) of frame `frame` w.r.t. the body twist [nu; q_dot] of seed 002 eq 4.
void frame_jacobian_body_twist(const Model& model, const Data& data, int frame,
                               Eigen::Ref<Eigen::MatrixXd> J);

/// dJ = dJ/dzeta_k (6 x n_dof) of a frame Jacobian J w.r.t. zeta_dot (as written by frame_jacobian), from J
/// alone. zeta's order is the chain order (x, y, z, yaw, pitch, roll, arm joints); column i is a rotation
/// [a_i x (p_f - o_i); a_i] or a translation [a_i; 0]. An upstream DOF k < i rotates column i rigidly:
/// dJ_i = [w_k x v_i; w_k x w_i]; a DOF k >= i only moves the frame origin: dJ_i = [w_i x v_k; 0].
void jacobian_derivative(const Eigen::Ref<const Eigen::MatrixXd>& J, int k, Eigen::Ref<Eigen::MatrixXd> dJ);

/// Splits the columns of J (rows x n_dof) into J_c (rows x n_actuated) and J_u (rows x n_dof - n_actuated),
/// seed 000 eq 6: J zeta_dot = J_c zeta_c_dot + J_u zeta_u_dot.
void split_columns(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& J,
                   Eigen::Ref<Eigen::MatrixXd> J_c, Eigen::Ref<Eigen::MatrixXd> J_u);

}  // namespace aeroqp::kinematics
