// Where a setting lies relative to the study's region and its runs: the honesty flags every reported optimum or
// recommendation carries (on a boundary, outside the design hull, at an unvisited cube corner, extrapolated). One
// classification for core/optimize, core/recommend and the server. Value types; thread-safe for concurrent const use.
#pragma once

#include <vector>

#include "core/factor.h"
#include "core/region.h"

namespace fieldtune {

struct PointFlags {
  bool on_boundary = false;          // a cube face, the sphere or a linear constraint is active
  bool outside_design_hull = false;  // trend leverage above the largest over the runs: less certain than any run
  bool unvisited_corner = false;     // outside the hull at a cube vertex the design never ran (e.g. a BBD corner)
  // Outside the study's region (a relocation into the engineering limits), or farther from every run than the runs'
  // own spacing (DesignSpacing): a value there rests on the model's trend, not on a nearby run.
  bool extrapolated = false;
};

struct PointClassOptions {
  double boundary_tolerance = 1e-6;    // coded distance within which a region condition counts as active
  double same_point_distance = 1e-3;   // coded distance within which a setting counts as a run's
  // Leverage above max_design_leverage * (1 + leverage_slack) counts as outside the design hull (rounding only).
  double leverage_slack = 1e-6;
};

// The median over distinct settings of the coded distance to the nearest other distinct setting (1 when there are
// fewer than two): the scale on which the runs resolve the response.
double DesignSpacing(const std::vector<std::vector<double>>& points);

class PointClassifier {
 public:
  // `design_points`: the settings that were run (coded); `max_design_leverage`: the largest trend leverage over them.
  PointClassifier(const Region& region, const std::vector<Factor>& factors,
                  std::vector<std::vector<double>> design_points, double max_design_leverage,
                  const PointClassOptions& options = {});
  // Flags of coded setting `x` whose trend leverage is `leverage`.
  PointFlags Classify(const std::vector<double>& x, double leverage) const;
  double spacing() const { return spacing_; }

 private:
  Region region_;
  std::vector<CodedConstraint> constraints_;
  std::vector<std::vector<double>> design_points_;
  double max_design_leverage_;
  PointClassOptions options_;
  double spacing_;
};

}  // namespace fieldtune
