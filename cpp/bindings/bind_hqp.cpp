// Python bindings of the hierarchical solvers (aeroqp._core.Hqp*). Matrices pass as Eigen::Ref with
// arbitrary strides (C- or F-ordered numpy float64 arrays without a copy); solve() releases the GIL.
#include <pybind11/numpy.h>

#include "aeroqp/errors.hpp"
#include "aeroqp/hqp/redundancy.hpp"
#include "aeroqp/hqp/solver.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

namespace {
using namespace aeroqp::hqp;

py::array_t<std::int8_t> int8_array(const std::vector<std::int8_t>& v) {
  py::array_t<std::int8_t> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

TaskId task_id(const py::tuple& t) {
  if (t.size() != 2) throw ShapeError("task: expected a (level, index) pair");
  return {t[0].cast<int>(), t[1].cast<int>()};
}
}  // namespace

void bind_hqp(py::module_& m) {
  py::enum_<Backend>(m, "Backend")
      .value("auto", Backend::Auto)
      .value("active_set", Backend::ActiveSet)
      .value("cascade", Backend::Cascade)
      .value("recursion", Backend::Recursion)
      .value("nsb", Backend::Nsb)
      .value("activation", Backend::Activation);
  m.def("backend_from_string", &backend_from_string, py::arg("name"),
        "The Backend called name ('auto', 'active_set', 'cascade', 'recursion', 'nsb', 'activation'); "
        "UnknownNameError otherwise.");

  py::class_<ActivationSettings>(m, "ActivationSettings", "seed 002 eq 17-18 margins, gain and period.")
      .def(py::init<>(), "The defaults: alpha 0.05, delta 0.10, gain 1 1/s, dt 0.01 s (see settings.hpp).")
      .def_readwrite("alpha", &ActivationSettings::alpha,
                     "Activation margin (units of the task value): a row activates when its room is <= alpha.")
      .def_readwrite("delta", &ActivationSettings::delta,
                     "Deactivation margin (> alpha): an active row deactivates once its room is >= delta.")
      .def_readwrite("gain", &ActivationSettings::gain,
                     "Gain K (1/s) of an active row: target c x = K (room - delta), seed 002 eq 16.")
      .def_readwrite("dt", &ActivationSettings::dt, "Control period (s) converting velocity bounds to room.");
  py::class_<RedundancySettings>(m, "RedundancySettings", "seed 002 Algorithm 1 options.")
      .def(py::init<>(), "The defaults: disabled, epsilon 0.95, main_level -1, lock_gain 1 1/s.")
      .def_readwrite("enabled", &RedundancySettings::enabled, "Whether Algorithm 1 runs at every solve (bool).")
      .def_readwrite("epsilon", &RedundancySettings::epsilon,
                     "Threshold on the main-task Jacobian entries (seed 002: ~0.95; dimensionless).")
      .def_readwrite("main_level", &RedundancySettings::main_level,
                     "User level of the main task (-1: the last level); the locks go just above it.")
      .def_readwrite("lock_gain", &RedundancySettings::lock_gain,
                     "Gain (1/s) of a lock: x_j = lock_gain (q_lock - q_j).");
  py::class_<CascadeSettings>(m, "CascadeSettings", "proxqp accuracy of the reference cascade.")
      .def(py::init<>(), "The defaults: eps_abs 1e-10, max_iter 500, max_iter_in 100.")
      .def_readwrite("eps_abs", &CascadeSettings::eps_abs, "proxqp absolute accuracy (units of the rows).")
      .def_readwrite("max_iter", &CascadeSettings::max_iter,
                     "proxqp outer (augmented-Lagrangian) iterations per level (int).")
      .def_readwrite("max_iter_in", &CascadeSettings::max_iter_in,
                     "proxqp inner iterations per outer one (int).");
  py::class_<Settings>(m, "HqpSettings", "Settings of the hierarchical solver (see aeroqp/hqp/settings.hpp).")
      .def(py::init<>(), "The defaults of aeroqp/hqp/settings.hpp.")
      .def_readwrite("backend", &Settings::backend, "Backend: which solver handles the hierarchy (default auto).")
      .def_readwrite("auto_max_variables", &Settings::auto_max_variables,
                     "auto picks active_set up to this many variables, cascade above (int).")
      .def_readwrite("rank_tol", &Settings::rank_tol,
                     "Relative norm above which a projected direction counts as independent (dimensionless).")
      .def_readwrite("truncation", &Settings::truncation,
                     "Truncated projectors: singular values / pivots below this absolute value are dropped (0: "
                     "exact).")
      .def_readwrite("damping", &Settings::damping, "DampingSettings of each level's step.")
      .def_readwrite("metric", &Settings::metric,
                     "Diagonal metric on the variables (n,; > 0; empty: identity) of the damping and of the "
                     "final minimum norm |x|_W.")
      .def_readwrite("feasibility_tol", &Settings::feasibility_tol,
                     "Primal tolerance on constraints, relative to the row norm.")
      .def_readwrite("slack_tol", &Settings::slack_tol,
                     "A level's inequality row violated by more than this is frozen at its value (row units).")
      .def_readwrite("satisfied_tol", &Settings::satisfied_tol,
                     "A level is satisfied when its residual is <= satisfied_tol x its scale (relative).")
      .def_readwrite("max_iterations", &Settings::max_iterations,
                     "Active-set iterations per level (int; 0: automatic, 5 (n + rows) + 20).")
      .def_readwrite("minimize_norm", &Settings::minimize_norm,
                     "Resolve the freedom left after the last level with min |x|_W (bool).")
      .def_readwrite("warm_start", &Settings::warm_start,
                     "Reuse the previous cycle's active set (active_set) or iterate (cascade) (bool).")
      .def_readwrite("cascade", &Settings::cascade, "CascadeSettings of the proxqp reference cascade.")
      .def_readwrite("activation", &Settings::activation, "ActivationSettings of the activation backend.")
      .def_readwrite("redundancy", &Settings::redundancy,
                     "RedundancySettings of seed 002 Algorithm 1 (automatic redundancy reduction).");

  py::class_<Results>(m, "HqpResults", "What a hierarchical solve returns.")
      .def_property_readonly(
          "x", [](const Results& r) { return Eigen::VectorXd(r.x); }, "The solution x (n,).")
      .def_property_readonly(
          "level_residuals", [](const Results& r) { return Eigen::VectorXd(r.level_residual); },
          "Per level (num_levels,): sqrt(sum w_i (a_i x - b_i)^2 + sum dist(c_j x, [l_j, u_j])^2).")
      .def_property_readonly(
          "level_scales", [](const Results& r) { return Eigen::VectorXd(r.level_scale); },
          "Per level (num_levels,): |A|_F |x| + |b| over its rows; a level is satisfied when its residual is "
          "<= satisfied_tol x this scale.")
      .def_property_readonly("level_status",
                             [](const Results& r) {
                               py::list out;
                               for (LevelStatus st : r.level_status) out.append(to_string(st));
                               return out;
                             },
                             "Per level: 'satisfied', 'best_effort' (equalities not met) or 'infeasible'.")
      .def_property_readonly(
          "level_damping", [](const Results& r) { return Eigen::VectorXd(r.level_damping); },
          "Per level (num_levels,): the damping factor of its step.")
      .def_property_readonly(
          "level_iterations", [](const Results& r) { return Eigen::VectorXi(r.level_iterations); },
          "Per level (num_levels,): active-set / proxqp iterations or recomputations.")
      .def_property_readonly(
          "active", [](const Results& r) { return int8_array(r.active); },
          "Per inequality row (level and task order): -1 at its lower bound, +1 at its upper, 0 inside.")
      .def_property_readonly(
          "bound_active", [](const Results& r) { return int8_array(r.bound_active); },
          "Per variable (n,): -1 at its lower bound, +1 at its upper bound, 0 inside.")
      .def_property_readonly(
          "locked", [](const Results& r) { return std::vector<Index>(r.locked); },
          "Variables locked by seed 002 Algorithm 1 this cycle.")
      .def_readonly("manipulability", &Results::manipulability,
                    "Seed 002 eq 21 of the main task (with redundancy reduction on).")
      .def_readonly("iterations", &Results::iterations, "Sum of level_iterations.")
      .def_readonly("solve_time_us", &Results::solve_time_us,
                    "Wall-clock time of the C++ solve that filled these results (us, steady_clock; no Python, "
                    "argument conversion or GIL in it).")
      .def_property_readonly(
          "status", [](const Results& r) { return std::string(to_string(r.status)); },
          "'solved', 'max_iterations' or 'numerical_failure'.")
      .def_property_readonly(
          "backend", [](const Results& r) { return std::string(to_string(r.backend)); },
          "The backend that ran.");

  py::class_<Problem>(m, "HqpProblem", "A strict hierarchy of equality and inequality tasks over n variables.")
      .def(py::init<Index>(), py::arg("n"), "An empty hierarchy over n variables x.")
      .def_property_readonly("n", &Problem::n, "Number of variables x (the actuated velocities).")
      .def_property_readonly("n_full", &Problem::n_full,
                             "Columns of a full-model task (n_dof after set_actuation, else n).")
      .def_property_readonly("num_levels", &Problem::num_levels, "Number of priority levels.")
      .def("add_level", &Problem::add_level, "Appends an empty level below the others; returns its index.")
      .def(
          "add_equality",
          [](Problem& p, int level, const MatrixIn& A, const VectorIn& b, const std::optional<VectorXd>& weight,
             const std::string& name) {
            const TaskId id = p.add_equality(level, A, b, weight ? VectorIn(*weight) : VectorIn(VectorXd()), name);
            return py::make_tuple(id.level, id.task);
          },
          py::arg("level"), py::arg("A"), py::arg("b"), py::arg("weight") = py::none(), py::arg("name") = "",
          "Adds A x = b to level (A: rows x n, or rows x n_full over the full model; b: rows,; weight: rows "
          "entries >= 0, None: ones); returns the task id (level, index).")
      .def(
          "add_inequality",
          [](Problem& p, int level, const MatrixIn& C, const VectorIn& lower, const VectorIn& upper,
             const std::string& name) {
            const TaskId id = p.add_inequality(level, C, lower, upper, name);
            return py::make_tuple(id.level, id.task);
          },
          py::arg("level"), py::arg("C"), py::arg("lower"), py::arg("upper"), py::arg("name") = "",
          "Adds lower <= C x <= upper to level (C: rows x n or rows x n_full; lower, upper: rows,, +-inf "
          "allowed, lower <= upper); returns the task id (level, index).")
      .def(
          "set_matrix", [](Problem& p, const py::tuple& t, const MatrixIn& M) { p.set_matrix(task_id(t), M); },
          py::arg("task"), py::arg("matrix"), "Replaces the A / C of task (level, index) in place (same shape).")
      .def(
          "set_target", [](Problem& p, const py::tuple& t, const VectorIn& b) { p.set_target(task_id(t), b); },
          py::arg("task"), py::arg("b"), "Replaces the b (rows,) of equality task (level, index) in place.")
      .def(
          "set_weight", [](Problem& p, const py::tuple& t, const VectorIn& w) { p.set_weight(task_id(t), w); },
          py::arg("task"), py::arg("weight"), "Per-row weights (rows,; >= 0) of equality task (level, index).")
      .def(
          "set_bounds",
          [](Problem& p, const py::tuple& t, const VectorIn& lo, const VectorIn& up) { p.set_bounds(task_id(t), lo, up); },
          py::arg("task"), py::arg("lower"), py::arg("upper"),
          "Replaces the bounds (rows, each) of inequality task (level, index) in place.")
      .def("set_variable_bounds", &Problem::set_variable_bounds, py::arg("lower"), py::arg("upper"),
           "Hard bounds lower <= x <= upper (n, each; +-inf allowed) above every level.")
      .def("clear_variable_bounds", &Problem::clear_variable_bounds, "Removes the variable bounds.")
      .def_property_readonly("has_variable_bounds", &Problem::has_variable_bounds,
                             "Whether variable bounds are set (bool).")
      .def("set_actuation", &Problem::set_actuation, py::arg("n_full"), py::arg("actuated"),
           "Full model of n_full velocities of which actuated (n distinct indices) are the variables x; the "
           "others are the non-actuated velocities zeta_u_dot. Only before full-model tasks are added.")
      .def_property_readonly("actuated", &Problem::actuated,
                             "Indices of the variables in the full model (list of n int).")
      .def_property_readonly("unactuated", &Problem::unactuated,
                             "Indices of the non-actuated velocities in the full model (list of n_full - n int).")
      .def("set_unactuated_velocity", &Problem::set_unactuated_velocity, py::arg("zeta_u_dot"),
           "The non-actuated velocities zeta_u_dot (n_full - n,; m/s, rad/s), moved to the right-hand side "
           "(seed 000 eq 12).")
      .def("set_vehicle_dofs", &Problem::set_vehicle_dofs, py::arg("is_vehicle"),
           "Which variables are vehicle DOF (n bools; never locked by seed 002 Algorithm 1).")
      .def("set_joint_state", &Problem::set_joint_state, py::arg("q"), py::arg("q_lower"), py::arg("q_upper"),
           "Positions q and limits q_lower, q_upper of the variables (n, each; rad or m; arm entries finite, "
           "q_lower < q_upper) for seed 002 Algorithm 1 / eq 22.")
      .def("equality_rows", &Problem::equality_rows, py::arg("level"),
           "Number of equality rows of level (int).")
      .def("inequality_rows", &Problem::inequality_rows, py::arg("level"),
           "Number of inequality rows of level (int).");

  py::class_<Solver>(m, "HqpSolver", "Sizes itself on the first solve, then solves without allocating.")
      .def(py::init<>(), "A solver with the default HqpSettings.")
      .def(py::init<const Settings&>(), py::arg("settings"), "A solver with these HqpSettings.")
      .def_readwrite("settings", &Solver::settings, "The HqpSettings (changes apply at the next solve).")
      .def("setup", &Solver::setup, py::arg("problem"),
           "Sizes the workspace for problem's structure (solve does it when the structure changed).")
      .def("solve", &Solver::solve, py::arg("problem"), py::return_value_policy::reference_internal,
           py::call_guard<py::gil_scoped_release>(),
           "Solves problem (GIL released); returns the HqpResults, a view valid until the next solve.")
      .def_property_readonly("results", &Solver::results, py::return_value_policy::reference_internal,
                             "HqpResults of the last solve.")
      .def("reset", &Solver::reset, "Forgets the warm starts, activation states and locks.");

  m.def("locking_cost", &locking_cost, py::arg("vehicle"), py::arg("q"), py::arg("q_lower"), py::arg("q_upper"),
        "seed 002 eq 22.");
  m.def(
      "select_locks",
      [](const Eigen::Ref<const Eigen::MatrixXd>& J, double epsilon, const Eigen::Ref<const Eigen::VectorXd>& cost) {
        std::vector<std::int8_t> locked(static_cast<std::size_t>(J.cols()), 0);
        std::vector<Index> scratch(static_cast<std::size_t>(J.cols()), 0);
        select_locks(J, epsilon, cost, locked, scratch);
        std::vector<Index> out;
        for (std::size_t j = 0; j < locked.size(); ++j) {
          if (locked[j]) out.push_back(static_cast<Index>(j));
        }
        return out;
      },
      py::arg("J"), py::arg("epsilon"), py::arg("cost"), "seed 002 Algorithm 1: the DOF to lock.");
}

}  // namespace aeroqp::bindings
