// The surrogate's hyperparameters by maximum a posteriori: the restricted (trend-integrated) log likelihood plus the
// log priors stated in core/surrogate.h, maximised by NLopt L-BFGS with analytic gradients from deterministic starts.
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/surrogate.h"
#include "core/surrogate_impl.h"

namespace fieldtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Prior log-SD of every hyperparameter: the data may move each a factor e from its prior median at one SD's cost.
constexpr double kPriorLogSd = 1.0;
// Length-scale bounds (coded): below 0.05 (1/40 of the coded range) every run is independent of every other and the
// surrogate learns nothing between runs; above 20 the residual is flat across the region, indistinguishable from the
// trend's intercept. The prior makes both ends unlikely anyway; the bounds keep the search finite.
constexpr double kMinLengthScale = 0.05;
constexpr double kMaxLengthScale = 20.0;
// Amplitude and noise are searched within this many prior SDs of their medians (prior density e^-18 there).
constexpr double kLogBoundSds = 6.0;
// The same floor as the noise of core/surrogate.cc: the run-to-run part is at least this fraction of the residual
// mean square.
constexpr double kNoiseFloorFraction = 0.01;
// A start's search ends when the hyperparameters' logs move less than this (a 0.01 % change, far below anything
// that moves a prediction) or after kMaxEvaluations likelihood evaluations.
constexpr double kLogTolerance = 1e-4;
constexpr int kMaxEvaluations = 150;
// The shorter and longer length-scale starts, as factors of the prior median: the likelihood of a few runs is often
// bimodal between a smooth and a wiggly explanation of the same residuals.
constexpr double kStartFactors[] = {0.5, 2.0};
// The likelihood subset keeps at least this many residual df above the trend's p (REML on fewer sees mostly noise).
constexpr int kMinFitDf = 20;

struct Problem {
  const SurrogateData* data = nullptr;
  Eigen::MatrixXd x, f;
  Eigen::VectorXd y, binomial;
  bool fit_noise = false;
  double fixed_noise2 = 0.0;
  std::vector<double> prior_median;  // log scale: k length scales, amplitude, (noise)
  int evaluations = 0;
};

int Dim(const Problem& pr) { return pr.data->k + 1 + (pr.fit_noise ? 1 : 0); }

SurrogateHyperparameters FromLogs(const Problem& pr, const double* u) {
  SurrogateHyperparameters h;
  const int k = pr.data->k;
  for (int j = 0; j < k; ++j) h.length_scales.push_back(std::exp(u[j]));
  h.amplitude = std::exp(u[k]);
  h.noise = pr.fit_noise ? std::exp(u[k + 1]) : std::sqrt(pr.fixed_noise2);
  return h;
}

