#pragma once
// Fast, copy-free NumPy argument handling for the hot-path bindings. pybind11's Eigen::Ref caster costs
// several hundred ns per argument; these helpers check dtype / layout / shape directly on the buffer and map
// it with Eigen::Map (~tens of ns). Arguments that are not float64 and contiguous are converted once (input
// arrays) or rejected with a ShapeError naming the argument (output arrays, which must be written in place).
#include <string>

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "aeroqp/errors.hpp"

namespace aeroqp::bindings {
namespace py = pybind11;

/// `obj` converted to the float64 array type `Array` (an empty object when NumPy cannot convert it). Only
/// real numbers convert: complex, boolean, string and object arrays raise ShapeError naming `what` instead
/// of being cast silently (NumPy would drop an imaginary part or turn True into 1.0).
template <class Array>
py::object converted(const py::handle& obj, const char* what) {
  const py::array natural = py::array::ensure(obj);
  if (!natural) {
    PyErr_Clear();
    return {};
  }
  const char kind = natural.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw ShapeError(std::string(what) + ": expected a float64 array of real numbers, got dtype " +
                     py::str(natural.dtype()).cast<std::string>());
  }
  return Array::ensure(natural);
}

/// A read-only float64 vector view of `obj`. `keep` (initially empty) receives a converted copy when `obj` is
/// not a contiguous float64 array; it must outlive the view.
inline Eigen::Map<const Eigen::VectorXd> input_vector(const py::handle& obj, py::object& keep, const char* what) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  keep = Array::check_(obj) ? py::reinterpret_borrow<py::object>(obj) : converted<Array>(obj, what);
  if (!keep) {
    PyErr_Clear();
    throw ShapeError(std::string(what) + ": expected a float64 vector");
  }
  const auto a = py::reinterpret_borrow<py::array_t<double>>(keep);
  if (a.ndim() != 1) {
    throw ShapeError(std::string(what) + ": expected a 1-D array, got " + std::to_string(a.ndim()) + " dimensions");
  }
  return {a.data(), a.shape(0)};
}

/// A read-only column-major float64 matrix view of `obj` (converted into `keep` when needed, as above).
inline Eigen::Map<const Eigen::MatrixXd> input_matrix(const py::handle& obj, py::object& keep, const char* what) {
  using Array = py::array_t<double, py::array::f_style | py::array::forcecast>;
  keep = Array::check_(obj) ? py::reinterpret_borrow<py::object>(obj) : converted<Array>(obj, what);
  if (!keep) {
    PyErr_Clear();
    throw ShapeError(std::string(what) + ": expected a float64 matrix");
  }
  const auto a = py::reinterpret_borrow<py::array_t<double>>(keep);
  if (a.ndim() != 2) {
    throw ShapeError(std::string(what) + ": expected a 2-D array, got " + std::to_string(a.ndim()) + " dimensions");
  }
  return {a.data(), a.shape(0), a.shape(1)};
}

/// A writable view of a float64, C-contiguous 1-D array `obj` of `size` entries (a caller's output buffer).
inline Eigen::Map<Eigen::VectorXd> output_vector(const py::handle& obj, Eigen::Index size, const char* what) {
  using Array = py::array_t<double, py::array::c_style>;
  if (!Array::check_(obj)) throw ShapeError(std::string(what) + ": expected a contiguous float64 array");
  auto a = py::reinterpret_borrow<py::array_t<double>>(obj);
  if (a.ndim() != 1 || a.shape(0) != size || !a.writeable()) {
    throw ShapeError(std::string(what) + ": expected a writable 1-D array of " + std::to_string(size) + " entries");
  }
  return {a.mutable_data(), size};
}

/// A writable view of a float64, Fortran-ordered (column-major) 2-D array `obj`.
inline Eigen::Map<Eigen::MatrixXd> output_matrix(const py::handle& obj, const char* what) {
  using Array = py::array_t<double, py::array::f_style>;
  if (!Array::check_(obj)) {
    throw ShapeError(std::string(what) + ": expected a float64 Fortran-ordered (order='F') array");
  }
  auto a = py::reinterpret_borrow<py::array_t<double>>(obj);
  if (a.ndim() != 2 || !a.writeable()) throw ShapeError(std::string(what) + ": expected a writable 2-D array");
  return {a.mutable_data(), a.shape(0), a.shape(1)};
}

}  // namespace aeroqp::bindings
