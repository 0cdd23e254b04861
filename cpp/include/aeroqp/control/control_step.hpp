#pragma once
// The control step: a kinematics model and its Data, an ordered list of levels of tasks, the actuation
// limits and a hierarchical solver with its preallocated workspace, advanced by one call per control cycle:
//
//   auto model = std::make_shared<const aeroqp::kinematics::Model>(aeroqp::kinematics::load_chain(path));
//   aeroqp::control::ControlStep step(model);
//   step.limits_as_bounds();                                     // joint position + velocity limits, hard
//   auto& ee = step.emplace_task<aeroqp::tasks::EndEffectorConfiguration>(step.add_level(), ee_frame, 20.0);
//   auto& yaw = step.emplace_task<aeroqp::tasks::VehicleYaw>(step.add_level(), 20.0);
//   for (;;) {                                                   // every cycle:
//     ee.set_target(T_world_target, twist);
//     const auto& res = step.step(zeta, zeta_u_dot);             // res.x = zeta_c_dot (actuated velocities)
//   }
//
// step(zeta, zeta_u_dot) updates the forward kinematics at zeta, every task from it, writes the tasks'
// full-model Jacobians (those that change: a selection task's constant rows only once, when added) and
// velocity-level targets / bounds into the hqp::Problem in place, sets the
// non-actuated velocities zeta_u_dot (the Problem moves J_u zeta_u_dot to the right-hand side, seed 000
// eq 12: nothing else does it) and solves. The first call sizes the solver; later calls allocate nothing as
// long as the structure (levels, tasks, limit placement, backend) is unchanged.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "aeroqp/control/limits.hpp"
#include "aeroqp/hqp/problem.hpp"
#include "aeroqp/hqp/solver.hpp"
#include "aeroqp/kinematics/data.hpp"
#include "aeroqp/kinematics/model.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/task.hpp"

namespace aeroqp::control {

/// Where the actuation limits enter the hierarchy.
enum class LimitPlacement {
  None,            ///< not used
  VariableBounds,  ///< hard bounds on the actuated velocities, above every level
  Level,           ///< an inequality task (identity rows over the actuated velocities) inside one level
};

class ControlStep {
 public:
  /// The step shares ownership of `model` (tasks built on it reference it: it lives as long as the step).
  explicit ControlStep(std::shared_ptr<const kinematics::Model> model, const hqp::Settings& settings = {});
  ControlStep(const ControlStep&) = delete;
  ControlStep& operator=(const ControlStep&) = delete;

  const kinematics::Model& model() const { return *model_; }
  const std::shared_ptr<const kinematics::Model>& shared_model() const { return model_; }
  /// Kinematics at the zeta of the last update() / step().
  const kinematics::Data& data() const { return data_; }
  /// Number of decision variables: the actuated velocities zeta_c_dot (Model::n_actuated()).
  int n() const { return model_->n_actuated(); }
  int num_levels() const { return problem_.num_levels(); }
  const hqp::Problem& problem() const { return problem_; }
  hqp::Settings& settings() { return solver_.settings; }
  const hqp::Settings& settings() const { return solver_.settings; }

  // ---- structure (allocates; the next solve re-sizes the solver) ---------------------------------------
  /// Appends an empty level below the existing ones; returns its index.
  int add_level();
  /// Adds `task` (built on model(), ModelError otherwise) to `level`. The step references the task: it
  /// must outlive the step (or use emplace_task). A task can be added once.
  hqp::TaskId add_task(int level, tasks::Task& task);
  /// Throws what add_task would for `task` (ModelError: another model; ShapeError: already added).
  void check_task(const tasks::Task& task) const;
  /// Constructs T(model(), args...) owned by the step, adds it to `level` and returns it (to set targets).
  template <class T, class... Args>
  T& emplace_task(int level, Args&&... args) {
    owned_.push_back(std::make_unique<T>(*model_, std::forward<Args>(args)...));
    T& task = static_cast<T&>(*owned_.back());
    try {
      add_task(level, task);
    } catch (...) {
      owned_.pop_back();
      throw;
    }
    return task;
  }
  /// Per-row weights (>= 0, rows) of an equality task within its level.
  void set_weight(const tasks::Task& task, const Eigen::Ref<const Eigen::VectorXd>& weight);
  /// Per-row weights of caller-computed equality rows (add_equality).
  void set_weight(hqp::TaskId id, const hqp::VectorIn& weight);
  /// Per-row multipliers (finite, rows) of an equality task's gain on its error term: row i of the target
  /// becomes feedforward_i + scale_i * gain * error_i - drift_i. E.g. 2 on the rotational rows of an
  /// end-effector task gives seed 000 eq 15's quaternion error |eps| = sin(theta / 2) the small-angle gain of
  /// an angle-axis error.
  void set_gain_scale(const tasks::Task& task, const Eigen::Ref<const Eigen::VectorXd>& scale);