// Negative log posterior (restricted likelihood + log priors) and its gradient in the logs.
double NegLogPosterior(const Problem& pr, const double* u, double* grad) {
  const SurrogateData& d = *pr.data;
  const int k = d.k;
  const int dim = Dim(pr);
  const SurrogateHyperparameters h = FromLogs(pr, u);
  const Eigen::Index n = pr.x.rows();
  const double a2 = h.amplitude * h.amplitude;
  const double noise2 = h.noise * h.noise;
  const Eigen::VectorXd diag = (pr.binomial.array() + noise2).matrix();
  const Eigen::MatrixXd sigma = TrialCovariance(d, h, pr.x, diag);
  Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd sigma_inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd b = sigma_inv * pr.f;  // Sigma^-1 F
  Eigen::LLT<Eigen::MatrixXd> a_llt(pr.f.transpose() * b);
  if (a_llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd p_mat = sigma_inv - b * a_llt.solve(b.transpose());
  const Eigen::VectorXd alpha = p_mat * pr.y;
  double log_det = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) log_det += 2.0 * std::log(llt.matrixLLT()(i, i));
  for (Eigen::Index i = 0; i < a_llt.matrixLLT().rows(); ++i) log_det += 2.0 * std::log(a_llt.matrixLLT()(i, i));
  double value = 0.5 * (log_det + pr.y.dot(alpha));
  for (int i = 0; i < dim; ++i) {
    const double z = (u[i] - pr.prior_median[i]) / kPriorLogSd;
    value += 0.5 * z * z;
  }
  if (grad != nullptr) {
    // d(-log L)/d theta = -1/2 sum_ab (alpha_a alpha_b - P_ab) dSigma_ab.
    std::fill(grad, grad + dim, 0.0);
    const double root5 = std::sqrt(5.0);
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index c = 0; c < a; ++c) {
        const double w = 2.0 * (alpha(a) * alpha(c) - p_mat(a, c));  // both triangles
        double r2 = 0.0;
        for (int j = 0; j < k; ++j) {
          const double q = (pr.x(a, j) - pr.x(c, j)) / h.length_scales[j];
          r2 += q * q;
        }
        const double r = std::sqrt(r2);
        const double e = std::exp(-root5 * r);
        const double kern = (1.0 + root5 * r + 5.0 * r2 / 3.0) * e;
        const double dk = a2 * (5.0 / 3.0) * (1.0 + root5 * r) * e;  // times (d_j / l_j)² = dK / d log l_j
        for (int j = 0; j < k; ++j) {
          const double q = (pr.x(a, j) - pr.x(c, j)) / h.length_scales[j];
          grad[j] -= 0.5 * w * dk * q * q;
        }
        grad[k] -= 0.5 * w * 2.0 * a2 * kern;
      }
      const double w = alpha(a) * alpha(a) - p_mat(a, a);
      grad[k] -= 0.5 * w * 2.0 * a2;
      if (pr.fit_noise) grad[k + 1] -= 0.5 * w * 2.0 * noise2;
    }
    for (int i = 0; i < dim; ++i) grad[i] += (u[i] - pr.prior_median[i]) / (kPriorLogSd * kPriorLogSd);
  }
  return value;
}

double NloptObjective(unsigned n, const double* u, double* grad, void* data) {
  (void)n;
  auto* pr = static_cast<Problem*>(data);
  ++pr->evaluations;
  return NegLogPosterior(*pr, u, grad);
}

