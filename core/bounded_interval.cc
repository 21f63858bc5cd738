// Intervals inside physical bounds by the delta method on a logit or log scale (core/bounded_interval.h).
#include "core/bounded_interval.h"

#include <algorithm>
#include <cmath>

namespace fieldtune {
namespace {

// How far inside a bound a mean on it is moved: 1/1000 of the span is below anything a success rate measured out
// of at most a few hundred attempts can resolve, and keeps the logit finite (|logit| <= 6.9).
constexpr double kBoundMargin = 1e-3;

double Logistic(double g) { return 1.0 / (1.0 + std::exp(-g)); }

}  // namespace

BoundedEstimate BoundIntervals(double mean, double se, double se_pred, double t, const PhysicalBounds& bounds) {
  BoundedEstimate out;
  if (!bounds.min_value && !bounds.max_value) {
    out.mean = mean;
    out.ci_low = mean - t * se;
    out.ci_high = mean + t * se;
    out.pi_low = mean - t * se_pred;
    out.pi_high = mean + t * se_pred;
    return out;
  }
  if (bounds.min_value && bounds.max_value) {
    const double lo = *bounds.min_value, span = *bounds.max_value - *bounds.min_value;
    const double u = std::clamp((mean - lo) / span, kBoundMargin, 1.0 - kBoundMargin);
    const double g = std::log(u / (1.0 - u));
    const double slope = 1.0 / (span * u * (1.0 - u));  // dg/dy
    auto back = [&](double v) { return lo + span * Logistic(v); };
    out.mean = lo + span * u;
    out.ci_low = back(g - t * se * slope);
    out.ci_high = back(g + t * se * slope);
    out.pi_low = back(g - t * se_pred * slope);
    out.pi_high = back(g + t * se_pred * slope);
    return out;
  }
  // One bound: the distance to it on the log scale; sign +1 above a minimum, -1 below a maximum.
  const double bound = bounds.min_value ? *bounds.min_value : *bounds.max_value;
  const double sign = bounds.min_value ? 1.0 : -1.0;
  const double margin = kBoundMargin * std::max(1.0, std::abs(bound));
  const double dist = std::max(sign * (mean - bound), margin);
  const double g = std::log(dist);
  const double slope = 1.0 / dist;
  auto back = [&](double v) { return bound + sign * std::exp(v); };
  out.mean = bound + sign * dist;
  const double c1 = back(g - t * se * slope), c2 = back(g + t * se * slope);
  const double p1 = back(g - t * se_pred * slope), p2 = back(g + t * se_pred * slope);
  out.ci_low = std::min(c1, c2);
  out.ci_high = std::max(c1, c2);
  out.pi_low = std::min(p1, p2);
  out.pi_high = std::max(p1, p2);
  return out;
}

}  // namespace fieldtune
