#pragma once
// A strict hierarchy of linear tasks over n decision variables (level 0 highest). A level holds equality
// tasks A x = b (optional per-row weights) and inequality tasks l <= C x <= u (either side may be +-inf);
// the problem may carry variable bounds. A task's matrix has n columns, or n_full columns when given with
// the full-model Jacobian (set_actuation): the solver then keeps the actuated columns and moves
// J_u zeta_u_dot to the right-hand side (seed 000 eq 12).
//
// Building the problem allocates; updating a task's matrices or vectors with the same sizes does not.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace aeroqp::hqp {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
/// Inputs of any memory layout (column- or row-major, strided): bound without a copy, copied once into
/// the problem's own storage.
using MatrixIn = Eigen::Ref<const MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
using VectorIn = Eigen::Ref<const VectorXd, 0, Eigen::InnerStride<>>;

enum class TaskKind : std::uint8_t { Equality, Inequality };

struct TaskId {
  int level = -1;
  int task = -1;
};

struct Task {
  TaskKind kind = TaskKind::Equality;
  MatrixXd matrix;  ///< A or C, rows x (n or n_full)
  VectorXd lower;   ///< b (equality) or lower bounds (inequality)
  VectorXd upper;   ///< upper bounds (inequality only)
  VectorXd weight;  ///< per-row weights of an equality task, >= 0 (empty: all ones)
  bool full_model = false;
  std::string name;
  /// Stamp of matrix and weight, renewed by every update (unique across problems and copies' updates):
  /// a solver copies the rows of a task again only when it changed.
  std::uint64_t revision = 0;
  Index rows() const { return matrix.rows(); }
};

struct Level {
  std::vector<Task> tasks;
};

class Problem {
 public:
  explicit Problem(Index n);

  Index n() const { return n_; }
  Index n_full() const { return n_full_; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  const Level& level(int i) const;
  const Task& task(TaskId id) const;

  /// Appends an empty level below the existing ones and returns its index.
  int add_level();
  /// Adds A x = b (A: rows x n, or rows x n_full for a full-model task) to `level`. weight: rows entries >= 0.
  TaskId add_equality(int level, const MatrixIn& A, const VectorIn& b,
                      const VectorIn& weight = VectorXd(), const std::string& name = "");
  /// Adds lower <= C x <= upper; entries may be -inf / +inf, lower <= upper.
  TaskId add_inequality(int level, const MatrixIn& C, const VectorIn& lower,
                        const VectorIn& upper, const std::string& name = "");

  /// In-place updates (same sizes as when added; allocate nothing).
  void set_matrix(TaskId id, const MatrixIn& M);
  void set_target(TaskId id, const VectorIn& b);  ///< equality b
  /// Tag of rows whose finiteness the caller has checked (tasks::Task::update checks its rows): the
  /// overloads below check only the shapes. The control step writes its tasks' rows through them.
  struct FiniteRows {};
  void set_matrix(TaskId id, const MatrixIn& M, FiniteRows);
  void set_target(TaskId id, const VectorIn& b, FiniteRows);
  void set_weight(TaskId id, const VectorIn& w);  ///< equality weights
  void set_bounds(TaskId id, const VectorIn& lower, const VectorIn& upper);

  /// Variable bounds lower <= x <= upper (n entries, +-inf allowed), hard for every level.
  void set_variable_bounds(const VectorIn& lower, const VectorIn& upper);
  void clear_variable_bounds();
  bool has_variable_bounds() const { return has_bounds_; }
  const VectorXd& variable_lower() const { return lb_; }
  const VectorXd& variable_upper() const { return ub_; }

  /// Full model of n_full velocities of which `actuated` (n distinct indices) are the variables; the
  /// others are the non-actuated velocities zeta_u_dot (in increasing index order). Only before tasks
  /// with n_full columns are added.
  void set_actuation(Index n_full, const std::vector<Index>& actuated);
  const std::vector<Index>& actuated() const { return actuated_; }
  const std::vector<Index>& unactuated() const { return unactuated_; }
  /// zeta_u_dot: n_full - n entries, the current non-actuated velocities (seed 000 eq 12).
  void set_unactuated_velocity(const VectorIn& zeta_u_dot);
  const VectorXd& unactuated_velocity() const { return zeta_u_dot_; }
  /// True while every entry of zeta_u_dot is 0: the drift J_u zeta_u_dot of a (finite) task is 0 then.
  bool unactuated_at_rest() const { return unactuated_at_rest_; }

  /// Data of seed 002 Algorithm 1 / eq 22: which variables are vehicle DOF (never locked) ...
  void set_vehicle_dofs(const std::vector<bool>& is_vehicle);
  /// ... and the positions and limits of the variables (arm entries finite with lower < upper).
  void set_joint_state(const VectorIn& q, const VectorIn& q_lower,
                       const VectorIn& q_upper);
  bool has_joint_state() const { return has_joint_state_; }
  const std::vector<bool>& vehicle_dofs() const { return is_vehicle_; }
  const VectorXd& q() const { return q_; }
  const VectorXd& q_lower() const { return q_lower_; }
  const VectorXd& q_upper() const { return q_upper_; }

  Index equality_rows(int level) const;
  Index inequality_rows(int level) const;
  Index total_inequality_rows() const;
  /// Increments whenever the structure (levels, tasks, sizes, actuation) changes: solvers re-size then.
  std::uint64_t structure_version() const { return version_; }

 private:
  Task& task_ref(TaskId id, const char* what);
  void assign_matrix(TaskId id, const MatrixIn& M, bool check_finite);
  void assign_target(TaskId id, const VectorIn& b, bool check_finite);
  std::string where(int level, int task) const;
  bool check_columns(Index cols, const std::string& what) const;

  Index n_, n_full_;
  std::vector<Level> levels_;
  VectorXd lb_, ub_;
  bool has_bounds_ = false;
  std::vector<Index> actuated_, unactuated_;
  VectorXd zeta_u_dot_;
  bool unactuated_at_rest_ = true;
  std::vector<bool> is_vehicle_;
  VectorXd q_, q_lower_, q_upper_;
  bool has_joint_state_ = false;
  std::uint64_t version_ = 0;
};

}  // namespace aeroqp::hqp
