// The pybind11 module aeroqp._core. Each layer binds itself in its own file (bind_<layer>.cpp) through a
// function declared in bindings.hpp; this file only assembles them.
#include "aeroqp/version.hpp"
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "aeroqp C++ kernel: floating-base kinematics, tasks and strict hierarchical QP solvers.";
  m.attr("__version__") = aeroqp::version();
  aeroqp::bindings::bind_errors(m);
  aeroqp::bindings::bind_kinematics(m);
  aeroqp::bindings::bind_tasks(m);
  aeroqp::bindings::bind_planning(m);
  aeroqp::bindings::bind_linalg(m);
  aeroqp::bindings::bind_hqp(m);
  aeroqp::bindings::bind_control(m);
  aeroqp::bindings::bind_conflicts(m);
}
