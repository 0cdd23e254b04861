#include "aeroqp/control/control_step.hpp"

#include <string>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/kinematics.hpp"

namespace aeroqp::control {

namespace {
const kinematics::Model& require_model(const std::shared_ptr<const kinematics::Model>& model) {
  if (!model) throw ModelError("model: a control step needs a kinematics model (got a null pointer)");
  return *model;
}

std::vector<hqp::Index> as_indices(const std::vector<int>& v) { return {v.begin(), v.end()}; }
}  // namespace

ControlStep::ControlStep(std::shared_ptr<const kinematics::Model> model, const hqp::Settings& settings)
    : model_(std::move(model)),
      data_(require_model(model_)),
      problem_(model_->n_actuated()),
      solver_(settings),
      limits_(*model_) {
  problem_.set_actuation(model_->n_dof(), as_indices(model_->actuated_indices()));
  for (int k : model_->actuated_indices()) is_vehicle_.push_back(k < kinematics::kVehicleDof);
  problem_.set_vehicle_dofs(is_vehicle_);
  q_.setZero(n());
  q_lower_.setZero(n());
  q_upper_.setZero(n());
  zero_u_.setZero(model_->n_dof() - n());
  zeta_dot_.setZero(model_->n_dof());
  zeta_.setZero(model_->n_dof());
}

int ControlStep::add_level() { return problem_.add_level(); }

void ControlStep::check_task(const tasks::Task& task) const {
  if (&task.model() != model_.get()) {
    throw ModelError("task '" + task.name() + "': built on another kinematics model than the control step's");
  }
  for (const Entry& e : entries_) {
    if (e.task == &task) throw ShapeError("task '" + task.name() + "': already added to this control step");
  }
}

hqp::TaskId ControlStep::add_task(int level, tasks::Task& task) {
  check_task(task);
  // The first update() writes the rows; until then the task's current buffers stand in.
  const hqp::TaskId id =
      task.kind() == tasks::TaskKind::Equality
          ? problem_.add_equality(level, task.jacobian(), task.target_velocity(), Eigen::VectorXd(), task.name())
          : problem_.add_inequality(level, task.jacobian(), task.velocity_lower(), task.velocity_upper(),
                                    task.name());
  // A selection task's Jacobian holds rows of the identity set at construction (tasks/configuration.cpp):
  // the problem keeps the copy made here and update() skips it.
  const bool constant_rows = dynamic_cast<const tasks::SelectionTask*>(&task) != nullptr;
  entries_.push_back({&task, id, constant_rows, Eigen::VectorXd(), Eigen::VectorXd()});
  return id;
}

ControlStep::Entry& ControlStep::entry(const tasks::Task& task, const char* what) {
  for (Entry& e : entries_) {
    if (e.task == &task) return e;
  }
  throw UnknownNameError(std::string(what) + ": task '" + task.name() + "' is not in this control step");
}

void ControlStep::set_weight(const tasks::Task& task, const Eigen::Ref<const Eigen::VectorXd>& weight) {
  problem_.set_weight(entry(task, "set_weight").id, weight);
}

void ControlStep::set_gain_scale(const tasks::Task& task, const Eigen::Ref<const Eigen::VectorXd>& scale) {
  Entry& e = entry(task, "set_gain_scale");
  if (task.kind() != tasks::TaskKind::Equality) {
    throw ShapeError("scale: task '" + task.name() + "' is an inequality (gain scales apply to equality tasks)");
  }
  require_shape("scale", scale.size(), 1, task.rows(), 1);
  require_finite("scale", scale.data(), scale.size());
  e.gain_scale = scale;
  e.b.setZero(task.rows());
}

void ControlStep::set_weight(hqp::TaskId id, const hqp::VectorIn& weight) { problem_.set_weight(id, weight); }

void ControlStep::set_pose_target(tasks::EndEffectorConfiguration& task, const Eigen::Matrix4d& T_world_desired,
                                  const Eigen::Matrix<double, 6, 1>& twist) {
  entry(task, "set_pose_target");
  task.set_target(T_world_desired, twist);
}

void ControlStep::set_reference(tasks::SelectionTask& task, const Eigen::Ref<const Eigen::VectorXd>& reference) {
  entry(task, "set_reference");
  task.set_reference(reference);
}

void ControlStep::set_reference(tasks::SelectionTask& task, const Eigen::Ref<const Eigen::VectorXd>& reference,
                                const Eigen::Ref<const Eigen::VectorXd>& rate) {
  entry(task, "set_reference");
  tasks::require_vector("reference", reference, task.rows());
  tasks::require_vector("rate", rate, task.rows());
  task.set_reference(reference);
  task.set_feedforward(rate);
}

hqp::TaskId ControlStep::add_equality(int level, const hqp::MatrixIn& A, const hqp::VectorIn& b,
                                      const hqp::VectorIn& weight, const std::string& name) {
  return problem_.add_equality(level, A, b, weight, name);
}

hqp::TaskId ControlStep::add_inequality(int level, const hqp::MatrixIn& C, const hqp::VectorIn& lower,
                                        const hqp::VectorIn& upper, const std::string& name) {
  return problem_.add_inequality(level, C, lower, upper, name);
}

void ControlStep::set_matrix(hqp::TaskId id, const hqp::MatrixIn& M) { problem_.set_matrix(id, M); }
void ControlStep::set_target(hqp::TaskId id, const hqp::VectorIn& b) { problem_.set_target(id, b); }
void ControlStep::set_bounds(hqp::TaskId id, const hqp::VectorIn& lower, const hqp::VectorIn& upper) {
  problem_.set_bounds(id, lower, upper);
}

void ControlStep::limits_as_bounds() {
  if (placement_ != LimitPlacement::None) throw BoundsError("limits: the actuation limits are already placed");
  limits_.update(data_.zeta);
  problem_.set_variable_bounds(limits_.lower(), limits_.upper());
  placement_ = LimitPlacement::VariableBounds;
}

hqp::TaskId ControlStep::add_limits(int level) {
  if (placement_ != LimitPlacement::None) throw BoundsError("limits: the actuation limits are already placed");
  limits_.update(data_.zeta);
  limits_id_ = problem_.add_inequality(level, Eigen::MatrixXd::Identity(n(), n()), limits_.lower(), limits_.upper(),
                                       "actuation_limits");
  placement_ = LimitPlacement::Level;
  return limits_id_;
}

void ControlStep::update(const Eigen::Ref<const Eigen::VectorXd>& zeta) {
  kinematics::update(*model_, data_, zeta);
  // Task::update has checked the task's Jacobian and target finite (NonFiniteError naming the task): the
  // problem is told so and checks only the shapes. A gain-scaled target is new arithmetic: checked.
  constexpr hqp::Problem::FiniteRows checked;
  for (Entry& e : entries_) {
    tasks::Task& t = *e.task;
    t.update(data_);
    if (!e.constant_rows) problem_.set_matrix(e.id, t.jacobian(), checked);
    if (t.kind() == tasks::TaskKind::Inequality) {
      problem_.set_bounds(e.id, t.velocity_lower(), t.velocity_upper());
    } else if (e.gain_scale.size() == 0) {
      problem_.set_target(e.id, t.target_velocity(), checked);
    } else {
      // feedforward + scale * gain * error - drift = target_velocity + (scale - 1) * gain * error
      const Eigen::VectorXd &b = t.target_velocity(), &error = t.error();
      for (Eigen::Index i = 0; i < b.size(); ++i) {
        e.b[i] = b[i] + t.gain() * ((e.gain_scale[i] - 1.0) * error[i]);
      }
      problem_.set_target(e.id, e.b);
    }
  }
  if (placement_ != LimitPlacement::None) {
    limits_.update(data_.zeta);
    if (placement_ == LimitPlacement::VariableBounds) {
      problem_.set_variable_bounds(limits_.lower(), limits_.upper());
    } else {
      problem_.set_bounds(limits_id_, limits_.lower(), limits_.upper());
    }
  }
  if (solver_.settings.redundancy.enabled) {
    // seed 002 Algorithm 1 / eq 22 read the actuated coordinates and their position limits.
    const std::vector<int>& act = model_->actuated_indices();
    for (int j = 0; j < n(); ++j) q_[j] = data_.zeta[act[static_cast<std::size_t>(j)]];
    q_lower_ = limits_.position_lower();
    q_upper_ = limits_.position_upper();
    problem_.set_joint_state(q_, q_lower_, q_upper_);
  }
}

const hqp::Results& ControlStep::solve(const Eigen::Ref<const Eigen::VectorXd>& zeta_u_dot) {
  problem_.set_unactuated_velocity(zeta_u_dot);
  const hqp::Results& res = solver_.solve(problem_);
  const std::vector<int>& act = model_->actuated_indices();
  const std::vector<int>& unact = model_->unactuated_indices();
  for (int j = 0; j < n(); ++j) zeta_dot_[act[static_cast<std::size_t>(j)]] = res.x[j];
  for (std::size_t k = 0; k < unact.size(); ++k) zeta_dot_[unact[k]] = zeta_u_dot[static_cast<Eigen::Index>(k)];
  return res;
}

const hqp::Results& ControlStep::solve() { return solve(zero_u_); }

const hqp::Results& ControlStep::step(const Eigen::Ref<const Eigen::VectorXd>& zeta,
                                      const Eigen::Ref<const Eigen::VectorXd>& zeta_u_dot) {
  update(zeta);
  return solve(zeta_u_dot);
}

const hqp::Results& ControlStep::step(const Eigen::Ref<const Eigen::VectorXd>& zeta) { return step(zeta, zero_u_); }

void ControlStep::update_actuated(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& zeta_u) {
  tasks::require_vector("q", q, n());
  tasks::require_vector("zeta_u", zeta_u, zero_u_.size());
  const std::vector<int>& act = model_->actuated_indices();
  const std::vector<int>& unact = model_->unactuated_indices();
  for (int j = 0; j < n(); ++j) zeta_[act[static_cast<std::size_t>(j)]] = q[j];
  for (std::size_t k = 0; k < unact.size(); ++k) zeta_[unact[k]] = zeta_u[static_cast<Eigen::Index>(k)];
  update(zeta_);
}

void ControlStep::update_actuated(const Eigen::Ref<const Eigen::VectorXd>& q) { update_actuated(q, zero_u_); }

}  // namespace aeroqp::control
