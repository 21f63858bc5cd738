// Estimates and intervals that respect a response's physical bounds (a success rate in [0, 100] cannot be 114 %):
// computed on the logit scale between two bounds, the log scale beyond one, and transformed back. Pure functions;
// thread-safe.
#pragma once

#include <optional>

namespace fieldtune {

struct PhysicalBounds {
  std::optional<double> min_value, max_value;  // either may be absent; min < max when both are set
};

struct BoundedEstimate {
  double mean = 0.0;  // the estimate moved inside the bounds
  double ci_low = 0.0, ci_high = 0.0, pi_low = 0.0, pi_high = 0.0;
};

// Intervals mean ± t se (CI) and mean ± t se_pred (PI), on the scale the bounds call for: with both bounds,
// g = logit((y - min) / (max - min)); with one, g = log(y - min) or -log(max - y); with none, y itself. The
// interval is g(mean) ± t se g'(mean) (the delta method) mapped back, so it lies strictly inside the bounds and
// equals the symmetric interval when there are none. A mean on or beyond a bound is first moved a margin inside
// (kBoundMargin of the span, or of max(1, |bound|) with one bound) where the transformation is finite.
BoundedEstimate BoundIntervals(double mean, double se, double se_pred, double t, const PhysicalBounds& bounds);

}  // namespace fieldtune
