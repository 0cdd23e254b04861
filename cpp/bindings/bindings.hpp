#pragma once
// Declarations of the per-layer binding functions assembled in module.cpp
// (one bind_<layer>(m) per file bind_<layer>.cpp). std::invalid_argument maps to ValueError,
// std::out_of_range to IndexError (pybind11 defaults); python/aeroqp/errors.py refines them.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace aeroqp::bindings {
namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_tasks(py::module_& m);
void bind_planning(py::module_& m);
void bind_linalg(py::module_& m);
void bind_hqp(py::module_& m);
void bind_control(py::module_& m);
void bind_conflicts(py::module_& m);
}  // namespace aeroqp::bindings
