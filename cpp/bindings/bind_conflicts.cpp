// Python bindings of the infeasibility attribution (aeroqp/hqp/conflicts.hpp): aeroqp._core.explain_conflicts
// and its result types. aq.HQP.conflicts() is the user-facing entry point.
#include <string>

#include "aeroqp/hqp/conflicts.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

void bind_conflicts(py::module_& m) {
  using namespace aeroqp::hqp;
  py::class_<RowRef>(m, "HqpRowRef", "A row of a hierarchy: level (-1 = variable bound), task, row, value.")
      .def_readonly("level", &RowRef::level)
      .def_readonly("task", &RowRef::task)
      .def_readonly("row", &RowRef::row)
      .def_readonly("value", &RowRef::value)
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
      .def_readonly("level", &LevelConflict::level)
      .def_readonly("violated", &LevelConflict::violated)
      .def_readonly("blocking", &LevelConflict::blocking)
      .def_readonly("internal", &LevelConflict::internal);
  m.def("explain_conflicts", &explain_conflicts, py::arg("problem"), py::arg("results"), py::arg("tol") = 1e-6,
        "The conflicts of every unsatisfied level of the last solve (aeroqp/hqp/conflicts.hpp).");
}

}  // namespace aeroqp::bindings
