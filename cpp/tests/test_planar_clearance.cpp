// PlanarClearance (seed 001 eq 16) against a brute-force loop over every point and link, and its errors.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "aeroqp/errors.hpp"
#include "aeroqp/planning/clearance.hpp"
#include "check.hpp"

using aeroqp::planning::PlanarClearance;
using aeroqp::planning::RowMatrixXd;

namespace {

double brute_force(const RowMatrixXd& pts, const double* chain, long n_points, double cap) {
  double best = cap;
  for (long j = 0; j + 1 < n_points; ++j) {
    const double ax = chain[2 * j], ay = chain[2 * j + 1], bx = chain[2 * j + 2], by = chain[2 * j + 3];
    for (long i = 0; i < pts.rows(); ++i) {
      const double ex = bx - ax, ey = by - ay, dx = pts(i, 0) - ax, dy = pts(i, 1) - ay;
      const double len2 = ex * ex + ey * ey;
      const double u = len2 > 0 ? std::clamp((dx * ex + dy * ey) / len2, 0.0, 1.0) : 0.0;
      const double rx = dx - u * ex, ry = dy - u * ey;
      best = std::min(best, std::sqrt(rx * rx + ry * ry + pts(i, 2) * pts(i, 2)));
    }
  }
  return best;
}

template <class Error, class Fn>
bool throws(Fn&& fn) {
  try {
    fn();
  } catch (const Error&) {
    return true;
  }
  return false;
}

}  // namespace

int main() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  RowMatrixXd pts(150, 3);
  for (long i = 0; i < pts.rows(); ++i) pts.row(i) << u(rng), u(rng), 0.2 * u(rng);
  const long n = 5;
  RowMatrixXd chains(400, 2 * n);
  for (long c = 0; c < chains.rows(); ++c)
    for (long k = 0; k < 2 * n; ++k) chains(c, k) = u(rng);
  chains.row(0).setZero();  // degenerate links of zero length
  for (double cell : {0.01, 0.05, 1.0}) {
    PlanarClearance clearance(pts, cell);
    CHECK(clearance.n_points() == pts.rows());  // random points: all (x, y) distinct
    for (double cap : {0.02, 0.1, std::numeric_limits<double>::infinity()}) {
      Eigen::VectorXd out(chains.rows());
      clearance.query(chains, cap, out);
      for (long c = 0; c < chains.rows(); ++c)
        CHECK_NEAR(out(c), brute_force(pts, chains.data() + c * chains.cols(), n, cap), 1e-14);
    }
  }
  // points sharing (x, y): only the one nearest the plane is kept, the distances do not change
  RowMatrixXd stacked(2 * pts.rows(), 3);
  stacked << pts, pts;
  stacked.block(pts.rows(), 2, pts.rows(), 1).array() += 0.05;
  PlanarClearance deduplicated(stacked, 0.05);
  CHECK(deduplicated.n_points() == pts.rows());
  Eigen::VectorXd out_dedup(chains.rows());
  deduplicated.query(chains, 1.0, out_dedup);
  for (long c = 0; c < chains.rows(); ++c)
    CHECK_NEAR(out_dedup(c), brute_force(stacked, chains.data() + c * chains.cols(), n, 1.0), 1e-14);

  PlanarClearance clearance(pts, 0.05);
  Eigen::VectorXd out(chains.rows()), short_out(3);
  CHECK(throws<aeroqp::BoundsError>([&] { clearance.query(chains, 0.0, out); }));
  CHECK(throws<aeroqp::ShapeError>([&] { clearance.query(chains, 1.0, short_out); }));
  CHECK(throws<aeroqp::ShapeError>([] { PlanarClearance bad(RowMatrixXd(0, 3), 0.05); }));
  CHECK(throws<aeroqp::BoundsError>([&] { PlanarClearance bad(pts, 0.0); }));
  return aeroqp_test::report("test_planar_clearance");
}
