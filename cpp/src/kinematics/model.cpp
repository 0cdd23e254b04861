#include "aeroqp/kinematics/model.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "aeroqp/errors.hpp"

namespace aeroqp::kinematics {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require_unique(std::set<std::string>& seen, const std::string& name, const char* kind) {
  if (name.empty()) throw ModelError(std::string(kind) + " name must not be empty");
  if (!seen.insert(name).second) throw ModelError(std::string("duplicate ") + kind + " name '" + name + "'");
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

Model::Model(std::vector<JointSpec> joints, std::vector<FrameSpec> frames,
             std::array<bool, kVehicleDof> actuated_vehicle, std::string vehicle_frame)
    : joints_(std::move(joints)), actuated_vehicle_(actuated_vehicle) {
  std::set<std::string> joint_names;
  int zeta_index = kVehicleDof;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    JointSpec& j = joints_[i];
    require_unique(joint_names, j.name, "joint");
    const std::string what = "joint '" + j.name + "'";
    const Transform placement = Transform::from_matrix(j.T_parent_joint, (what + " placement").c_str());
    require_finite((what + " axis").c_str(), j.axis.data(), 3);
    const double norm = j.axis.norm();
    if (j.type != JointType::Fixed && norm < 1e-12) throw ModelError(what + " axis must be non-zero");
    if (norm >= 1e-12) j.axis /= norm;
    int axis_index = -1;
    for (int c = 0; c < 3; ++c) {
      if (j.axis == Eigen::Vector3d::Unit(c)) axis_index = c;
    }
    // lower = +inf or upper = -inf leaves no position inside the limits even though lower <= upper.
    if (std::isnan(j.lower) || std::isnan(j.upper) || j.lower > j.upper || j.lower == kInf ||
        j.upper == -kInf) {
      throw BoundsError(what + " limits: lower must be <= upper, lower < +inf and upper > -inf (got " +
                        std::to_string(j.lower) + ", " + std::to_string(j.upper) + ")");
    }
    if (!(j.velocity_limit > 0.0)) {
      throw BoundsError(what + " velocity_limit must be > 0 (got " + std::to_string(j.velocity_limit) + ")");
    }
    const bool fixed = j.type == JointType::Fixed;
    joint_kinematics_.push_back({placement, j.axis, j.type, axis_index, fixed ? -1 : zeta_index});
    if (fixed) continue;
    ++zeta_index;
    arm_names_.push_back(j.name);
  }
  n_arm_ = zeta_index - kVehicleDof;
  lower_.resize(n_arm_);
  upper_.resize(n_arm_);
  velocity_limit_.resize(n_arm_);
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const int k = joint_kinematics_[i].zeta_index - kVehicleDof;
    if (k < 0) continue;
    lower_[k] = joints_[i].lower;
    upper_[k] = joints_[i].upper;
    velocity_limit_[k] = joints_[i].velocity_limit;
  }
  for (int i = 0; i < kVehicleDof; ++i) (actuated_vehicle_[i] ? actuated_ : unactuated_).push_back(i);
  for (int i = kVehicleDof; i < n_dof(); ++i) actuated_.push_back(i);

  std::set<std::string> frame_set;
  require_unique(frame_set, vehicle_frame, "frame");
  frame_names_.push_back(std::move(vehicle_frame));
  frame_kinematics_.push_back({Transform(), -1, true});
  for (const FrameSpec& f : frames) {
    require_unique(frame_set, f.name, "frame");
    if (f.joint < -1 || f.joint >= n_joints()) {
      throw ModelError("frame '" + f.name + "' is attached to joint " + std::to_string(f.joint) +
                       ", outside [-1, " + std::to_string(n_joints()) + ")");
    }
    const Transform T = Transform::from_matrix(f.T_joint_frame, ("frame '" + f.name + "' placement").c_str());
    frame_names_.push_back(f.name);
    frame_kinematics_.push_back({T, f.joint, T.R == Eigen::Matrix3d::Identity() && T.p == Eigen::Vector3d::Zero()});
  }
}

bool Model::has_frame(const std::string& name) const {
  for (const auto& n : frame_names_) {
    if (n == name) return true;
  }
  return false;
}

int Model::frame_id(const std::string& name) const {
  for (std::size_t f = 0; f < frame_names_.size(); ++f) {
    if (frame_names_[f] == name) return static_cast<int>(f);
  }
  throw UnknownNameError("unknown frame '" + name + "'; known frames: " + join(frame_names_));
}

