// Maximum likelihood for grouped binomial data with the logit link (Newton = IRLS for the canonical link) on a
// column subset of a row-major model matrix, with R-style aliasing, step halving and R's clamping of the linear
// predictor at +-30. The building block of core/binomial_glm. Pure functions on value types; thread-safe.
#pragma once

#include <vector>

namespace fieldtune {

// Successes out of attempts per run and the model matrix (n x p, row-major, coded units).
struct BinomialDesign {
  int n = 0;
  int p = 0;
  std::vector<double> x;          // n * p
  std::vector<double> successes;  // n, 0 <= successes <= attempts
  std::vector<double> attempts;   // n, > 0
};

struct IrlsOptions {
  int max_iterations = 25;   // Newton steps (R's glm.control maxit)
  // Converged when the Newton step's predicted deviance decrease g'H^-1 g is below tolerance * (|D| + 0.1), R's
  // criterion on the deviance change applied before the step (the step is still taken).
  double tolerance = 1e-10;
  bool covariance = true;    // compute (X'WX)^-1 at the final estimate (one more pass over the data)
};

struct IrlsFit {
  std::vector<int> columns;        // estimable columns, in the requested order
  std::vector<int> aliased;        // requested columns linearly dependent on earlier ones (not estimated)
  std::vector<double> beta;        // one per estimable column
  std::vector<double> cov_unscaled;  // (X'WX)^-1 over `columns` at the final weights, r x r row-major (if asked)
  std::vector<double> information;   // X'WX itself, the same layout (if asked)
  std::vector<double> eta;         // linear predictor per run
  std::vector<double> mu;          // fitted probability per run (from eta clamped to +-30)
  std::vector<double> last_step;   // the last Newton step per estimable column: O(1) in a diverging direction
  double deviance = 0;
  int iterations = 0;
  bool converged = false;
};

// Fits the columns `columns` of `design`. `start_beta` (one per entry of `columns`, or empty) starts the search;
// empty starts from R's binomial mustart (s + 0.5) / (n + 1). Which columns are aliased is decided once, at the
// first iteration's weights (a remaining norm below 1e-7 of the column's own, as R's QR). Requires n >= 1 and valid
// counts (checked by the caller). A diverging fit (separation) stops at max_iterations or when its deviance stops
// falling, with finite estimates; see last_step.
IrlsFit FitLogistic(const BinomialDesign& design, const std::vector<int>& columns,
                    const std::vector<double>& start_beta, const IrlsOptions& options);

// The deviance of each model that drops one estimable column of `full` (positions `drop` in full.columns; full must
// carry its information matrix), the models refitted together: every pass over the data serves all of them (two
// matrix products instead of one matrix-vector product per model), each model starts from the full fit's conditional
// estimate beta_-j - Cov(-j, j) / Cov(j, j) beta_j and takes quasi-Newton steps from the full fit's X'WX (BFGS
// updates), getting its own X'WX only where those converge slowly. Converged as FitLogistic on the predicted deviance
// decrease.
std::vector<double> DropOneDeviances(const BinomialDesign& design, const IrlsFit& full, const std::vector<int>& drop,
                                     const IrlsOptions& options);

// R's logit inverse: the probability for eta, with eta clamped to +-30 (so it stays inside (0, 1)).
double LogitInverse(double eta);

// The binomial deviance 2 sum [s log(s / (n mu)) + (n - s) log((n - s) / (n (1 - mu)))] with 0 log 0 = 0.
double BinomialDeviance(const BinomialDesign& design, const std::vector<double>& mu);

// Pearson's chi-squared sum (s - n mu)^2 / (n mu (1 - mu)).
double PearsonChiSquared(const BinomialDesign& design, const std::vector<double>& mu);

}  // namespace fieldtune
