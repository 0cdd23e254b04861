// Kinematics kernel: Jacobians against central finite differences of the forward kinematics (both
// parametrisations, DH and joint-spec models with revolute, prismatic and fixed joints), the J_c / J_u split,
// typed errors, and zero heap allocations across many updates (operator new and malloc counted).
#include <random>
#include <string>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "alloc_counter.hpp"
#include "check.hpp"

using namespace aeroqp::kinematics;
using Eigen::Matrix4d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

Matrix4d pose(double rx, double ry, double rz, double x, double y, double z) {
  Matrix4d T = Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = rotation_zyx(rz, ry, rx);
  T.topRightCorner<3, 1>() << x, y, z;
  return T;
}

Model dh_model(DHConvention convention) {
  Eigen::MatrixXd dh(4, 4);
  dh << 0.05, M_PI / 2, 0.10, 0.0,  //
      0.25, 0.0, 0.0, M_PI / 2,     //
      0.20, -M_PI / 2, 0.02, 0.0,   //
      0.0, M_PI / 2, 0.15, -0.3;
  DHOptions o;
  o.convention = convention;
  o.joint_types = {JointType::Revolute, JointType::Prismatic, JointType::Revolute, JointType::Revolute};
  o.T_vehicle_base = pose(M_PI, 0.1, 0.2, 0.1, -0.05, -0.2);
  o.T_flange_ee = pose(0.0, M_PI / 2, 0.0, 0.0, 0.0, 0.09);
  return from_dh(dh, o);
}

Model spec_model() {
  std::vector<JointSpec> joints;
  joints.push_back({"j1", JointType::Revolute, pose(0.3, -0.2, 1.0, 0.1, 0.2, -0.3), Vector3d(0, 1, 1)});
  joints.push_back({"fixed", JointType::Fixed, pose(0.0, 0.4, 0.0, 0.2, 0.0, 0.0), Vector3d::Zero()});
  joints.push_back({"j2", JointType::Prismatic, pose(0.1, 0.0, 0.0, 0.0, 0.1, 0.0), Vector3d(0.6, 0, 0.8)});
  joints.push_back({"j3", JointType::Revolute, pose(0.0, 0.0, 0.5, 0.3, 0.0, 0.0), Vector3d(1, 0, 0)});
  std::vector<FrameSpec> frames = {{"after_fixed", 1, pose(0.1, 0.2, 0.3, 0.0, 0.0, 0.1)},
                                   {"ee", 3, pose(0.1, 0.2, 0.3, 0.05, 0.0, 0.02)},
                                   {"on_vehicle", -1, pose(0.0, 0.0, 0.0, 0.3, 0.0, -0.1)},
                                   {"at_j3", 3, Matrix4d::Identity()}};
  return Model(joints, frames, {true, true, true, true, false, false});
}

Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Central differences of frame f's pose along zeta direction `dir`: [p_dot; omega] (world).
Eigen::Matrix<double, 6, 1> fd_velocity(const Model& m, Data& d, const VectorXd& zeta, const VectorXd& dir, int f) {
  const double h = 1e-6;
  update(m, d, zeta + h * dir);
  const Transform Tp = d.T_world_frame[f];
  update(m, d, zeta - h * dir);
  const Transform Tm = d.T_world_frame[f];
  Eigen::Matrix<double, 6, 1> v;
  v.head<3>() = (Tp.p - Tm.p) / (2 * h);
  v.tail<3>() = rotation_log(Tp.R * Tm.R.transpose()) / (2 * h);
  return v;
}

void check_model(const Model& m, std::mt19937& rng) {
  Data d(m);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  MatrixXd J(6, m.n_dof()), J_bt(6, m.n_dof()), M = MatrixXd::Identity(m.n_dof(), m.n_dof());
  for (int trial = 0; trial < 50; ++trial) {
    VectorXd zeta(m.n_dof());
    for (int i = 0; i < m.n_dof(); ++i) zeta[i] = u(rng);
    for (int f = 0; f < m.n_frames(); ++f) {
      update(m, d, zeta);
      frame_jacobian(m, d, f, J);
      frame_jacobian_body_twist(m, d, f, J_bt);
      // zeta_dot -> body twist: nu_lin = R^T p_dot, nu_ang = R^T T(phi) phi_dot.
      const Eigen::Matrix3d R = d.T_world_vehicle.R;
      M.block<3, 3>(0, 0) = R.transpose();
      M.block<3, 3>(3, 3) = R.transpose() * d.T_euler;
      CHECK((J - J_bt * M).cwiseAbs().maxCoeff() < 1e-12);
      for (int k = 0; k < m.n_dof(); ++k) {
        const VectorXd e = VectorXd::Unit(m.n_dof(), k);
        CHECK((fd_velocity(m, d, zeta, e, f) - J.col(k)).cwiseAbs().maxCoeff() < 1e-8);
      }
    }
  }
  update(m, d, VectorXd::Constant(m.n_dof(), 0.3));
  frame_jacobian(m, d, m.n_frames() - 1, J);
  MatrixXd J_c(6, m.n_actuated()), J_u(6, m.n_dof() - m.n_actuated());
  split_columns(m, J, J_c, J_u);
  for (int i = 0; i < m.n_actuated(); ++i) CHECK(J_c.col(i) == J.col(m.actuated_indices()[i]));
  for (int i = 0; i < J_u.cols(); ++i) CHECK(J_u.col(i) == J.col(m.unactuated_indices()[i]));
}

