// The predicted-mean grid of a response surface, point by point through Predict (core/prediction.cc).
#include "core/surface_grid.h"

#include <cmath>
#include <string>

namespace fieldtune {
namespace {

constexpr double kMaxRange = 10.0;

std::vector<double> EvenlySpaced(double range, int points) {
  std::vector<double> out(points);
  for (int s = 0; s < points; ++s) out[s] = -range + 2.0 * range * s / (points - 1);
  out[points - 1] = range;  // exact end, whatever the rounding
  return out;
}

}  // namespace

Status SurfaceGridOptions::Validate(int k) const {
  if (k < 2) return InvalidArgumentError("surface: a surface needs at least 2 factors, the model has " + std::to_string(k));
  if (x < 0 || x >= k) return InvalidArgumentError("surface: x must be a factor index from 0 to " + std::to_string(k - 1));
  if (y < 0 || y >= k) return InvalidArgumentError("surface: y must be a factor index from 0 to " + std::to_string(k - 1));
  if (x == y) return InvalidArgumentError("surface: x and y must be different factors");
  if (points < kMinPoints || points > kMaxPoints) {
    return InvalidArgumentError("surface: points must be from " + std::to_string(kMinPoints) + " to " +
                                std::to_string(kMaxPoints));
  }
  if (!(range > 0.0 && range <= kMaxRange)) return InvalidArgumentError("surface: range must be in (0, 10]");
  if (!held.empty() && static_cast<int>(held.size()) != k) {
    return InvalidArgumentError("surface: held must be empty or have one coded value per factor");
  }
  for (double h : held) {
    if (!std::isfinite(h)) return InvalidArgumentError("surface: held values must be finite");
  }
  return Status::Ok();
}

StatusOr<SurfaceGrid> PredictSurfaceGrid(const FittedModel& model, const SurfaceGridOptions& options) {
  if (model.empty()) return FailedPreconditionError("surface: the model is empty");
  const int k = static_cast<int>(model.factors.size());
  if (Status s = options.Validate(k); !s.ok()) return s;
  SurfaceGrid grid;
  grid.x_coded = EvenlySpaced(options.range, options.points);
  grid.y_coded = EvenlySpaced(options.range, options.points);
  std::vector<double> point = options.held.empty() ? std::vector<double>(k, 0.0) : options.held;
  grid.mean.assign(options.points, std::vector<double>(options.points));
  for (int r = 0; r < options.points; ++r) {
    point[options.y] = grid.y_coded[r];
    for (int c = 0; c < options.points; ++c) {
      point[options.x] = grid.x_coded[c];
      grid.mean[r][c] = Predict(model, point).mean;
    }
  }
  return grid;
}

}  // namespace fieldtune
