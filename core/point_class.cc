// The honesty flags of a setting (core/point_class.h).
#include "core/point_class.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fieldtune {
namespace {

// Distinct settings are those farther apart than this (coded); replicates do not make the spacing 0.
constexpr double kDistinct = 1e-9;
// A setting violating the region by more than this (coded) lies outside it (the optimisers' feasibility tolerance).
constexpr double kOutsideTolerance = 1e-7;

double Distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

}  // namespace

double DesignSpacing(const std::vector<std::vector<double>>& points) {
  std::vector<std::vector<double>> distinct;
  for (const auto& p : points) {
    if (std::none_of(distinct.begin(), distinct.end(), [&](const auto& q) { return Distance(p, q) <= kDistinct; })) {
      distinct.push_back(p);
    }
  }
  std::vector<double> nearest;
  for (size_t i = 0; i < distinct.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < distinct.size(); ++j) {
      if (i != j) best = std::min(best, Distance(distinct[i], distinct[j]));
    }
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (nearest.empty()) return 1.0;
  std::sort(nearest.begin(), nearest.end());
  const size_t h = nearest.size() / 2;
  return nearest.size() % 2 == 1 ? nearest[h] : 0.5 * (nearest[h - 1] + nearest[h]);
}

PointClassifier::PointClassifier(const Region& region, const std::vector<Factor>& factors,
                                 std::vector<std::vector<double>> design_points, double max_design_leverage,
                                 const PointClassOptions& options)
    : region_(region),
      constraints_(CodedConstraints(region, factors)),
      design_points_(std::move(design_points)),
      max_design_leverage_(max_design_leverage),
      options_(options),
      spacing_(DesignSpacing(design_points_)) {}

PointFlags PointClassifier::Classify(const std::vector<double>& x, double leverage) const {
  PointFlags f;
  f.on_boundary = OnRegionBoundary(region_, constraints_, x, options_.boundary_tolerance);
  f.outside_design_hull = leverage > max_design_leverage_ * (1.0 + options_.leverage_slack);
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& p : design_points_) nearest = std::min(nearest, Distance(p, x));
  if (f.outside_design_hull && region_.shape == RegionShape::kCube) {
    const bool vertex = !x.empty() && std::all_of(x.begin(), x.end(), [&](double c) {
      return std::abs(std::abs(c) - 1.0) <= options_.boundary_tolerance;
    });
    f.unvisited_corner = vertex && !(nearest < options_.same_point_distance);
  }
  f.extrapolated = RegionViolation(region_, constraints_, x) > kOutsideTolerance ||
                   (!design_points_.empty() && nearest > spacing_ * (1.0 + options_.leverage_slack));
  return f;
}

}  // namespace fieldtune
