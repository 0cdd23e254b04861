#include "aeroqp/planning/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "aeroqp/errors.hpp"

namespace aeroqp::planning {

namespace {

/// Squared distance from (px, py) to the segment [(ax, ay), (bx, by)].
inline double segment_point_dist2(double ax, double ay, double bx, double by, double px, double py) {
  const double ex = bx - ax, ey = by - ay, dx = px - ax, dy = py - ay;
  const double len2 = ex * ex + ey * ey;
  double u = len2 > 0.0 ? (dx * ex + dy * ey) / len2 : 0.0;
  u = std::min(std::max(u, 0.0), 1.0);
  const double rx = dx - u * ex, ry = dy - u * ey;
  return rx * rx + ry * ry;
}

}  // namespace

PlanarClearance::PlanarClearance(const Eigen::Ref<const RowMatrixXd>& points, double cell) {
  require_shape("points", points.rows(), points.cols(), -1, 3);
  if (points.rows() < 1) throw ShapeError("points: expected at least one obstacle point, got 0 x 3");
  require_finite("points", points.data(), points.size());
  if (!(std::isfinite(cell) && cell > 0.0)) throw BoundsError("cell: expected a positive cell size in m");
  // Of the points sharing (x, y) only the one nearest the plane can be the nearest to a link.
  std::map<std::pair<double, double>, double> nearest_w2;
  for (long i = 0; i < points.rows(); ++i) {
    const auto key = std::make_pair(points(i, 0), points(i, 1));
    const double w2 = points(i, 2) * points(i, 2);
    auto it = nearest_w2.find(key);
    if (it == nearest_w2.end()) nearest_w2.emplace(key, w2);
    else it->second = std::min(it->second, w2);
  }
  std::map<std::pair<long, long>, std::vector<std::pair<std::pair<double, double>, double>>> cells;
  for (const auto& entry : nearest_w2) {
    const auto key = std::make_pair(static_cast<long>(std::floor(entry.first.first / cell)),
                                    static_cast<long>(std::floor(entry.first.second / cell)));
    cells[key].push_back(entry);
  }
  cell_start_.push_back(0);
  for (const auto& [key, members] : cells) {
    double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
    double w2_min = std::numeric_limits<double>::infinity();
    for (const auto& [xy, w2] : members) {
      px_.push_back(xy.first);
      py_.push_back(xy.second);
      pw2_.push_back(w2);
      lo_x = std::min(lo_x, xy.first);
      hi_x = std::max(hi_x, xy.first);
      lo_y = std::min(lo_y, xy.second);
      hi_y = std::max(hi_y, xy.second);
      w2_min = std::min(w2_min, w2);
    }
    const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
    double r2 = 0.0;
    for (const auto& [xy, w2] : members) r2 = std::max(r2, std::pow(xy.first - cx, 2) + std::pow(xy.second - cy, 2));
    cx_.push_back(cx);
    cy_.push_back(cy);
    radius_.push_back(std::sqrt(r2));
    w2_min_.push_back(w2_min);
    cell_start_.push_back(static_cast<long>(px_.size()));
  }
}

void PlanarClearance::query(const Eigen::Ref<const RowMatrixXd>& chains, double cap,
                            Eigen::Ref<Eigen::VectorXd> out) const {
  if (chains.cols() < 4 || chains.cols() % 2 != 0)
    throw ShapeError("chains: expected C x 2n columns with n >= 2 link end points, got " +
                     std::to_string(chains.rows()) + " x " + std::to_string(chains.cols()));
  require_shape("out", out.rows(), 1, chains.rows(), 1);
  if (!(cap > 0.0)) throw BoundsError("cap: expected a positive distance (or inf)");
  require_finite("chains", chains.data(), chains.size());
  const long n_pts = chains.cols() / 2;
  const long n_cells = this->n_cells();
  for (long c = 0; c < chains.rows(); ++c) {
    const double* p = chains.data() + c * chains.cols();
    double lo_x = p[0], hi_x = p[0], lo_y = p[1], hi_y = p[1];
    for (long j = 1; j < n_pts; ++j) {
      lo_x = std::min(lo_x, p[2 * j]);
      hi_x = std::max(hi_x, p[2 * j]);
      lo_y = std::min(lo_y, p[2 * j + 1]);
      hi_y = std::max(hi_y, p[2 * j + 1]);
    }
    double best2 = cap * cap;
    for (long k = 0; k < n_cells; ++k) {
      // a cell farther from the chain's bounding box than the best distance cannot hold the minimum
      const double ex = std::max({lo_x - cx_[k], 0.0, cx_[k] - hi_x});
      const double ey = std::max({lo_y - cy_[k], 0.0, cy_[k] - hi_y});
      const double box_gap = std::max(std::sqrt(ex * ex + ey * ey) - radius_[k], 0.0);
      if (box_gap * box_gap + w2_min_[k] >= best2) continue;
      for (long j = 0; j + 1 < n_pts; ++j) {
        const double ax = p[2 * j], ay = p[2 * j + 1], bx = p[2 * j + 2], by = p[2 * j + 3];
        const double gap =
            std::max(std::sqrt(segment_point_dist2(ax, ay, bx, by, cx_[k], cy_[k])) - radius_[k], 0.0);
        if (gap * gap + w2_min_[k] >= best2) continue;  // no point of this cell can be nearer this link
        for (long i = cell_start_[k]; i < cell_start_[k + 1]; ++i) {
          best2 = std::min(best2, segment_point_dist2(ax, ay, bx, by, px_[i], py_[i]) + pw2_[i]);
        }
      }
    }
    out(c) = std::sqrt(best2);
  }
}

}  // namespace aeroqp::planning
