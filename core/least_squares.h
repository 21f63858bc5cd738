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

// The rank and residual sum of squares of the fit of a leading part of FitColumns' columns. The pass takes the
// columns in order and decides each one's aliasing from the earlier ones alone, so these are, bit for bit, what
// FitColumns of that leading part alone gives (nested models from one decomposition: the sequential SS are the
// differences of their sse).
struct LeadingFit {
  int size = 0;  // requested columns: columns[0 .. size)
  int rank = 0;  // of which estimable
  double sse = 0;
};

// What FitColumns fills: everything, or all but beta and cov (kFactorOnly: enough for fitted values and leverages
// through r_inverse and qty, as the fit summary's nested pass uses them; it saves the r^3 product of the covariance).
enum class FitOutputs { kAll, kFactorOnly };

// Fits y on the model-matrix columns `columns` (indices < state.num_columns()) of `state`. Cost O(p r^2).
// `leading_sizes` (non-decreasing, each <= columns.size()) asks for the fits of the leading parts of that many
// columns from the same pass, written to *leading in the same order.
LeastSquaresFit FitColumns(const FitState& state, const std::vector<int>& columns,
                           const std::vector<int>& leading_sizes = {}, std::vector<LeadingFit>* leading = nullptr,
                           FitOutputs outputs = FitOutputs::kAll);

// Nested fits: because columns are processed in order, the fit of the first r estimable columns of `fit` has R and
// qty equal to the leading parts of fit's. True when `prefix` is such a fit of `fit`'s state.
bool IsLeadingFit(const LeastSquaresFit& prefix, const LeastSquaresFit& fit);

// Fitted value and leverage of a full model-matrix row under `fit`.
double FittedValue(const LeastSquaresFit& fit, const std::vector<double>& row);
double Leverage(const LeastSquaresFit& fit, const std::vector<double>& row);

}  // namespace fieldtune
