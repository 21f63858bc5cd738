// The fitted model's predicted mean on an n x n grid over two factors with the others held at coded values: the
// numbers behind a contour or 3D response-surface plot. Value types and a pure function; thread-safe.
#pragma once

#include <vector>

#include "core/fitted_model.h"
#include "core/status.h"

namespace fieldtune {

struct SurfaceGridOptions {
  static constexpr int kMinPoints = 2, kMaxPoints = 101;

  int x = 0;                 // factor index on the x axis (columns)
  int y = 1;                 // factor index on the y axis (rows), not x
  std::vector<double> held;  // coded value per factor (those of x and y ignored); empty: every factor at 0
  int points = 31;           // grid points per axis, kMinPoints..kMaxPoints
  double range = 1.0;        // each axis spans coded [-range, range], 0 < range <= 10

  // OK when usable with `k` factors; otherwise InvalidArgument naming the field.
  Status Validate(int k) const;
};

struct SurfaceGrid {
  std::vector<double> x_coded, y_coded;  // the axes, `points` evenly spaced values each, both ends included
  std::vector<std::vector<double>> mean;  // predicted mean, mean[row over y][column over x]
};

// Predict(model, point).mean at every grid point. InvalidArgument for bad options, FailedPrecondition for an
// empty model.
StatusOr<SurfaceGrid> PredictSurfaceGrid(const FittedModel& model, const SurfaceGridOptions& options);

}  // namespace fieldtune