// A deterministic spread-out subset of at most `limit` trials: greedy farthest-point order from the trial nearest the
// centroid (ties to the lower index), so the likelihood sees the whole design and not one corner of it.
std::vector<int> SpreadSubset(const SurrogateData& d, int limit) {
  const int n = static_cast<int>(d.x.rows());
  std::vector<int> chosen;
  if (n <= limit) {
    for (int i = 0; i < n; ++i) chosen.push_back(i);
    return chosen;
  }
  const Eigen::RowVectorXd centroid = d.x.colwise().mean();
  int first = 0;
  for (int i = 1; i < n; ++i) {
    if ((d.x.row(i) - centroid).squaredNorm() < (d.x.row(first) - centroid).squaredNorm()) first = i;
  }
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  std::vector<bool> taken(n, false);
  int next = first;
  while (static_cast<int>(chosen.size()) < limit) {
    chosen.push_back(next);
    taken[next] = true;
    int best = -1;
    for (int i = 0; i < n; ++i) {
      if (taken[i]) continue;
      nearest[i] = std::min(nearest[i], (d.x.row(i) - d.x.row(next)).squaredNorm());
      if (best < 0 || nearest[i] > nearest[best]) best = i;
    }
    if (best < 0) break;
    next = best;
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace

StatusOr<Surrogate> Surrogate::Fit(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                   const SurrogateOptions& options) {
  StatusOr<SurrogateData> prepared = PrepareData(terms, trials, options);
  if (!prepared.ok()) return prepared.status();
  SurrogateData data = std::move(prepared).value();
  const int k = data.k;
  SurrogateHyperparameters medians;
  medians.length_scales.assign(k, data.spacing);
  medians.amplitude = std::sqrt(data.residual_ms_floored);
  const bool fit_noise = data.noise_rule == SurrogateData::NoiseRule::kFitted;
  const double noise_median2 =
      std::max({data.residual_ms - data.mean_binomial, kNoiseFloorFraction * data.residual_ms, data.variance_floor});
  medians.noise = fit_noise ? std::sqrt(noise_median2) : std::sqrt(data.fixed_noise2);

  if (!options.residual) {
    SurrogateHyperparameters h = medians;
    h.amplitude = 0.0;
    StatusOr<std::shared_ptr<Impl>> impl = BuildPosterior(std::move(data), h, kNaN);
    if (!impl.ok()) return impl.status();
    return Surrogate(std::move(impl).value());
  }

  Problem pr;
  pr.data = &data;
  pr.fit_noise = fit_noise;
  pr.fixed_noise2 = data.fixed_noise2;
  const int p = static_cast<int>(terms.size());
  const std::vector<int> subset = SpreadSubset(data, std::max(options.max_fit_trials, p + kMinFitDf));
  const Eigen::Index m = static_cast<Eigen::Index>(subset.size());
  pr.x.resize(m, k);
  pr.f.resize(m, p);
  pr.y.resize(m);
  pr.binomial.resize(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    pr.x.row(i) = data.x.row(subset[i]);
    pr.f.row(i) = data.f.row(subset[i]);
    pr.y(i) = data.y(subset[i]);
    pr.binomial(i) = data.binomial(subset[i]);
  }
  for (int j = 0; j < k; ++j) pr.prior_median.push_back(std::log(data.spacing));
  pr.prior_median.push_back(std::log(medians.amplitude));
  if (fit_noise) pr.prior_median.push_back(std::log(medians.noise));
  const int dim = Dim(pr);
  std::vector<double> lower(dim), upper(dim);
  for (int j = 0; j < k; ++j) {
    lower[j] = std::log(kMinLengthScale);
    upper[j] = std::log(kMaxLengthScale);
  }
  for (int i = k; i < dim; ++i) {
    lower[i] = pr.prior_median[i] - kLogBoundSds * kPriorLogSd;
    upper[i] = pr.prior_median[i] + kLogBoundSds * kPriorLogSd;
  }

  std::vector<std::vector<double>> starts;
  starts.push_back(pr.prior_median);
  for (double factor : kStartFactors) {
    std::vector<double> s = pr.prior_median;
    for (int j = 0; j < k; ++j) s[j] += std::log(factor);
    starts.push_back(s);
  }
  if (options.warm_start) {
    std::vector<double> s;
    for (double l : options.warm_start->length_scales) s.push_back(std::log(l));
    s.push_back(std::log(std::max(options.warm_start->amplitude, medians.amplitude * 1e-3)));
    if (fit_noise) s.push_back(std::log(std::max(options.warm_start->noise, medians.noise * 1e-3)));
    // A warm start from the previous fit is usually at the optimum already: search from it and the prior median only.
    starts = {s, pr.prior_median};
  }

  nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, static_cast<unsigned>(dim));
  std::vector<double> best = pr.prior_median;
  double best_value = NegLogPosterior(pr, best.data(), nullptr);
  if (opt != nullptr) {
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_min_objective(opt, NloptObjective, &pr);
    nlopt_set_xtol_abs1(opt, kLogTolerance);
    nlopt_set_maxeval(opt, kMaxEvaluations);
    for (std::vector<double> s : starts) {
      for (int i = 0; i < dim; ++i) s[i] = std::clamp(s[i], lower[i], upper[i]);
      double value = 0.0;
      const nlopt_result r = nlopt_optimize(opt, s.data(), &value);
      if (r < 0 && r != NLOPT_ROUNDOFF_LIMITED) continue;
      value = NegLogPosterior(pr, s.data(), nullptr);
      if (std::isfinite(value) && value < best_value - 1e-12) {
        best_value = value;
        best = s;
      }
    }
    nlopt_destroy(opt);
  }
  const SurrogateHyperparameters h = FromLogs(pr, best.data());
  StatusOr<std::shared_ptr<Impl>> impl = BuildPosterior(std::move(data), h, -best_value);
  if (!impl.ok()) return impl.status();
  return Surrogate(std::move(impl).value());
}

}  // namespace fieldtune