void Model::require_frame(int f, const char* what) const {
  if (f < 0 || f >= n_frames()) {
    throw UnknownNameError(std::string(what) + ": frame index " + std::to_string(f) + " outside [0, " +
                           std::to_string(n_frames()) + ")");
  }
}

namespace {

Eigen::Matrix4d rot_x(double a) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}
Eigen::Matrix4d rot_z(double a) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}
Eigen::Matrix4d trans(double x, double y, double z) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 3) << x, y, z;
  return T;
}

void require_rows(const Eigen::VectorXd& v, long n, const char* what) {
  if (v.size() != 0) require_shape(what, v.size(), 1, n, 1);
}

}  // namespace

Model from_dh(const Eigen::Ref<const Eigen::MatrixXd>& dh, const DHOptions& o) {
  require_shape("dh", dh.rows(), dh.cols(), -1, 4);
  require_finite("dh", dh.data(), dh.size());
  const long n = dh.rows();
  if (n == 0) throw ModelError("dh: the table needs at least one row");
  if (!o.joint_types.empty()) require_shape("joint_types", static_cast<long>(o.joint_types.size()), 1, n, 1);
  if (!o.joint_names.empty()) require_shape("joint_names", static_cast<long>(o.joint_names.size()), 1, n, 1);
  require_rows(o.lower, n, "lower");
  require_rows(o.upper, n, "upper");
  require_rows(o.velocity_limit, n, "velocity_limit");

  // Constant part of row i: with q = 0 the row's transform, split so that the joint motion (about or
  // along z) is applied at the joint frame. Rz(q) and Tz(q) commute with Rz(theta) and Tz(d):
  //   standard:  Rz(theta + q) Tz(d) Tx(a) Rx(alpha) = [motion] * Rz(theta) Tz(d) Tx(a) Rx(alpha)
  //   modified:  Rx(alpha) Tx(a) Rz(theta + q) Tz(d) = Rx(alpha) Tx(a) Rz(theta) Tz(d) * [motion]
  auto constant = [&](long i) -> Eigen::Matrix4d {
    const double a = dh(i, 0), alpha = dh(i, 1), d = dh(i, 2), theta = dh(i, 3);
    if (o.convention == DHConvention::Standard) return rot_z(theta) * trans(0, 0, d) * trans(a, 0, 0) * rot_x(alpha);
    return rot_x(alpha) * trans(a, 0, 0) * rot_z(theta) * trans(0, 0, d);
  };
  const Eigen::Matrix4d T_vehicle_base = Transform::from_matrix(o.T_vehicle_base, "T_vehicle_base").matrix();
  Transform::from_matrix(o.T_flange_ee, "T_flange_ee");

  std::vector<JointSpec> joints;
  std::vector<FrameSpec> frames;
  frames.push_back({"base", -1, T_vehicle_base});
  for (long i = 0; i < n; ++i) {
    JointSpec j;
    j.name = o.joint_names.empty() ? "joint" + std::to_string(i + 1) : o.joint_names[i];
    j.type = o.joint_types.empty() ? JointType::Revolute : o.joint_types[i];
    if (j.type == JointType::Fixed) throw ModelError("joint_types: DH rows must be revolute or prismatic");
    j.axis = Eigen::Vector3d::UnitZ();
    if (o.lower.size()) j.lower = o.lower[i];
    if (o.upper.size()) j.upper = o.upper[i];
    if (o.velocity_limit.size()) j.velocity_limit = o.velocity_limit[i];
    const std::string link = "link" + std::to_string(i + 1);
    if (o.convention == DHConvention::Standard) {
      j.T_parent_joint = i == 0 ? T_vehicle_base : constant(i - 1);
      frames.push_back({link, static_cast<int>(i), constant(i)});
    } else {
      j.T_parent_joint = i == 0 ? Eigen::Matrix4d(T_vehicle_base * constant(0)) : constant(i);
      frames.push_back({link, static_cast<int>(i), Eigen::Matrix4d::Identity()});
    }
    joints.push_back(std::move(j));
  }
  frames.push_back({o.ee_frame, static_cast<int>(n - 1), frames.back().T_joint_frame * o.T_flange_ee});
  return Model(std::move(joints), std::move(frames), o.actuated_vehicle, o.vehicle_frame);
}

}  // namespace aeroqp::kinematics
