#pragma once
// The common interface of every task (elementary behavior). A task has a fixed number of rows known at
// construction and owns preallocated buffers; update(data) fills them from the kinematics Data without
// allocating, then a solver reads:
//   value()      sigma, the task function (value_size entries; equals rows() except for quaternion parts)
//   jacobian()   J (rows x n_dof) w.r.t. zeta_dot, over the full model (actuated + non-actuated columns)
//   error()      equality: task-space error sigma_d - sigma (rows), e.g. seed 000 eq 15; inequality: the
//                margin lower - sigma to a finite lower bound, 0 on a row without one (always finite)
//   lower()/upper()  inequality: bounds on sigma (rows; +-inf where unbounded)
//   drift()      known task velocity not produced by this robot (moving target, other vehicle), rows
//   target_velocity()  equality: b = sigma_d_dot + gain * error - drift   (seed 002 eq 16)
//   velocity_lower()/velocity_upper()  inequality: gain * (lower - sigma) - drift <= J zeta_dot <= ...
// so that an equality row reads J zeta_dot = b and an inequality row lo <= J zeta_dot <= hi.
#include <string>

#include <Eigen/Core>

#include "aeroqp/kinematics/data.hpp"
#include "aeroqp/kinematics/model.hpp"

namespace aeroqp::tasks {

using kinematics::Data;
using kinematics::Model;

enum class TaskKind { Equality, Inequality };

class Task {
 public:
  /// `model` must outlive the task.
  Task(const Model& model, std::string name, int rows, int value_size, TaskKind kind, double gain);
  virtual ~Task() = default;
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  /// Recomputes value, Jacobian, error / bounds and the velocity-level rows from `data` (updated by
  /// kinematics::update at the current zeta). Allocation-free.
  void update(const Data& data);

  const std::string& name() const { return name_; }
  TaskKind kind() const { return kind_; }
  int rows() const { return rows_; }
  int value_size() const { return static_cast<int>(value_.size()); }
  int n_dof() const { return static_cast<int>(J_.cols()); }
  const Model& model() const { return model_; }

  const Eigen::VectorXd& value() const { return value_; }
  const Eigen::MatrixXd& jacobian() const { return J_; }
  const Eigen::VectorXd& error() const { return error_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& drift() const { return drift_; }
  const Eigen::VectorXd& feedforward() const { return feedforward_; }
  const Eigen::VectorXd& target_velocity() const { return target_velocity_; }
  const Eigen::VectorXd& velocity_lower() const { return velocity_lower_; }
  const Eigen::VectorXd& velocity_upper() const { return velocity_upper_; }

  double gain() const { return gain_; }
  /// Closed-loop gain (1/s), >= 0 (BoundsError otherwise).
  void set_gain(double gain);
  /// Desired task velocity sigma_d_dot (rows), the feed-forward of seed 002 eq 16.
  void set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& sigma_d_dot);
  /// Inequality bounds on sigma (rows each; lower <= upper, +-inf allowed). BoundsError / ShapeError.
  void set_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower, const Eigen::Ref<const Eigen::VectorXd>& upper);

 protected:
  /// Fills value_, J_ and (equality) error_ (and drift_ where the task has one) from `data`.
  virtual void compute(const Data& data) = 0;
  /// error_ of a lower-bounded row: lower - sigma (> 0 while sigma is below its bound); 0 on an inequality
  /// row whose lower bound is -inf (nothing to reach), so that error() stays finite.
  void set_error_to_lower_margin();

  const Model& model_;
  Eigen::VectorXd value_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd error_, lower_, upper_, drift_, feedforward_;
  /// J_ is finite by construction, so update() does not re-check it for overflow: rows of the identity set
  /// once at construction, or a frame Jacobian (kinematics::update bounds every position, so every entry of
  /// kinematics::frame_jacobian is finite).
  bool finite_jacobian_ = false;

 private:
  /// NonFiniteError naming `data` when an update overflowed (value, Jacobian, drift, error, velocity rows).
  void require_finite_rows() const;

  std::string name_;
  TaskKind kind_;
  int rows_;
  double gain_;
  Eigen::VectorXd target_velocity_, velocity_lower_, velocity_upper_;
};

/// Throws ShapeError / NonFiniteError unless v has n finite entries.
void require_vector(const char* what, const Eigen::Ref<const Eigen::VectorXd>& v, long n);

}  // namespace aeroqp::tasks
