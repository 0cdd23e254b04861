#include "aeroqp/linalg/manipulability.hpp"

#include <string>

#include "aeroqp/errors.hpp"

namespace aeroqp::linalg {

Manipulability::Manipulability(Index rows, Index cols)
    : svd_(rows, cols, 0), copy_(Eigen::MatrixXd::Zero(rows, cols)) {
  if (rows < 1 || cols < 1) {
    throw ShapeError("Manipulability: size " + std::to_string(rows) + " x " + std::to_string(cols));
  }
}

double Manipulability::operator()(const Eigen::Ref<const Eigen::MatrixXd>& J) {
  require_shape("J", J.rows(), J.cols(), copy_.rows(), copy_.cols());
  copy_ = J;
  svd_.compute(copy_, 0);
  return manipulability(svd_.singularValues(), J.rows(), J.cols());
}

}  // namespace aeroqp::linalg
