// Damped least squares, projectors, manipulability and the Householder and Givens QRs of the linalg layer,
// against definitions computed independently here (normal equations, determinants, explicit products).
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <random>

#include "aeroqp/errors.hpp"
#include "aeroqp/linalg/dls.hpp"
#include "aeroqp/linalg/givens_qr.hpp"
#include "aeroqp/linalg/householder_qr.hpp"
#include "aeroqp/linalg/manipulability.hpp"
#include "alloc_counter.hpp"
#include "check.hpp"

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace aeroqp::linalg;

namespace {
std::mt19937 rng(7);
MatrixXd random_matrix(int m, int n) {
  std::normal_distribution<double> g;
  MatrixXd a(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = g(rng);
  return a;
}
MatrixXd random_rank(int m, int n, int r) { return random_matrix(m, r) * random_matrix(r, n); }

void test_pseudo_inverse_limit() {
  for (int trial = 0; trial < 50; ++trial) {
    const int m = 2 + trial % 5, n = m + trial % 4;
    const MatrixXd J = random_matrix(m, n);
    const VectorXd b = random_matrix(m, 1);
    DampedPseudoInverse dls(m, n);
    dls.compute(J);
    MatrixXd pinv(n, m);
    dls.pseudo_inverse(pinv);
    // Penrose conditions.
    CHECK((J * pinv * J - J).norm() < 1e-10);
    CHECK((pinv * J * pinv - pinv).norm() < 1e-10);
    CHECK(((J * pinv).transpose() - J * pinv).norm() < 1e-10);
    CHECK(((pinv * J).transpose() - pinv * J).norm() < 1e-10);
    // Damped step -> pseudo-inverse step as lambda -> 0; equals the normal-equation solution for lambda > 0.
    VectorXd x(n), x0 = pinv * b;
    double prev = 1e300;
    for (double lambda : {1e-1, 1e-2, 1e-3, 1e-4, 1e-6}) {
      DampingSettings d;
      d.mode = DampingMode::Constant;
      d.lambda = lambda;
      CHECK_NEAR(dls.compute(J, d), lambda, 0.0);
      dls.solve(b, x);
      // J has full row rank: x = J^T (J J^T + lambda^2 I)^-1 b, an m x m well-conditioned system.
      const MatrixXd K = J * J.transpose() + lambda * lambda * MatrixXd::Identity(m, m);
      CHECK((x - J.transpose() * K.ldlt().solve(b)).norm() < 1e-9 * (1 + x.norm()));
      const double err = (x - x0).norm();
      CHECK(err <= prev + 1e-12);
      prev = err;
      MatrixXd dinv(n, m);
      dls.damped_inverse(dinv);
      CHECK((dinv * b - x).norm() < 1e-10);
    }
    CHECK(prev < 1e-8 * (1 + x0.norm()));
  }
}

void test_singularity_bounded() {
  // J = U diag(2, 1, eps) V^T (3 x 4): approaches a singularity as eps -> 0, exactly singular at 0.
  const MatrixXd U = random_matrix(3, 3).householderQr().householderQ();
  const MatrixXd V = random_matrix(4, 4).householderQr().householderQ();
  DampingSettings d;
  d.mode = DampingMode::Variable;
  d.lambda_max = 0.1;
  d.sigma_threshold = 0.2;
  DampedPseudoInverse dls(3, 4);
  const VectorXd b = VectorXd::Ones(3);
  VectorXd x(4);
  double max_norm = 0.0;
  for (double eps : {1e-1, 1e-2, 1e-3, 1e-5, 1e-8, 0.0}) {
    const MatrixXd J = U * Eigen::Vector3d(2.0, 1.0, eps).asDiagonal() * V.leftCols(3).transpose();
    const double lambda = dls.compute(J, d);
    dls.solve(b, x);
    max_norm = std::max(max_norm, x.norm());
    if (eps <= 1e-3 && eps > 0.0) CHECK(lambda > 0.09);
    // Bounded: |x| <= |b| * max sigma / (sigma^2 + lambda^2) <= |b| / (2 lambda) when damping is on.
    if (lambda > 0.0) CHECK(x.norm() <= b.norm() / (2.0 * lambda) + 1e-9);
  }
  CHECK(max_norm < 1e3);
  // Well-conditioned Jacobians are not damped.
  DampedPseudoInverse ok(2, 2);
  CHECK_NEAR(ok.compute(MatrixXd::Identity(2, 2), d), 0.0, 0.0);
  CHECK_NEAR(damping_factor(d, 0.0), d.lambda_max, 1e-15);
  CHECK_NEAR(damping_factor(d, 0.1), d.lambda_max * std::sqrt(0.75), 1e-15);
}

void test_projectors() {
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 4 + trial % 5, m = 1 + trial % n, r = 1 + trial % m;
    const MatrixXd J = (trial % 2) ? random_rank(m, n, r) : random_matrix(m, n);
    DampedPseudoInverse dls(m, n);
    dls.compute(J);
    MatrixXd N(n, n);
    dls.null_space_projector(N);
    CHECK((J * N).norm() < 1e-10);
    CHECK((N * N - N).norm() < 1e-10);
    CHECK((N - N.transpose()).norm() < 1e-10);
    CHECK(dls.rank() == ((trial % 2) ? r : m));
    CHECK_NEAR(N.trace(), static_cast<double>(n - dls.rank()), 1e-10);
    // Weighted: oblique but still idempotent and annihilated by J; pinv minimises the W-norm.
    const VectorXd w = (random_matrix(n, 1).array().abs() + 0.5).matrix();
    dls.set_metric(w);
    dls.compute(J);
    dls.null_space_projector(N);
    CHECK((J * N).norm() < 1e-10);
    CHECK((N * N - N).norm() < 1e-10);
    MatrixXd pinv(n, m);
    dls.pseudo_inverse(pinv);
    CHECK((J * pinv * J - J).norm() < 1e-9);
    const VectorXd b = J * random_matrix(n, 1);
    const VectorXd xw = pinv * b;
    // Reference: min x^T W x s.t. J x = b  ->  x = W^-1 J^T (J W^-1 J^T)^+ b.
    const MatrixXd Winv = w.cwiseInverse().asDiagonal();
    const MatrixXd K = J * Winv * J.transpose();
    const VectorXd xref = Winv * J.transpose() * K.completeOrthogonalDecomposition().solve(b);
    CHECK((xw - xref).norm() < 1e-8 * (1 + xref.norm()));
    dls.set_metric(VectorXd());
  }
  // Truncated SVD: a singular value below the threshold is dropped from the projector.
  MatrixXd J(2, 3);
  J << 1, 0, 0, 0, 1e-4, 0;
  DampedPseudoInverse dls(2, 3);
  dls.compute(J, {}, 1e-3);
  CHECK(dls.rank() == 1);
  dls.compute(J);
  CHECK(dls.rank() == 2);
}

void test_manipulability() {
  for (int trial = 0; trial < 30; ++trial) {
    const int m = 1 + trial % 6, n = m + trial % 3;
    const MatrixXd J = random_matrix(m, n);
    Manipulability mom(m, n);
    CHECK_NEAR(mom(J), std::sqrt((J * J.transpose()).determinant()), 1e-9 * (1 + mom(J)));
  }
  Manipulability tall(4, 3);
  CHECK_NEAR(tall(random_matrix(4, 3)), 0.0, 0.0);
}

void test_qr() {
  for (int trial = 0; trial < 60; ++trial) {
    const int m = 1 + trial % 9, n = 1 + (trial * 7) % 9, r = std::min(m, n) > 1 ? 1 + trial % std::min(m, n) : 1;
    const MatrixXd A = (trial % 3 == 0) ? random_rank(m, n, r) : random_matrix(m, n);
    HouseholderQr qr(12, 12);
    for (bool pivot : {true, false}) {
      qr.matrix(m, n) = A;
      qr.factorize(pivot, 1e-10);
      // Rebuild A P = Q R.
      MatrixXd R = MatrixXd::Zero(m, n);
      for (Eigen::Index i = 0; i < qr.reflectors(); ++i)
        for (Eigen::Index j = i; j < n; ++j) R(i, j) = qr.r(i, j);
      MatrixXd QR(m, n);
      for (int j = 0; j < n; ++j) {
        VectorXd c = R.col(j);
        qr.apply_q(c);
        QR.col(j) = c;
      }
      MatrixXd AP(m, n);
      for (int j = 0; j < n; ++j) AP.col(j) = A.col(qr.perm(j));
      if (pivot) {
        CHECK(qr.rank() == Eigen::FullPivLU<MatrixXd>(A).rank());
        // Rows of R beyond the rank are dropped: the residual is at the tolerance level.
        CHECK((QR - AP).norm() < 1e-8);
        MatrixXd B(m, m - qr.reflectors());
        qr.complement_basis(B);
        CHECK((B.transpose() * B - MatrixXd::Identity(B.cols(), B.cols())).norm() < 1e-12);
        CHECK((A.transpose() * B).norm() < 1e-8);
      } else {
        CHECK((QR - AP).norm() < 1e-10);
      }
      VectorXd v = random_matrix(m, 1), v0 = v;
      qr.apply_qt(v);
      qr.apply_q(v);
      CHECK((v - v0).norm() < 1e-12);
    }
  }
}

// The least squares over the columns held, against the normal equations of those columns of A.
void check_givens_solve(const GivensQr& qr, const MatrixXd& A, const VectorXd& g) {
  MatrixXd M(A.rows(), qr.size());
  for (Eigen::Index k = 0; k < qr.size(); ++k) M.col(k) = A.col(qr.id(k));
  const VectorXd expected = (M.transpose() * M).llt().solve(M.transpose() * g);
  VectorXd x(qr.size());
  qr.solve(g.data(), x.data());
  CHECK((x - expected).norm() <= 1e-10 * (1.0 + expected.norm()));
}

void test_givens_qr() {
  for (int trial = 0; trial < 40; ++trial) {
    const int m = 2 + trial % 7, n = m + 2;
    const MatrixXd A = random_matrix(m, n);
    const VectorXd g = random_matrix(m, 1);
    GivensQr qr;
    qr.reserve(9, 11);
    qr.reset(m);
    const int k = std::max(1, m - 1);
    for (int j = 0; j < k; ++j) CHECK(qr.append(A.col(j).data(), j, 1e-12));
    CHECK(qr.size() == k);
    check_givens_solve(qr, A, g);
    // A column in the span of the ones held is refused; the factorization still solves.
    const VectorXd dependent = A.col(0) - 0.5 * A.col(k - 1);
    CHECK(!qr.append(dependent.data(), 99, 1e-9));
    CHECK(qr.size() == k);
    check_givens_solve(qr, A, g);
    // Exchanges as the active set makes them: drop one column, append another, in any position.
    for (int step = 0; step < 6; ++step) {
      const Eigen::Index pos = (trial + step) % qr.size();
      const Eigen::Index dropped = qr.id(pos);
      qr.remove(pos);
      CHECK(qr.size() == k - 1);
      for (Eigen::Index j = pos; j + 1 < k; ++j) CHECK(qr.id(j) != dropped);
      if (qr.size() > 0) check_givens_solve(qr, A, g);
      Eigen::Index next = (dropped + 1 + step) % n;
      for (bool held = true; held; next = (next + 1) % n) {
        held = false;
        for (Eigen::Index j = 0; j < qr.size(); ++j) held = held || qr.id(j) == next;
        if (!held) break;
      }
      CHECK(qr.append(A.col(next).data(), next, 1e-12));
      check_givens_solve(qr, A, g);
    }
    // Square: the exact solution; then no room for another column.
    if (qr.size() + 1 == m) {
      Eigen::Index extra = 0;
      for (bool held = true; held; ++extra) {
        held = false;
        for (Eigen::Index j = 0; j < qr.size(); ++j) held = held || qr.id(j) == extra;
        if (!held) break;
      }
      CHECK(qr.append(A.col(extra).data(), extra, 1e-12));
      check_givens_solve(qr, A, g);
      CHECK(!qr.append(A.col((extra + 1) % n).data(), -1, 0.0));
    }
  }
  // Far from unit scale the rotations neither overflow nor underflow: the solution is the unit-scale one
  // (Eigen's own QRs lose it there, their norms underflowing or overflowing).
  const MatrixXd A0 = random_matrix(5, 3);
  const VectorXd g0 = random_matrix(5, 1);
  const VectorXd expected = (A0.transpose() * A0).llt().solve(A0.transpose() * g0);
  for (double scale : {1e-200, 1e200}) {
    const MatrixXd A = scale * A0;
    const VectorXd g = scale * g0;
    GivensQr qr;
    qr.reserve(5, 3);
    qr.reset(5);
    for (int j = 0; j < 3; ++j) CHECK(qr.append(A.col(j).data(), j, 0.0));
    VectorXd x(3);
    qr.solve(g.data(), x.data());
    CHECK(x.allFinite() && (x - expected).norm() <= 1e-10 * expected.norm());
  }
  GivensQr qr;
  qr.reserve(3, 3);
  bool thrown = false;
  try {
    qr.reset(4);
  } catch (const aeroqp::ShapeError&) {
    thrown = true;
  }
  CHECK(thrown);
}

void test_allocation_free() {
#if AEROQP_ALLOC_COUNTING
  const MatrixXd J = random_matrix(6, 8);
  const VectorXd b = random_matrix(6, 1);
  DampedPseudoInverse dls(6, 8);
  dls.set_metric(VectorXd::Constant(8, 2.0));
  Manipulability mom(6, 8);
  HouseholderQr qr(8, 8);
  GivensQr gqr;
  gqr.reserve(6, 8);
  MatrixXd N(8, 8), P(8, 6), B(8, 8);
  VectorXd x(8), v(8);
  DampingSettings d;
  d.mode = DampingMode::Variable;
  const long before = aeroqp_test::allocations();
  double sink = 0.0;
  for (int i = 0; i < 2000; ++i) {
    dls.compute(J, d);
    dls.solve(b, x);
    dls.pseudo_inverse(P);
    dls.null_space_projector(N);
    sink += mom(J) + x[0];
    const int m = 1 + i % 8;
    qr.matrix(8, m) = J.transpose().leftCols(std::min(m, 6)).replicate(1, 2).leftCols(m);
    qr.factorize(i % 2 == 0, 1e-12);
    qr.apply_qt(v);
    qr.complement_basis(B.leftCols(8 - qr.reflectors()));
    if (i % 6 == 0) gqr.reset(6);
    if (gqr.size() == 5) gqr.remove(i % 5);
    gqr.append(J.col(i % 8).data(), i % 8, 1e-12);
    gqr.solve(b.data(), x.data());
    sink += x[0];
  }
  CHECK(aeroqp_test::allocations() == before);
  CHECK(std::isfinite(sink));
#endif
}

void test_errors() {
  DampedPseudoInverse dls(2, 3);
  bool thrown = false;
  try {
    dls.compute(MatrixXd::Zero(3, 3));
  } catch (const aeroqp::ShapeError&) {
    thrown = true;
  }
  CHECK(thrown);
  thrown = false;
  try {
    dls.set_metric(VectorXd::Constant(3, -1.0));
  } catch (const aeroqp::BoundsError&) {
    thrown = true;
  }
  CHECK(thrown);
}
}  // namespace

int main() {
  test_pseudo_inverse_limit();
  test_singularity_bounded();
  test_projectors();
  test_manipulability();
  test_qr();
  test_givens_qr();
  test_allocation_free();
  test_errors();
  return aeroqp_test::report("test_linalg");
}