  // ---- targets, every cycle (the task must be in this step: UnknownNameError otherwise) ----------------
  /// End-effector target pose T_world_desired (4 x 4) and twist [v; w] (world), the feed-forward.
  void set_pose_target(tasks::EndEffectorConfiguration& task, const Eigen::Matrix4d& T_world_desired,
                       const Eigen::Matrix<double, 6, 1>& twist = Eigen::Matrix<double, 6, 1>::Zero());
  /// Reference of a selection task (vehicle yaw / position, posture, locks), rows entries ...
  void set_reference(tasks::SelectionTask& task, const Eigen::Ref<const Eigen::VectorXd>& reference);
  /// ... and its rate (rows), the feed-forward.
  void set_reference(tasks::SelectionTask& task, const Eigen::Ref<const Eigen::VectorXd>& reference,
                     const Eigen::Ref<const Eigen::VectorXd>& rate);

  /// Rows computed by the caller (e.g. in Python): A (rows x n, or rows x n_dof over the full model).
  /// Updated in place with set_matrix / set_target / set_bounds; the step never writes them.
  hqp::TaskId add_equality(int level, const hqp::MatrixIn& A, const hqp::VectorIn& b,
                           const hqp::VectorIn& weight = Eigen::VectorXd(), const std::string& name = "");
  hqp::TaskId add_inequality(int level, const hqp::MatrixIn& C, const hqp::VectorIn& lower,
                             const hqp::VectorIn& upper, const std::string& name = "");
  void set_matrix(hqp::TaskId id, const hqp::MatrixIn& M);
  void set_target(hqp::TaskId id, const hqp::VectorIn& b);
  void set_bounds(hqp::TaskId id, const hqp::VectorIn& lower, const hqp::VectorIn& upper);

  /// The actuation limits (position and velocity limits, position gain): configure them at any time.
  ActuationLimits& limits() { return limits_; }
  const ActuationLimits& limits() const { return limits_; }
  /// Uses the actuation limits as hard variable bounds. Once per step (BoundsError otherwise).
  void limits_as_bounds();
  /// Uses the actuation limits as an inequality task of `level`. Once per step (BoundsError otherwise).
  hqp::TaskId add_limits(int level);
  LimitPlacement limit_placement() const { return placement_; }

  // ---- every cycle (allocation-free once sized) --------------------------------------------------------
  /// Kinematics at zeta (n_dof), every task, the limits; writes them into the problem.
  void update(const Eigen::Ref<const Eigen::VectorXd>& zeta);
  /// Solves with the non-actuated velocities zeta_u_dot (n_dof - n entries).
  const hqp::Results& solve(const Eigen::Ref<const Eigen::VectorXd>& zeta_u_dot);
  /// solve(0): no non-actuated motion.
  const hqp::Results& solve();
  /// update(zeta) then solve(zeta_u_dot).
  const hqp::Results& step(const Eigen::Ref<const Eigen::VectorXd>& zeta,
                           const Eigen::Ref<const Eigen::VectorXd>& zeta_u_dot);
  /// step(zeta, 0): no non-actuated motion.
  const hqp::Results& step(const Eigen::Ref<const Eigen::VectorXd>& zeta);
  /// update() at the zeta made of the actuated coordinates q (n: m and rad, the order of
  /// Model::actuated_indices(), e.g. x, y, z, yaw and the arm joints) and the non-actuated ones zeta_u
  /// (n_dof - n, Model::unactuated_indices() order, e.g. the measured pitch and roll in rad): what a
  /// controller reads from its encoders and navigation, without assembling zeta (then solve()). ShapeError /
  /// NonFiniteError naming q or zeta_u.
  void update_actuated(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& zeta_u);
  /// update_actuated(q, 0): the non-actuated coordinates at zero.
  void update_actuated(const Eigen::Ref<const Eigen::VectorXd>& q);

  const hqp::Results& results() const { return solver_.results(); }
  /// The actuated velocity command zeta_c_dot of the last solve (n, order of Model::actuated_indices()).
  const Eigen::VectorXd& command() const { return solver_.results().x; }
  /// zeta_dot (n_dof) of the last solve: the command in the actuated entries, zeta_u_dot in the others.
  const Eigen::VectorXd& zeta_dot() const { return zeta_dot_; }
  /// Forgets the solver's warm starts, activation states and locks.
  void reset() { solver_.reset(); }

 private:
  struct Entry {
    tasks::Task* task;
    hqp::TaskId id;
    bool constant_rows;          ///< a selection task: its Jacobian is fixed, written once by add_task
    Eigen::VectorXd gain_scale;  ///< empty: the task's own gain on every row
    Eigen::VectorXd b;           ///< scaled target (gain_scale set)
  };
  Entry& entry(const tasks::Task& task, const char* what);

  std::shared_ptr<const kinematics::Model> model_;
  kinematics::Data data_;
  hqp::Problem problem_;
  hqp::Solver solver_;
  std::vector<Entry> entries_;
  std::vector<std::unique_ptr<tasks::Task>> owned_;
  ActuationLimits limits_;
  LimitPlacement placement_ = LimitPlacement::None;
  hqp::TaskId limits_id_;
  std::vector<bool> is_vehicle_;
  Eigen::VectorXd q_, q_lower_, q_upper_;  ///< seed 002 Algorithm 1 joint state (redundancy reduction on)
  Eigen::VectorXd zero_u_, zeta_dot_;
  Eigen::VectorXd zeta_;  ///< update_actuated's zeta
};

}  // namespace aeroqp::control
