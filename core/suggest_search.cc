// Candidate sets and the candidates + pattern-search maximiser of the suggestion rules (core/suggest_search.h).
#include "core/suggest_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/optimize.h"
#include "core/suggest.h"

namespace fieldtune {
namespace suggest_internal {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kBoundaryTolerance = 1e-4;  // coded distance for "on the boundary"
// The best few candidates are refined: more than one because the objectives (EI, a GP mean) are multimodal.
constexpr int kRefineStarts = 3;
// Pattern search from a step of 1/8 of the coded half-range (finer than the 5-level grid's 1/2) down to 1/256 (0.2 %
// of the range): field equipment is set to two or three significant digits.
constexpr double kRefineStep = 0.125;
constexpr double kRefineMinStep = 1.0 / 256.0;
// The largest k whose 2^k vertices join the k > 4 candidates (1024 vertices).
constexpr int kMaxVertexFactors = 10;
// Halton points per requested one for k > 4, where there is no grid.
constexpr int kHighDimensionHaltonFactor = 2;
// Improvements below this are ties (rounding); ties keep the earlier candidate.
constexpr double kTie = 1e-12;

Point PatternSearch(const std::function<double(const Point&)>& objective, Point x, double half) {
  double fx = objective(x);
  for (double step = kRefineStep; step >= kRefineMinStep; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (size_t d = 0; d < x.size(); ++d) {
        for (double sign : {1.0, -1.0}) {
          Point y = x;
          y[d] = std::clamp(y[d] + sign * step * half, -half, half);
          if (y[d] == x[d]) continue;
          const double fy = objective(y);
          if (fy > fx + kTie) {
            x = std::move(y);
            fx = fy;
            improved = true;
          }
        }
      }
    }
  }
  return x;
}

}  // namespace

double Distance(const Point& a, const Point& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

RegionTest::RegionTest(const Region& region, const std::vector<Factor>& factors)
    : region_(region), constraints_(CodedConstraints(region, factors)) {}

bool RegionTest::Inside(const Point& x) const { return RegionViolation(region_, constraints_, x) <= kInsideTolerance; }

bool RegionTest::OnBoundary(const Point& x) const {
  return OnRegionBoundary(region_, constraints_, x, kBoundaryTolerance);
}

double RegionTest::Half() const { return region_.shape == RegionShape::kSphere ? region_.radius : 1.0; }

bool RegionTest::SatisfiesConstraints(const Point& x) const {
  for (const CodedConstraint& c : constraints_) {
    double lhs = 0.0, norm = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
      lhs += c.a[i] * x[i];
      norm += c.a[i] * c.a[i];
    }
    if (lhs - c.b > kInsideTolerance * std::sqrt(norm)) return false;
  }
  return true;
}

std::vector<Point> SearchCandidates(const Region& region, const std::vector<Factor>& factors, int halton) {
  const int k = static_cast<int>(factors.size());
  if (k <= 4) return CandidateSet(region, factors, halton);
  const RegionTest test(region, factors);
  const double half = test.Half();
  std::vector<Point> out;
  out.emplace_back(k, 0.0);
  for (int i = 0; i < k; ++i) {
    for (double s : {-half, half}) {
      Point x(k, 0.0);
      x[i] = s;
      out.push_back(std::move(x));
    }
  }
  if (k <= kMaxVertexFactors) {
    for (long mask = 0; mask < (1L << k); ++mask) {
      Point x(k);
      for (int i = 0; i < k; ++i) x[i] = (mask >> i) & 1 ? half : -half;
      out.push_back(std::move(x));
    }
  }
  for (const Point& u : HaltonPoints(k, kHighDimensionHaltonFactor * halton, 1)) {
    Point x(k);
    for (int i = 0; i < k; ++i) x[i] = half * (2.0 * u[i] - 1.0);
    out.push_back(std::move(x));
  }
  std::erase_if(out, [&](const Point& x) { return !test.Inside(x); });
  return out;
}

std::optional<Point> Maximise(const std::function<double(const Point&)>& objective, const std::vector<Point>& candidates,
                              double half, const std::vector<double>* scores) {
  std::vector<std::pair<double, int>> scored;
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    const double f = scores != nullptr ? (*scores)[i] : objective(candidates[i]);
    if (f > kNegInf) scored.emplace_back(f, i);
  }
  if (scored.empty()) return std::nullopt;
  // Stable, deterministic order: value descending, then candidate index.
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  Point best;
  double best_f = kNegInf;
  for (int s = 0; s < std::min<int>(kRefineStarts, static_cast<int>(scored.size())); ++s) {
    Point x = PatternSearch(objective, candidates[scored[s].second], half);
    const double f = objective(x);
    if (f > best_f + kTie) {
      best_f = f;
      best = std::move(x);
    }
  }
  return best;
}

}  // namespace suggest_internal

std::vector<std::vector<double>> CandidateSet(const Region& region, const std::vector<Factor>& factors, int halton) {
  const int k = static_cast<int>(factors.size());
  const suggest_internal::RegionTest test(region, factors);
  const double half = test.Half();
  const int levels = k <= 4 ? 5 : 3;
  std::vector<std::vector<double>> out;
  long total = 1;
  for (int i = 0; i < k; ++i) total *= levels;
  for (long idx = 0; idx < total; ++idx) {
    std::vector<double> x(k);
    long rest = idx;
    for (int i = 0; i < k; ++i) {
      x[i] = half * (-1.0 + 2.0 * static_cast<double>(rest % levels) / (levels - 1));
      rest /= levels;
    }
    if (test.Inside(x)) out.push_back(std::move(x));
  }
  for (const std::vector<double>& u : HaltonPoints(k, halton, 1)) {
    std::vector<double> x(k);
    for (int i = 0; i < k; ++i) x[i] = half * (2.0 * u[i] - 1.0);
    if (test.Inside(x)) out.push_back(std::move(x));
  }
  return out;
}

}  // namespace fieldtune
