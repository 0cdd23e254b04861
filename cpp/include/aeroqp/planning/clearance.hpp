#pragma once
// Obstacle points against the links of a planar arm modelled as line segments (seed 001 Sec. 5.2, eq 16):
// the smallest point-to-segment distance d_min of each configuration, for whole candidate populations.
#include <Eigen/Core>
#include <vector>

namespace aeroqp::planning {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Obstacle points (x, y, w) in the arm base frame, where the arm's links lie in the plane w = 0, so that
/// the distance from a point to a link is sqrt(d_plane^2 + w^2): of points sharing (x, y) only the one
/// nearest the plane is kept. The points are grouped into square cells of the plane; a cell whose bounding
/// circle is farther from the chain's bounding box, then from a link, than the best distance found so far is
/// skipped, so a query touches only the cells near the arm.
class PlanarClearance {
 public:
  /// points: N x 3 (N >= 1, finite); cell: the cell size in the plane (m, > 0).
  PlanarClearance(const Eigen::Ref<const RowMatrixXd>& points, double cell);

  /// chains: C x 2n, row c holds the in-plane link end points (x_0, y_0, ..., x_{n-1}, y_{n-1}) of one
  /// configuration (link j joins points j and j + 1, n >= 2). out(c) = min(cap, smallest distance from any
  /// obstacle point to any link). cap > 0 (m, may be +inf). No allocation.
  void query(const Eigen::Ref<const RowMatrixXd>& chains, double cap, Eigen::Ref<Eigen::VectorXd> out) const;

  /// Points kept (one per distinct (x, y)) and cells.
  long n_points() const { return static_cast<long>(px_.size()); }
  long n_cells() const { return static_cast<long>(cell_start_.size()) - 1; }

 private:
  std::vector<double> px_, py_, pw2_;          // points sorted by cell; w2 = w^2
  std::vector<long> cell_start_;               // points of cell k: [cell_start_[k], cell_start_[k + 1])
  std::vector<double> cx_, cy_, radius_, w2_min_;  // bounding circle and smallest w^2 of each cell
};

}  // namespace aeroqp::planning
