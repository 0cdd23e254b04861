#include "aeroqp/hqp/problem.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "aeroqp/errors.hpp"

namespace aeroqp::hqp {

namespace {

std::uint64_t next_revision() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

bool bounds_ok(const VectorIn& lower, const VectorIn& upper) {
  for (Index i = 0; i < lower.size(); ++i) {
    if (!(lower[i] <= upper[i]) || lower[i] == INFINITY || upper[i] == -INFINITY) return false;
  }
  return true;
}

// dst (sized as src) <- src: one block copy when src is contiguous (the control step's task buffers), the
// strided element-wise loop of the generic Ref otherwise.
void copy_into(MatrixXd& dst, const MatrixIn& src) {
  if (src.innerStride() == 1 && (src.cols() == 1 || src.outerStride() == src.rows())) {
    std::copy_n(src.data(), src.size(), dst.data());
  } else {
    dst = src;
  }
}
void copy_into(VectorXd& dst, const VectorIn& src) {
  if (src.innerStride() == 1) {
    std::copy_n(src.data(), src.size(), dst.data());
  } else {
    dst = src;
  }
}

void require_bounds(const std::string& what, const VectorIn& lower,
                    const VectorIn& upper) {
  // NaN anywhere is reported before any ordering problem (a NaN row is not "lower > upper").
  for (Index i = 0; i < lower.size(); ++i) {
    if (std::isnan(lower[i])) throw NonFiniteError(what + " lower holds NaN");
    if (std::isnan(upper[i])) throw NonFiniteError(what + " upper holds NaN");
  }
  for (Index i = 0; i < lower.size(); ++i) {
    if (lower[i] > upper[i]) {
      throw BoundsError(what + ": lower[" + std::to_string(i) + "] = " + std::to_string(lower[i]) +
                        " > upper[" + std::to_string(i) + "] = " + std::to_string(upper[i]));
    }
    if (lower[i] == INFINITY) throw BoundsError(what + ": lower[" + std::to_string(i) + "] is +inf");
    if (upper[i] == -INFINITY) throw BoundsError(what + ": upper[" + std::to_string(i) + "] is -inf");
  }
}
}  // namespace

Problem::Problem(Index n) : n_(n), n_full_(n) {
  if (n < 1) throw ShapeError("n: the number of variables must be >= 1, got " + std::to_string(n));
  for (Index i = 0; i < n; ++i) actuated_.push_back(i);
}

const Level& Problem::level(int i) const {
  if (i < 0 || i >= num_levels()) {
    throw ShapeError("level: index " + std::to_string(i) + " out of range (" + std::to_string(num_levels()) +
                     " levels)");
  }
  return levels_[static_cast<std::size_t>(i)];
}

const Task& Problem::task(TaskId id) const {
  const Level& l = level(id.level);
  if (id.task < 0 || id.task >= static_cast<int>(l.tasks.size())) {
    throw ShapeError("task: index " + std::to_string(id.task) + " out of range in level " +
                     std::to_string(id.level));
  }
  return l.tasks[static_cast<std::size_t>(id.task)];
}

Task& Problem::task_ref(TaskId id, const char* what) {
  if (id.level < 0 || id.level >= num_levels() || id.task < 0 ||
      id.task >= static_cast<int>(levels_[static_cast<std::size_t>(id.level)].tasks.size())) {
    throw ShapeError(std::string(what) + ": no task " + std::to_string(id.task) + " in level " +
                     std::to_string(id.level));
  }
  return levels_[static_cast<std::size_t>(id.level)].tasks[static_cast<std::size_t>(id.task)];
}

std::string Problem::where(int level, int task) const {
  return "level " + std::to_string(level) + " task " + std::to_string(task);
}

bool Problem::check_columns(Index cols, const std::string& what) const {
  if (cols == n_) return false;
  if (cols == n_full_) return true;
  const std::string expected =
      n_full_ == n_ ? std::to_string(n_) : std::to_string(n_) + " (actuated) or " + std::to_string(n_full_) + " (full model)";
  throw ShapeError(what + ": expected " + expected + " columns, got " + std::to_string(cols));
}

int Problem::add_level() {
  levels_.emplace_back();
  ++version_;
  return num_levels() - 1;
}

TaskId Problem::add_equality(int level, const MatrixIn& A, const VectorIn& b,
                             const VectorIn& weight, const std::string& name) {
  if (level < 0 || level >= num_levels()) {
    throw ShapeError("level: index " + std::to_string(level) + " out of range (" + std::to_string(num_levels()) +
                     " levels)");
  }
  const int index = static_cast<int>(levels_[static_cast<std::size_t>(level)].tasks.size());
  const std::string w = name.empty() ? where(level, index) : name;
  if (A.rows() < 1) throw EmptyLevelError("A (" + w + "): an equality task needs at least one row");
  const bool full = check_columns(A.cols(), "A (" + w + ")");
  require_shape(("b (" + w + ")").c_str(), b.size(), 1, A.rows(), 1);
  require_finite("A (" + w + ")", A);
  require_finite("b (" + w + ")", b);
  if (weight.size() != 0) {
    require_shape(("weight (" + w + ")").c_str(), weight.size(), 1, A.rows(), 1);
    require_finite("weight (" + w + ")", weight);
    if ((weight.array() < 0.0).any()) throw BoundsError("weight (" + w + "): weights must be >= 0");
  }
  Task t;
  t.kind = TaskKind::Equality;
  t.matrix = A;
  t.lower = b;
  t.weight = weight;
  t.full_model = full;
  t.name = w;
  t.revision = next_revision();
  levels_[static_cast<std::size_t>(level)].tasks.push_back(std::move(t));
  ++version_;
  return {level, index};
}

TaskId Problem::add_inequality(int level, const MatrixIn& C, const VectorIn& lower,
                               const VectorIn& upper, const std::string& name) {
  if (level < 0 || level >= num_levels()) {
    throw ShapeError("level: index " + std::to_string(level) + " out of range (" + std::to_string(num_levels()) +
                     " levels)");
  }
  const int index = static_cast<int>(levels_[static_cast<std::size_t>(level)].tasks.size());
  const std::string w = name.empty() ? where(level, index) : name;
  if (C.rows() < 1) throw EmptyLevelError("C (" + w + "): an inequality task needs at least one row");
  const bool full = check_columns(C.cols(), "C (" + w + ")");
  require_shape(("lower (" + w + ")").c_str(), lower.size(), 1, C.rows(), 1);
  require_shape(("upper (" + w + ")").c_str(), upper.size(), 1, C.rows(), 1);
  require_finite("C (" + w + ")", C);
  require_bounds("bounds (" + w + ")", lower, upper);
  Task t;
  t.kind = TaskKind::Inequality;
  t.matrix = C;
  t.lower = lower;
  t.upper = upper;
  t.full_model = full;
  t.name = w;
  t.revision = next_revision();
  levels_[static_cast<std::size_t>(level)].tasks.push_back(std::move(t));
  ++version_;
  return {level, index};
}

// The in-place updates below build their messages only on failure: the success path allocates nothing.
void Problem::set_matrix(TaskId id, const MatrixIn& M) { assign_matrix(id, M, true); }
void Problem::set_matrix(TaskId id, const MatrixIn& M, FiniteRows) { assign_matrix(id, M, false); }
void Problem::set_target(TaskId id, const VectorIn& b) { assign_target(id, b, true); }
void Problem::set_target(TaskId id, const VectorIn& b, FiniteRows) { assign_target(id, b, false); }

void Problem::assign_matrix(TaskId id, const MatrixIn& M, bool check_finite) {
  Task& t = task_ref(id, "set_matrix");
  const char* what = t.kind == TaskKind::Equality ? "A" : "C";
  if (M.rows() != t.matrix.rows() || M.cols() != t.matrix.cols()) {
    require_shape((std::string(what) + " (" + t.name + ")").c_str(), M.rows(), M.cols(), t.matrix.rows(),
                  t.matrix.cols());
  }
  if (check_finite && !all_finite(M)) throw_non_finite(std::string(what) + " (" + t.name + ")");
  copy_into(t.matrix, M);
  t.revision = next_revision();
}

void Problem::assign_target(TaskId id, const VectorIn& b, bool check_finite) {
  Task& t = task_ref(id, "set_target");
  if (t.kind != TaskKind::Equality) throw ShapeError("b (" + t.name + "): the task is an inequality");
  if (b.size() != t.rows()) require_shape(("b (" + t.name + ")").c_str(), b.size(), 1, t.rows(), 1);
  if (check_finite && !all_finite(b)) throw_non_finite("b (" + t.name + ")");
  copy_into(t.lower, b);
}

void Problem::set_weight(TaskId id, const VectorIn& w) {
  Task& t = task_ref(id, "set_weight");
  if (t.kind != TaskKind::Equality) throw ShapeError("weight (" + t.name + "): the task is an inequality");
  if (w.size() != t.rows()) require_shape(("weight (" + t.name + ")").c_str(), w.size(), 1, t.rows(), 1);
  if (!all_finite(w)) throw_non_finite("weight (" + t.name + ")");
  if ((w.array() < 0.0).any()) throw BoundsError("weight (" + t.name + "): weights must be >= 0");
  t.weight = w;
  t.revision = next_revision();
}

void Problem::set_bounds(TaskId id, const VectorIn& lower, const VectorIn& upper) {
  Task& t = task_ref(id, "set_bounds");
  if (t.kind != TaskKind::Inequality) throw ShapeError("lower (" + t.name + "): the task is an equality");
  if (lower.size() != t.rows()) require_shape(("lower (" + t.name + ")").c_str(), lower.size(), 1, t.rows(), 1);
  if (upper.size() != t.rows()) require_shape(("upper (" + t.name + ")").c_str(), upper.size(), 1, t.rows(), 1);
  if (!bounds_ok(lower, upper)) require_bounds("bounds (" + t.name + ")", lower, upper);
  copy_into(t.lower, lower);
  copy_into(t.upper, upper);
}

void Problem::set_variable_bounds(const VectorIn& lower, const VectorIn& upper) {
  require_shape("lower (variable bounds)", lower.size(), 1, n_, 1);
  require_shape("upper (variable bounds)", upper.size(), 1, n_, 1);
  if (!bounds_ok(lower, upper)) require_bounds("variable bounds", lower, upper);
  if (!has_bounds_) ++version_;
  lb_.resize(n_);  // no-op once sized
  ub_.resize(n_);
  copy_into(lb_, lower);
  copy_into(ub_, upper);
  has_bounds_ = true;
}

void Problem::clear_variable_bounds() {
  if (has_bounds_) ++version_;
  has_bounds_ = false;
  lb_.resize(0);
  ub_.resize(0);
}

void Problem::set_actuation(Index n_full, const std::vector<Index>& actuated) {
  if (n_full < n_) {
    throw ShapeError("n_full: the full model must have >= n = " + std::to_string(n_) + " velocities, got " +
                     std::to_string(n_full));
  }
  if (static_cast<Index>(actuated.size()) != n_) {
    throw ShapeError("actuated: expected " + std::to_string(n_) + " indices, got " + std::to_string(actuated.size()));
  }
  std::vector<bool> seen(static_cast<std::size_t>(n_full), false);
  for (Index a : actuated) {
    if (a < 0 || a >= n_full) {
      throw ShapeError("actuated: index " + std::to_string(a) + " out of range [0, " + std::to_string(n_full) + ")");
    }
    if (seen[static_cast<std::size_t>(a)]) throw ShapeError("actuated: index " + std::to_string(a) + " repeated");
    seen[static_cast<std::size_t>(a)] = true;
  }
  for (const Level& l : levels_) {
    for (const Task& t : l.tasks) {
      if (t.full_model) throw ShapeError("set_actuation: call it before adding full-model tasks (" + t.name + ")");
    }
  }
  n_full_ = n_full;
  actuated_ = actuated;
  unactuated_.clear();
  for (Index i = 0; i < n_full; ++i) {
    if (!seen[static_cast<std::size_t>(i)]) unactuated_.push_back(i);
  }
  zeta_u_dot_ = VectorXd::Zero(n_full - n_);
  unactuated_at_rest_ = true;
  ++version_;
}

void Problem::set_unactuated_velocity(const VectorIn& zeta_u_dot) {
  require_shape("zeta_u_dot", zeta_u_dot.size(), 1, n_full_ - n_, 1);
  if (!all_finite(zeta_u_dot)) throw_non_finite("zeta_u_dot");
  zeta_u_dot_ = zeta_u_dot;
  unactuated_at_rest_ = (zeta_u_dot_.array() == 0.0).all();
}

void Problem::set_vehicle_dofs(const std::vector<bool>& is_vehicle) {
  if (static_cast<Index>(is_vehicle.size()) != n_) {
    throw ShapeError("is_vehicle: expected " + std::to_string(n_) + " flags, got " + std::to_string(is_vehicle.size()));
  }
  is_vehicle_ = is_vehicle;
}

void Problem::set_joint_state(const VectorIn& q, const VectorIn& q_lower,
                              const VectorIn& q_upper) {
  require_shape("q", q.size(), 1, n_, 1);
  require_shape("q_lower", q_lower.size(), 1, n_, 1);
  require_shape("q_upper", q_upper.size(), 1, n_, 1);
  if (!all_finite(q)) throw_non_finite("q");
  for (Index j = 0; j < n_; ++j) {
    const bool vehicle = !is_vehicle_.empty() && is_vehicle_[static_cast<std::size_t>(j)];
    if (vehicle) continue;
    if (!std::isfinite(q_lower[j]) || !std::isfinite(q_upper[j])) {
      throw NonFiniteError("q_lower/q_upper: arm DOF " + std::to_string(j) +
                           " needs finite limits (seed 002 eq 22)");
    }
    if (!(q_lower[j] < q_upper[j])) {
      throw BoundsError("q_lower/q_upper: arm DOF " + std::to_string(j) + " needs q_lower < q_upper");
    }
  }
  if (q_.size() != n_) {
    q_.resize(n_);
    q_lower_.resize(n_);
    q_upper_.resize(n_);
  }
  q_ = q;
  q_lower_ = q_lower;
  q_upper_ = q_upper;
  has_joint_state_ = true;
}

Index Problem::equality_rows(int level) const {
  Index m = 0;
  for (const Task& t : this->level(level).tasks) m += t.kind == TaskKind::Equality ? t.rows() : 0;
  return m;
}

Index Problem::inequality_rows(int level) const {
  Index m = 0;
  for (const Task& t : this->level(level).tasks) m += t.kind == TaskKind::Inequality ? t.rows() : 0;
  return m;
}

Index Problem::total_inequality_rows() const {
  Index m = 0;
  for (int l = 0; l < num_levels(); ++l) m += inequality_rows(l);
  return m;
}

}  // namespace aeroqp::hqp
