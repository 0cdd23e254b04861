// Python bindings of the planning layer (aeroqp/planning/*.hpp): the planar link clearance of seed 001.
#include "aeroqp/planning/clearance.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

void bind_planning(py::module_& m) {
  using aeroqp::planning::PlanarClearance;
  using aeroqp::planning::RowMatrixXd;
  py::class_<PlanarClearance>(m, "PlanarClearance",
                              "Obstacle points (x, y, w) against planar link segments (seed 001 eq 16).")
      .def(py::init<const Eigen::Ref<const RowMatrixXd>&, double>(), py::arg("points"), py::arg("cell"),
           "Obstacle points (N x 3 rows x, y, w in the arm base frame, links in the plane w = 0; m, finite) "
           "grouped into square cells of side cell (m, > 0).")
      .def(
          "query",
          [](const PlanarClearance& self, const Eigen::Ref<const RowMatrixXd>& chains, double cap,
             Eigen::Ref<Eigen::VectorXd> out) { self.query(chains, cap, out); },
          py::arg("chains").noconvert(), py::arg("cap"), py::arg("out").noconvert(),
          "out[c] = min(cap, smallest obstacle-to-link distance of chain row c); chains C x 2n row-major.")
      .def_property_readonly("n_points", &PlanarClearance::n_points, "Number of obstacle points kept, one per distinct (x, y) (int).")
      .def_property_readonly("n_cells", &PlanarClearance::n_cells, "Number of cells the points are grouped into (int).");
}

}  // namespace aeroqp::bindings
