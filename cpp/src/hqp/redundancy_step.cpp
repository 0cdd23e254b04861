// seed 002 Algorithm 1 run every cycle on the main task: lock tasks (nominal x_j = gain (q_lock - q_j))
// are written into the lock level injected just above the main level.
#include "aeroqp/errors.hpp"
#include "aeroqp/hqp/redundancy.hpp"
#include "internal.hpp"

namespace aeroqp::hqp::detail {

namespace {
int main_level(const Settings& s, const Problem& p) {
  return s.redundancy.main_level < 0 ? p.num_levels() - 1 : s.redundancy.main_level;
}
}  // namespace

void setup_redundancy(const Problem& p, Workspace& w) {
  RedundancyWork& r = w.red;
  const Index n = p.n();
  const int main = w.main_level < 0 ? p.num_levels() - 1 : w.main_level;
  const Index m = p.equality_rows(main);
  if (m < 1) {
    throw EmptyLevelError("settings.redundancy.main_level: level " + std::to_string(main) +
                          " has no equality task to monitor (seed 002 Algorithm 1)");
  }
  r.J_main.setZero(m, n);
  r.mom = linalg::Manipulability(m, n);
  r.cost.setZero(n);
  r.q_lock.setZero(n);
  r.locked.assign(static_cast<std::size_t>(n), 0);
  r.was_locked.assign(static_cast<std::size_t>(n), 0);
  r.candidates.assign(static_cast<std::size_t>(n), 0);
}

void update_locks(const Problem& p, const Settings& s, Workspace& w, Results& res) {
  RedundancyWork& r = w.red;
  const Index n = p.n();
  if (!p.has_joint_state()) {
    throw ModelError("redundancy reduction needs the joint positions and limits (Problem::set_joint_state)");
  }
  // Main-task Jacobian in the actuated variables (unweighted, unscaled).
  Index row = 0;
  for (const Task& t : p.level(main_level(s, p)).tasks) {
    if (t.kind != TaskKind::Equality) continue;
    for (Index i = 0; i < t.rows(); ++i, ++row) {
      for (Index j = 0; j < n; ++j) {
        r.J_main(row, j) = t.full_model ? t.matrix(i, p.actuated()[static_cast<std::size_t>(j)]) : t.matrix(i, j);
      }
    }
  }
  res.manipulability = r.mom(r.J_main);  // seed 002 eq 21
  const auto& vehicle = p.vehicle_dofs();
  for (Index j = 0; j < n; ++j) {
    const bool v = !vehicle.empty() && vehicle[static_cast<std::size_t>(j)];
    r.cost[j] = locking_cost(v, p.q()[j], p.q_lower()[j], p.q_upper()[j]);
  }
  select_locks(r.J_main, s.redundancy.epsilon, r.cost, r.locked, r.candidates);
  EffectiveLevel& lock = w.levels[static_cast<std::size_t>(w.lock_level)];
  w.E.middleRows(lock.eq_begin, lock.eq_rows).setZero();
  w.f.segment(lock.eq_begin, lock.eq_rows).setZero();
  w.E_norm.segment(lock.eq_begin, lock.eq_rows).setZero();
  res.locked.clear();
  Index k = 0;
  for (Index j = 0; j < n; ++j) {
    const std::size_t sj = static_cast<std::size_t>(j);
    if (!r.locked[sj]) {
      r.was_locked[sj] = 0;
      continue;
    }
    if (!r.was_locked[sj]) r.q_lock[j] = p.q()[j];  // position at the time of locking
    r.was_locked[sj] = 1;
    res.locked.push_back(j);
    // Nominal task on DOF j in scaled variables: x_j = scale_j y_j.
    w.E(lock.eq_begin + k, j) = w.scale[j];
    w.E_norm[lock.eq_begin + k] = w.scale[j];
    w.f[lock.eq_begin + k] = s.redundancy.lock_gain * (r.q_lock[j] - p.q()[j]);
    ++k;
  }
  lock.eq_used = k;
}

}  // namespace aeroqp::hqp::detail
