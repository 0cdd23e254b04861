#include "aeroqp/kinematics/kinematics.hpp"

#include <cmath>
#include <string>

#include "aeroqp/errors.hpp"

namespace aeroqp::kinematics {

Data::Data(const Model& model)
    : zeta(Eigen::VectorXd::Zero(model.n_dof())),
      T_euler(Eigen::Matrix3d::Identity()),
      T_world_joint(model.n_joints()),
      axis_world_joint(model.n_joints(), Eigen::Vector3d::Zero()),
      T_world_frame(model.n_frames()) {}

namespace {

void require_sized(const Model& model, const Data& data) {
  if (data.zeta.size() != model.n_dof() || static_cast<int>(data.T_world_frame.size()) != model.n_frames() ||
      static_cast<int>(data.T_world_joint.size()) != model.n_joints()) {
    throw ShapeError("data: sized for another model");
  }
}

/// |position| bound (m): differences and unit-axis cross products of such positions stay far from DBL_MAX.
constexpr double kMaxPosition = 1e300;

/// |p_i| <= kMaxPosition for every coordinate (false for NaN).
bool bounded(const Eigen::Vector3d& p) {
  return (std::abs(p.x()) <= kMaxPosition) & (std::abs(p.y()) <= kMaxPosition) &
         (std::abs(p.z()) <= kMaxPosition);
}

[[noreturn]] void throw_out_of_range(const char* what) {
  throw NonFiniteError(std::string("zeta: forward kinematics out of range (a ") + what +
                       " position beyond 1e300 m: zeta or the model's placements are too large)");
}

// R := R * Rot(axis, q); for a coordinate axis only the two other columns mix.
void rotate_about_axis(Eigen::Matrix3d& R, double q, int axis_index, const Eigen::Vector3d& axis) {
  if (axis_index < 0) {
    R = R * Eigen::AngleAxisd(q, axis).toRotationMatrix();
    return;
  }
  const double c = std::cos(q), s = std::sin(q);
  const int a = (axis_index + 1) % 3, b = (axis_index + 2) % 3;  // Rot(e_i, q): e_a -> c e_a + s e_b
  const Eigen::Vector3d col_a = R.col(a);
  R.col(a) = c * col_a + s * R.col(b);
  R.col(b) = c * R.col(b) - s * col_a;
}

}  // namespace

void update(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& zeta) {
  require_sized(model, data);
  require_shape("zeta", zeta.size(), 1, model.n_dof(), 1);
  require_finite("zeta", zeta.data(), zeta.size());
  data.zeta = zeta;
  // seed 000 eq 1: vehicle pose from p_V and phi_V = (yaw, pitch, roll).
  vehicle_attitude(zeta[3], zeta[4], zeta[5], data.T_world_vehicle.R, data.T_euler);
  data.T_world_vehicle.p = zeta.head<3>();

  // A finite but huge zeta or model placement (e.g. prismatic travel near DBL_MAX) can overflow a position
  // to Inf, or a Jacobian column (cross products of position differences) even when positions stay finite:
  // positions are bounded by kMaxPosition so that every Jacobian entry is finite. The first position out of
  // range is an overflow of bounded values (never NaN), so checking each one once suffices.
  bool joints_bounded = true, frames_bounded = bounded(data.T_world_vehicle.p);
  const Transform* parent = &data.T_world_vehicle;
  for (int i = 0; i < model.n_joints(); ++i) {
    Transform& T = data.T_world_joint[i];
    T = *parent * model.joint_placement(i);
    const Eigen::Vector3d& axis = model.joint_axis(i);
    data.axis_world_joint[i].noalias() = T.R * axis;
    const int k = model.joint_zeta_index(i);
    if (model.joint_type(i) == JointType::Revolute) {
      rotate_about_axis(T.R, zeta[k], model.joint_axis_index(i), axis);
    } else if (model.joint_type(i) == JointType::Prismatic) {
      T.p += zeta[k] * data.axis_world_joint[i];
    }
    joints_bounded &= bounded(T.p);
    parent = &T;
  }
  for (int f = 0; f < model.n_frames(); ++f) {
    const int j = model.frame_joint(f);
    const Transform& T_world_parent = j < 0 ? data.T_world_vehicle : data.T_world_joint[j];
    // A frame at its parent (link frames, the vehicle body) is a copy, of a position checked already: no
    // product by the identity.
    if (model.frame_at_parent(f)) {
      data.T_world_frame[f] = T_world_parent;
    } else {
      data.T_world_frame[f] = T_world_parent * model.frame_placement(f);
      frames_bounded &= bounded(data.T_world_frame[f].p);
    }
  }
  if (!joints_bounded) throw_out_of_range("joint");
  if (!frames_bounded) throw_out_of_range("frame");
}

namespace {

// Arm columns (J_EV of seed 000 eq 2): a revolute joint moves the frame origin with a x (p_f - p_joint)
// and rotates it with a; a prismatic joint translates it along a. Joints after the frame's parent: zero.
void arm_columns(const Model& model, const Data& data, int frame, Eigen::Ref<Eigen::MatrixXd> J) {
  J.rightCols(model.n_arm()).setZero();
  const Eigen::Vector3d& p_world_frame = data.T_world_frame[frame].p;
  for (int i = 0; i <= model.frame_joint(frame); ++i) {
    const int k = model.joint_zeta_index(i);
    if (k < 0) continue;
    const Eigen::Vector3d& a = data.axis_world_joint[i];
    if (model.joint_type(i) == JointType::Revolute) {
      J.block<3, 1>(0, k) = a.cross(p_world_frame - data.T_world_joint[i].p);
      J.block<3, 1>(3, k) = a;
    } else {
      J.block<3, 1>(0, k) = a;
    }
  }
}

void require_jacobian(const Model& model, const Data& data, int frame, const Eigen::Ref<Eigen::MatrixXd>& J) {
  require_sized(model, data);
  model.require_frame(frame, "frame");
  require_shape("J", J.rows(), J.cols(), 6, model.n_dof());
}

}  // namespace

void frame_jacobian(const Model& model, const Data& data, int frame, Eigen::Ref<Eigen::MatrixXd> J) {
  require_jacobian(model, data, frame, J);
  // seed 000 eq 3 and 7: vehicle columns G_V^T Tbar(phi_V) = [I, -S(r) T(phi_V); 0, T(phi_V)] with
  // r = R_V p_{E,V}^V the vehicle-to-frame vector in world coordinates.
  const Eigen::Vector3d r = data.T_world_frame[frame].p - data.T_world_vehicle.p;
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(3, 0).setZero();
  J.block<3, 3>(3, 3) = data.T_euler;
  for (int c = 0; c < 3; ++c) J.block<3, 1>(0, 3 + c) = data.T_euler.col(c).cross(r);
  arm_columns(model, data, frame, J);
}

void frame_jacobian_body_twist(const Model& model, const Data& data, int frame,
                               Eigen::Ref<Eigen::MatrixXd> J) {
  require_jacobian(model, data, frame, J);
  // seed 002 eq 4: p_V_dot = R_V nu_linear, omega_V = R_V nu_angular, so the vehicle columns are
  // [R_V, -S(r) R_V; 0, R_V].
  const Eigen::Matrix3d& R = data.T_world_vehicle.R;
  const Eigen::Vector3d r = data.T_world_frame[frame].p - data.T_world_vehicle.p;
  J.block<3, 3>(0, 0) = R;
  J.block<3, 3>(3, 0).setZero();
  J.block<3, 3>(3, 3) = R;
  for (int c = 0; c < 3; ++c) J.block<3, 1>(0, 3 + c) = R.col(c).cross(r);
  arm_columns(model, data, frame, J);
}

void jacobian_derivative(const Eigen::Ref<const Eigen::MatrixXd>& J, int k, Eigen::Ref<Eigen::MatrixXd> dJ) {
  require_shape("J", J.rows(), J.cols(), 6, -1);
  require_shape("dJ", dJ.rows(), dJ.cols(), 6, J.cols());
  if (k < 0 || k >= J.cols()) throw ShapeError("k: column " + std::to_string(k) + " outside the Jacobian");
  const Eigen::Vector3d w_k = J.block<3, 1>(3, k);
  const Eigen::Vector3d v_k = J.block<3, 1>(0, k);
  for (long i = 0; i < J.cols(); ++i) {
    const Eigen::Vector3d v_i = J.block<3, 1>(0, i);
    const Eigen::Vector3d w_i = J.block<3, 1>(3, i);
    if (k < i) {
      dJ.block<3, 1>(0, i) = w_k.cross(v_i);
      dJ.block<3, 1>(3, i) = w_k.cross(w_i);
    } else {
      dJ.block<3, 1>(0, i) = w_i.cross(v_k);
      dJ.block<3, 1>(3, i).setZero();
    }
  }
}

void split_columns(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& J,
                   Eigen::Ref<Eigen::MatrixXd> J_c, Eigen::Ref<Eigen::MatrixXd> J_u) {
  require_shape("J", J.rows(), J.cols(), -1, model.n_dof());
  require_shape("J_c", J_c.rows(), J_c.cols(), J.rows(), model.n_actuated());
  require_shape("J_u", J_u.rows(), J_u.cols(), J.rows(), model.n_dof() - model.n_actuated());
  // seed 000 eq 6: J_c and J_u are the columns of J of the controlled and uncontrolled variables.
  const auto& c = model.actuated_indices();
  const auto& u = model.unactuated_indices();
  for (std::size_t i = 0; i < c.size(); ++i) J_c.col(static_cast<long>(i)) = J.col(c[i]);
  for (std::size_t i = 0; i < u.size(); ++i) J_u.col(static_cast<long>(i)) = J.col(u[i]);
}

}  // namespace aeroqp::kinematics
