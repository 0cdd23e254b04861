// Python bindings of the infeasibility attribution (aeroqp/hqp/conflicts.hpp): aeroqp._core.explain_conflicts
// and its result types. aq.HQP.conflicts() is the user-facing entry point.
#include <string>

#include "aeroqp/hqp/conflicts.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

void bind_conflicts(py::module_& m) {
  using namespace aeroqp::hqp;
  py::class_<RowRef>(m, "HqpRowRef", "A row of a hierarchy: level (-1 = variable bound), task, row, value.")
      .def_readonly("level", &RowRef::level, "Level of the row (int; -1: a variable bound).")
      .def_readonly("task", &RowRef::task, "Index of the task within its level (int).")
      .def_readonly("row", &RowRef::row, "Row within the task, or the variable index of a bound (int).")
      .def_readonly("value", &RowRef::value,
                    "Violation (a violated row; units of the row) or multiplier (a blocking row).")
      .def("__repr__", [](const RowRef& r) {
        const std::string where = r.level < 0 ? "bound x[" + std::to_string(r.row) + "]"
                                              : "level " + std::to_string(r.level) + " task " +
                                                    std::to_string(r.task) + " row " + std::to_string(r.row);
        return "<" + where + ": " + std::to_string(r.value) + ">";
      });
  py::class_<LevelConflict>(m, "HqpLevelConflict",
                            "An unsatisfied level: its violated rows (value = violation) and the higher-level "
                            "rows / bounds that block it (value = multiplier); internal: its rows contradict "
                            "each other.")
      .def_readonly("level", &LevelConflict::level, "The unsatisfied level (int).")
      .def_readonly("violated", &LevelConflict::violated, "Its violated rows (list of HqpRowRef, value = violation).")
      .def_readonly("blocking", &LevelConflict::blocking,
                    "Higher-level rows and variable bounds that block it (list of HqpRowRef, value = multiplier).")
      .def_readonly("internal", &LevelConflict::internal, "Whether the level's own rows contradict each other.");
  m.def("explain_conflicts", &explain_conflicts, py::arg("problem"), py::arg("results"), py::arg("tol") = 1e-6,
        "The conflicts of every unsatisfied level of the last solve (aeroqp/hqp/conflicts.hpp).");
}

}  // namespace aeroqp::bindings
