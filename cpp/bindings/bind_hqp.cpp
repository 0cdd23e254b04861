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
  m.def("backend_from_string", &backend_from_string, py::arg("name"));

  py::class_<ActivationSettings>(m, "ActivationSettings", "seed 002 eq 17-18 margins, gain and period.")
      .def(py::init<>())
      .def_readwrite("alpha", &ActivationSettings::alpha)
      .def_readwrite("delta", &ActivationSettings::delta)
      .def_readwrite("gain", &ActivationSettings::gain)
      .def_readwrite("dt", &ActivationSettings::dt);
  py::class_<RedundancySettings>(m, "RedundancySettings", "seed 002 Algorithm 1 options.")
      .def(py::init<>())
      .def_readwrite("enabled", &RedundancySettings::enabled)
      .def_readwrite("epsilon", &RedundancySettings::epsilon)
      .def_readwrite("main_level", &RedundancySettings::main_level)
      .def_readwrite("lock_gain", &RedundancySettings::lock_gain);
  py::class_<CascadeSettings>(m, "CascadeSettings", "proxqp accuracy of the reference cascade.")
      .def(py::init<>())
      .def_readwrite("eps_abs", &CascadeSettings::eps_abs)
      .def_readwrite("max_iter", &CascadeSettings::max_iter)
      .def_readwrite("max_iter_in", &CascadeSettings::max_iter_in);
  py::class_<Settings>(m, "HqpSettings", "Settings of the hierarchical solver (see aeroqp/hqp/settings.hpp).")
      .def(py::init<>())
      .def_readwrite("backend", &Settings::backend)
      .def_readwrite("auto_max_variables", &Settings::auto_max_variables)
      .def_readwrite("rank_tol", &Settings::rank_tol)
      .def_readwrite("truncation", &Settings::truncation)
      .def_readwrite("damping", &Settings::damping)
      .def_readwrite("metric", &Settings::metric)
      .def_readwrite("feasibility_tol", &Settings::feasibility_tol)
      .def_readwrite("slack_tol", &Settings::slack_tol)
      .def_readwrite("satisfied_tol", &Settings::satisfied_tol)
      .def_readwrite("max_iterations", &Settings::max_iterations)
      .def_readwrite("minimize_norm", &Settings::minimize_norm)
      .def_readwrite("warm_start", &Settings::warm_start)
      .def_readwrite("cascade", &Settings::cascade)
      .def_readwrite("activation", &Settings::activation)
      .def_readwrite("redundancy", &Settings::redundancy);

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
      .def_property_readonly(
          "status", [](const Results& r) { return std::string(to_string(r.status)); },
          "'solved', 'max_iterations' or 'numerical_failure'.")
      .def_property_readonly(
          "backend", [](const Results& r) { return std::string(to_string(r.backend)); },
          "The backend that ran.");

  py::class_<Problem>(m, "HqpProblem", "A strict hierarchy of equality and inequality tasks over n variables.")
      .def(py::init<Index>(), py::arg("n"))
      .def_property_readonly("n", &Problem::n)
      .def_property_readonly("n_full", &Problem::n_full)
      .def_property_readonly("num_levels", &Problem::num_levels)
      .def("add_level", &Problem::add_level)
      .def(
          "add_equality",
          [](Problem& p, int level, const MatrixIn& A, const VectorIn& b, const std::optional<VectorXd>& weight,
             const std::string& name) {
            const TaskId id = p.add_equality(level, A, b, weight ? VectorIn(*weight) : VectorIn(VectorXd()), name);
            return py::make_tuple(id.level, id.task);
          },
          py::arg("level"), py::arg("A"), py::arg("b"), py::arg("weight") = py::none(), py::arg("name") = "")
      .def(
          "add_inequality",
          [](Problem& p, int level, const MatrixIn& C, const VectorIn& lower, const VectorIn& upper,
             const std::string& name) {
            const TaskId id = p.add_inequality(level, C, lower, upper, name);
            return py::make_tuple(id.level, id.task);
          },
          py::arg("level"), py::arg("C"), py::arg("lower"), py::arg("upper"), py::arg("name") = "")
      .def(
          "set_matrix", [](Problem& p, const py::tuple& t, const MatrixIn& M) { p.set_matrix(task_id(t), M); },
          py::arg("task"), py::arg("matrix"))
      .def(
          "set_target", [](Problem& p, const py::tuple& t, const VectorIn& b) { p.set_target(task_id(t), b); },
          py::arg("task"), py::arg("b"))
      .def(
          "set_weight", [](Problem& p, const py::tuple& t, const VectorIn& w) { p.set_weight(task_id(t), w); },
          py::arg("task"), py::arg("weight"))
      .def(
          "set_bounds",
          [](Problem& p, const py::tuple& t, const VectorIn& lo, const VectorIn& up) { p.set_bounds(task_id(t), lo, up); },
          py::arg("task"), py::arg("lower"), py::arg("upper"))
      .def("set_variable_bounds", &Problem::set_variable_bounds, py::arg("lower"), py::arg("upper"))
      .def("clear_variable_bounds", &Problem::clear_variable_bounds)
      .def_property_readonly("has_variable_bounds", &Problem::has_variable_bounds)
      .def("set_actuation", &Problem::set_actuation, py::arg("n_full"), py::arg("actuated"))
      .def_property_readonly("actuated", &Problem::actuated)
      .def_property_readonly("unactuated", &Problem::unactuated)
      .def("set_unactuated_velocity", &Problem::set_unactuated_velocity, py::arg("zeta_u_dot"))
      .def("set_vehicle_dofs", &Problem::set_vehicle_dofs, py::arg("is_vehicle"))
      .def("set_joint_state", &Problem::set_joint_state, py::arg("q"), py::arg("q_lower"), py::arg("q_upper"))
      .def("equality_rows", &Problem::equality_rows, py::arg("level"))
      .def("inequality_rows", &Problem::inequality_rows, py::arg("level"));

  py::class_<Solver>(m, "HqpSolver", "Sizes itself on the first solve, then solves without allocating.")
      .def(py::init<>())
      .def(py::init<const Settings&>(), py::arg("settings"))
      .def_readwrite("settings", &Solver::settings)
      .def("setup", &Solver::setup, py::arg("problem"))
      .def("solve", &Solver::solve, py::arg("problem"), py::return_value_policy::reference_internal,
           py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("results", &Solver::results, py::return_value_policy::reference_internal)
      .def("reset", &Solver::reset);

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
