// WorkingSetQr (the active set's column-updated and pivoted QR) against Eigen's dense factorizations.
#include <Eigen/Dense>
#include <random>

#include "aeroqp/hqp/working_set_qr.hpp"
#include "check.hpp"

using aeroqp::hqp::WorkingSetQr;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

MatrixXd random_matrix(Index rows, Index cols, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  MatrixXd A(rows, cols);
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i) A(i, j) = normal(gen);
  return A;
}

// Q^T A is upper triangular with R on top: checks the reflectors and R together.
void check_factorization(const WorkingSetQr& qr, const MatrixXd& A, double tol) {
  MatrixXd QtA = A;
  qr.apply_qt_columns(QtA, 0, qr.size());
  for (Index j = 0; j < qr.size(); ++j) {
    for (Index i = 0; i < A.rows(); ++i) {
      const double expected = i <= j ? qr.r(i, j) : 0.0;
      CHECK(std::abs(QtA(i, j) - expected) <= tol);
    }
  }
}

void column_updates() {
  const MatrixXd A = random_matrix(8, 5, 1);
  WorkingSetQr qr;
  qr.reserve(8);
  qr.reset(8);
  for (Index j = 0; j < 5; ++j) CHECK(qr.append(A.col(j), 1e-12));
  CHECK(qr.size() == 5);
  check_factorization(qr, A, 1e-12);
  // |R_jj| are those of any Householder QR of A.
  const Eigen::HouseholderQR<MatrixXd> ref(A);
  for (Index j = 0; j < 5; ++j) CHECK(std::abs(std::abs(qr.r(j, j)) - std::abs(ref.matrixQR()(j, j))) <= 1e-12);
  // A column in the span of the ones held is refused and leaves the factorization unchanged.
  const VectorXd dependent = A.col(0) - 2.0 * A.col(3);
  CHECK(!qr.append(dependent, 1e-9));
  CHECK(qr.size() == 5);
  check_factorization(qr, A, 1e-12);
  // Dropping member 2: keep the first two reflectors, re-append the rest.
  MatrixXd B(8, 4);
  B << A.col(0), A.col(1), A.col(3), A.col(4);
  qr.truncate(2);
  CHECK(qr.append(B.col(2), 1e-12) && qr.append(B.col(3), 1e-12));
  check_factorization(qr, B, 1e-12);
  // Triangular solves with R and R^T, and Q Q^T = I.
  const VectorXd rhs = random_matrix(4, 1, 2).col(0);
  MatrixXd R = MatrixXd::Zero(4, 4);
  for (Index i = 0; i < 4; ++i)
    for (Index j = i; j < 4; ++j) R(i, j) = qr.r(i, j);
  VectorXd z = rhs;
  qr.solve_r(z);
  CHECK((R * z - rhs).norm() <= 1e-12);
  z = rhs;
  qr.solve_rt(z);
  CHECK((R.transpose() * z - rhs).norm() <= 1e-12);
  VectorXd v = random_matrix(8, 1, 3).col(0), w = v;
  qr.apply_qt(w);
  qr.apply_q(w);
  CHECK((w - v).norm() <= 1e-12);
  // A full set of rows() columns refuses more.
  qr.reset(3);
  const MatrixXd C = random_matrix(3, 4, 4);
  for (Index j = 0; j < 3; ++j) CHECK(qr.append(C.col(j), 1e-12));
  CHECK(!qr.append(C.col(3), 1e-12));
}

void pivoted(double scale) {
  // 7 x 6 of rank 3: the factorization stops at the numerical rank; the complement basis is orthonormal
  // and orthogonal to the columns.
  const MatrixXd A = scale * random_matrix(7, 3, 5) * random_matrix(3, 6, 6);
  WorkingSetQr qr;
  qr.reserve(7, 6);
  qr.matrix(7, 6) = A;
  const Index rank = qr.factorize_pivoted(1e-10 * scale);
  CHECK(rank == 3 && qr.size() == 3);
  MatrixXd N(7, 4);
  qr.complement_basis(N);
  CHECK((N.transpose() * N - MatrixXd::Identity(4, 4)).norm() <= 1e-12);
  // (norms of the unscaled products: the test's own squares would under/overflow)
  const MatrixXd A1 = A / scale;
  CHECK((N.transpose() * A1).norm() <= 1e-10 * A1.norm());
  // The pivot order takes the largest remaining column first.
  Index largest = 0;
  A1.colwise().norm().maxCoeff(&largest);
  CHECK(qr.perm(0) == largest);
  // Q^T (A P) has R on top and zeros below the rank (to the truncation tolerance).
  MatrixXd AP(7, 6);
  for (Index j = 0; j < 6; ++j) AP.col(j) = A.col(qr.perm(j));
  qr.apply_qt_columns(AP, 0, qr.size());
  AP /= scale;
  CHECK(AP.bottomRows(4).norm() <= 1e-9 * A1.norm());
  for (Index j = 0; j < 3; ++j) CHECK(std::abs(AP(j, j) - qr.r(j, j) / scale) <= 1e-12 * A1.norm());
}

void compact_wy() {
  // I - V T V^T is the product of the reflectors, for column-updated (one nonzero reflectors included) and
  // pivoted factorizations.
  MatrixXd A = random_matrix(40, 6, 7);
  A.col(2) = MatrixXd::Identity(40, 40).col(11);
  WorkingSetQr qr;
  qr.reserve(40, 6);
  qr.reset(40);
  for (Index j = 0; j < 6; ++j) CHECK(qr.append(A.col(j), 1e-12));
  for (int pass = 0; pass < 2; ++pass) {
    const Index k = qr.size();
    MatrixXd V(40, k), T(k, k), Q = MatrixXd::Identity(40, 40);
    qr.compact_wy(V, T);
    qr.apply_q_columns(Q, 0, k);
    CHECK((MatrixXd::Identity(40, 40) - V * T * V.transpose() - Q).norm() <= 1e-13);
    qr.matrix(40, 6) = A;
    qr.factorize_pivoted(1e-12);
  }
}

}  // namespace

int main() {
  column_updates();
  compact_wy();
  // Scaled reflectors: ranks and bases do not depend on the scale, even where squares under/overflow.
  for (double scale : {1.0, 1e-200, 1e200}) pivoted(scale);
  return aeroqp_test::report("test_working_set_qr");
}