template <class E, class F>
bool throws(F&& f) {
  try {
    f();
  } catch (const E&) {
    return true;
  } catch (...) {
    return false;
  }
  return false;
}

/// The message of the E that f throws ("" when it throws nothing or something else).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (...) {
  }
  return "";
}

}  // namespace

int main() {
  std::mt19937 rng(7);
  check_model(dh_model(DHConvention::Standard), rng);
  check_model(dh_model(DHConvention::Modified), rng);
  const Model spec = spec_model();
  check_model(spec, rng);
  CHECK(spec.n_arm() == 3 && spec.n_dof() == 9 && spec.n_actuated() == 7);
  CHECK(spec.joint_zeta_index(1) == -1 && spec.joint_zeta_index(2) == 7);
  CHECK(spec.frame_id("ee") == 2 && spec.vehicle_frame() == "vehicle");
  // A frame at its parent (identity placement) is copied by the update, not multiplied: the same pose.
  const int at_j3 = spec.frame_id("at_j3");
  CHECK(spec.frame_at_parent(0) && spec.frame_at_parent(at_j3) && !spec.frame_at_parent(spec.frame_id("ee")));
  {
    Data d3(spec);
    update(spec, d3, VectorXd::LinSpaced(spec.n_dof(), -0.7, 0.9));
    CHECK(d3.T_world_frame[at_j3].R == d3.T_world_joint[3].R && d3.T_world_frame[at_j3].p == d3.T_world_joint[3].p);
    CHECK(d3.T_world_frame[0].R == d3.T_world_vehicle.R && d3.T_world_frame[0].p == d3.T_world_vehicle.p);
  }

  // Typed errors.
  Data d(spec);
  MatrixXd J(6, spec.n_dof());
  CHECK(throws<aeroqp::ShapeError>([&] { update(spec, d, VectorXd::Zero(3)); }));
  CHECK(throws<aeroqp::NonFiniteError>([&] { update(spec, d, VectorXd::Constant(9, NAN)); }));
  CHECK(throws<aeroqp::UnknownNameError>([&] { frame_jacobian(spec, d, 17, J); }));
  CHECK(throws<aeroqp::UnknownNameError>([&] { spec.frame_id("nope"); }));
  CHECK(throws<aeroqp::ShapeError>([&] {
    MatrixXd bad(6, 3);
    frame_jacobian(spec, d, 0, bad);
  }));
  CHECK(throws<aeroqp::ModelError>([&] { Model({{"j", JointType::Revolute, Matrix4d::Identity(), Vector3d::Zero()}}, {}); }));
  CHECK(throws<aeroqp::BoundsError>([&] {
    Model({{"j", JointType::Revolute, Matrix4d::Identity(), Vector3d::UnitZ(), 1.0, -1.0}}, {});
  }));
  CHECK(throws<aeroqp::ModelError>([&] { Model({}, {{"f", 3, Matrix4d::Identity()}}); }));
  CHECK(throws<aeroqp::ModelError>([&] { Model({}, {{"vehicle", -1, Matrix4d::Identity()}}); }));
  CHECK(throws<aeroqp::ModelError>([&] { Model({}, {{"f", -1, 2.0 * Matrix4d::Identity()}}); }));

  // Positions beyond 1e300 m: a joint or a frame placed that far, or the vehicle body itself (a model without
  // joints, where no joint position is out of range first). NonFiniteError naming which position.
  {
    const auto out_of_range = [](const Model& model, double x) {
      Data d(model);
      VectorXd zeta = VectorXd::Zero(model.n_dof());
      zeta[0] = x;
      return message_of<aeroqp::NonFiniteError>([&] { update(model, d, zeta); });
    };
    const Matrix4d far = pose(0.0, 0.0, 0.0, 1.5e300, 0.0, 0.0);
    const Model far_joint({{"j", JointType::Revolute, far, Vector3d::UnitZ()}}, {});
    const Model far_frame({{"j", JointType::Revolute, Matrix4d::Identity(), Vector3d::UnitZ()}},
                          {{"far", 0, far}});
    const Model bare({}, {});
    CHECK(out_of_range(far_joint, 0.0).find("(a joint position beyond 1e300 m") != std::string::npos);
    CHECK(out_of_range(far_frame, 0.0).find("(a frame position beyond 1e300 m") != std::string::npos);
    CHECK(out_of_range(bare, 1.5e300).find("(a frame position beyond 1e300 m") != std::string::npos);
    CHECK(out_of_range(bare, 1e300).empty() && out_of_range(far_frame, -1e300).empty());
  }

  // Zero heap allocations on the hot path once sized.
  const Model m = dh_model(DHConvention::Standard);
  Data data(m);
  VectorXd zeta = VectorXd::Constant(m.n_dof(), 0.2);
  MatrixXd J_ee(6, m.n_dof()), J_c(6, m.n_actuated()), J_u(6, m.n_dof() - m.n_actuated());
  const int ee = m.frame_id("ee");
#if AEROQP_ALLOC_COUNTING
  const long before = aeroqp_test::allocations();
  for (int i = 0; i < 10000; ++i) {
    zeta[i % m.n_dof()] += 1e-4;
    update(m, data, zeta);
    frame_jacobian(m, data, ee, J_ee);
    frame_jacobian_body_twist(m, data, ee, J_ee);
    split_columns(m, J_ee, J_c, J_u);
  }
  CHECK(before > 0);  // the counter sees the model and data allocations
  CHECK(aeroqp_test::allocations() == before);
#endif
  return aeroqp_test::report("test_kinematics");
}
