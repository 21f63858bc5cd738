// Private to core/suggest*.cc and core/recommend.cc: the region's membership test, the candidate sets and the small
// derivative-free maximiser (candidates, then a coordinate pattern search) the suggestion rules share.
// Pure functions and value types; thread-safe.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "core/factor.h"
#include "core/region.h"

namespace fieldtune::suggest_internal {

using Point = std::vector<double>;

double Distance(const Point& a, const Point& b);

// Region violation still counted as inside (coded).
inline constexpr double kInsideTolerance = 1e-9;

// The region's membership test, with the constraints converted once.
class RegionTest {
 public:
  RegionTest(const Region& region, const std::vector<Factor>& factors);
  bool Inside(const Point& x) const;
  bool OnBoundary(const Point& x) const;
  double Half() const;  // half-width of the region's box (1 for the cube, the radius for the sphere)
  // The linear constraints alone (engineering limits too: a relocation beyond the cube or sphere still obeys them).
  bool SatisfiesConstraints(const Point& x) const;

 private:
  Region region_;
  std::vector<CodedConstraint> constraints_;
};

// Where the acquisition and the recommendation look: for k <= 4 the 5^k grid of the region's box (it holds the
// cube's corners, edge midpoints and octant centres, the places a Box–Behnken never runs); for k > 4 the 2^k
// vertices (k <= 10), the 2k axial points and the centre instead of a 3^k grid, whose size would dominate the cost;
// plus `halton` Halton points (2 x as many for k > 4). Only points inside the region. Deterministic.
std::vector<Point> SearchCandidates(const Region& region, const std::vector<Factor>& factors, int halton);

// Maximises `objective` (-inf where a point is not allowed) over `candidates`, then refines the best few by a
// coordinate pattern search inside the box [-half, half]^k. `scores`, when given, are the objective's values at the
// candidates computed in one batch (the objective is then called only by the refinement). Empty when nothing is
// allowed.
std::optional<Point> Maximise(const std::function<double(const Point&)>& objective, const std::vector<Point>& candidates,
                              double half, const std::vector<double>* scores = nullptr);

}  // namespace fieldtune::suggest_internal
