// Least squares on a column subset of a FitState's model matrix, by a Householder QR of the state's triangular
// factor with R-style limited pivoting: a column whose remaining norm is below kAliasTolerance of its own norm is
// aliased (linearly dependent on earlier columns) and set aside, the others are kept in their given order.
// Pure functions on value types; thread-safe.
#pragma once

#include <vector>

#include "core/fit_state.h"

namespace fieldtune {

// Relative tolerance for declaring a column aliased (R's lm uses 1e-7 the same way).
inline constexpr double kAliasTolerance = 1e-7;

struct LeastSquaresFit {
  std::vector<int> columns;          // estimable columns (model-matrix indices), in the requested order
  std::vector<int> aliased_columns;  // requested columns that are not estimable
  std::vector<double> beta;          // one per estimable column
  std::vector<double> cov;           // unscaled covariance (X'X)^-1 of the estimable columns, r x r row-major
  std::vector<double> r_inverse;     // R^-1 (r x r, row-major, upper triangular): leverage h = |R^-T x|^2
  std::vector<double> qty;           // the first r entries of Q'y: beta = R^-1 qty, fitted value = (R^-T x)'qty
  double sse = 0;                    // residual sum of squares
  int rank() const { return static_cast<int>(columns.size()); }
  double Cov(int i, int j) const { return cov[static_cast<size_t>(i) * columns.size() + j]; }
};

// Fits y on the model-matrix columns `columns` (indices < state.num_columns()) of `state`. Cost O(p r^2).
LeastSquaresFit FitColumns(const FitState& state, const std::vector<int>& columns);

// Nested fits: because columns are processed in order, the fit of the first r estimable columns of `fit` has R and
// qty equal to the leading parts of fit's. True when `prefix` is such a fit of `fit`'s state.
bool IsLeadingFit(const LeastSquaresFit& prefix, const LeastSquaresFit& fit);

// Fitted value and leverage of a full model-matrix row under `fit`.
double FittedValue(const LeastSquaresFit& fit, const std::vector<double>& row);
double Leverage(const LeastSquaresFit& fit, const std::vector<double>& row);

}  // namespace fieldtune
