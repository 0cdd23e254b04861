// Python bindings of the linear-algebra layer: damped least squares, projectors, manipulability.
#include "aeroqp/errors.hpp"
#include "aeroqp/linalg/dls.hpp"
#include "aeroqp/linalg/manipulability.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

void bind_linalg(py::module_& m) {
  using namespace aeroqp::linalg;
  py::enum_<DampingMode>(m, "DampingMode")
      .value("none", DampingMode::None)
      .value("constant", DampingMode::Constant)
      .value("variable", DampingMode::Variable);
  py::class_<DampingSettings>(m, "DampingSettings", "Damping of least-squares steps (seed 002 IV-E).")
      .def(py::init<>())
      .def_readwrite("mode", &DampingSettings::mode, "DampingMode: None, Constant lambda, or Variable (grows as sigma_min falls below sigma_threshold).")
      .def_readwrite("lambda_", &DampingSettings::lambda, "Constant damping factor lambda (dimensionless, >= 0).")
      .def_readwrite("lambda_max", &DampingSettings::lambda_max, "Variable mode: the damping at sigma_min = 0 (>= 0).")
      .def_readwrite("sigma_threshold", &DampingSettings::sigma_threshold, "Variable mode: the singular value below which damping starts (> 0).");
  m.def("damping_factor", &damping_factor, py::arg("settings"), py::arg("sigma_min"),
        "The damping factor lambda (>= 0) that settings (DampingSettings) prescribe for the smallest singular "
        "value sigma_min.");
  py::class_<DampedPseudoInverse>(m, "DampedPseudoInverse", "SVD-based damped / weighted pseudo-inverse.")
      .def(py::init<Eigen::Index, Eigen::Index>(), py::arg("rows"), py::arg("cols"))
      .def("set_metric", &DampedPseudoInverse::set_metric, py::arg("weights"),
           "Diagonal metric W = diag(weights) on the variables (cols values > 0); empty restores the identity.")
      .def("compute", &DampedPseudoInverse::compute, py::arg("J"), py::arg("damping") = DampingSettings{},
           py::arg("threshold") = -1.0,
           "Decomposes J (rows x cols); singular values <= threshold count as zero (< 0: rounding-level "
           "max(rows, cols) eps sigma_max). Returns the damping factor lambda the settings prescribe.")
      .def("solve",
           [](const DampedPseudoInverse& d, const Eigen::Ref<const Eigen::VectorXd>& b) {
             Eigen::VectorXd x(d.cols());
             d.solve(b, x);
             return x;
           }, py::arg("b"), "x (cols,) = S (J S)^+_lambda b: the damped least-squares step for b (rows,).")
      .def("damped_inverse",
           [](const DampedPseudoInverse& d) {
             Eigen::MatrixXd out(d.cols(), d.rows());
             d.damped_inverse(out);
             return out;
           }, "The damped pseudo-inverse S (J S)^+_lambda (cols x rows).")
      .def("pseudo_inverse",
           [](const DampedPseudoInverse& d) {
             Eigen::MatrixXd out(d.cols(), d.rows());
             d.pseudo_inverse(out);
             return out;
           }, "The undamped (truncated, weighted) pseudo-inverse S (J S)^+ (cols x rows).")
      .def("null_space_projector",
           [](const DampedPseudoInverse& d) {
             Eigen::MatrixXd out(d.cols(), d.cols());
             d.null_space_projector(out);
             return out;
           }, "N = I - J^# J (cols x cols) with the undamped weighted pseudo-inverse: J N = 0, N N = N.")
      .def_property_readonly("rank", &DampedPseudoInverse::rank, "Number of singular values above the threshold.")
      .def_property_readonly("damping", &DampedPseudoInverse::damping, "Damping factor lambda of the last compute().")
      .def_property_readonly("sigma_min", &DampedPseudoInverse::sigma_min, "Smallest singular value above the threshold (0 when the rank is 0).")
      .def_property_readonly("singular_values", &DampedPseudoInverse::singular_values, "The min(rows, cols) singular values of J S, decreasing.");
  m.def(
      "manipulability",
      [](const Eigen::Ref<const Eigen::MatrixXd>& J) {
        if (J.rows() < 1 || J.cols() < 1) throw ShapeError("J: expected a non-empty matrix");
        Manipulability mom(J.rows(), J.cols());
        return mom(J);
      },
      py::arg("J"), "seed 002 eq 21: sqrt(det(J J^T)).");
}

}  // namespace aeroqp::bindings
