// Universal kriging with a Matérn-5/2 residual: the prepared data, the posterior (Cholesky of the trial covariance),
// predictions, and the MAP search of the hyperparameters (restricted log likelihood + the log priors stated in
// core/surrogate.h, maximised by NLopt L-BFGS with analytic gradients from deterministic starts).
#include "core/surrogate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

#include <Eigen/Dense>
#include <nlopt.h>

#include "core/distributions.h"
#include "core/logit_posterior.h"
#include "core/point_class.h"
#include "core/surrogate_internal.h"

namespace fieldtune {

// The prepared data and the posterior of a Surrogate (Eigen types stay in this file).
struct SurrogateData {
  enum class NoiseRule { kResidual, kPureError, kFitted };

  std::vector<Term> terms;
  std::vector<SurrogateTrial> trials;
  SurrogateOptions options;
  int k = 0;
  Eigen::MatrixXd x;          // n x k coded settings
  Eigen::MatrixXd f;          // n x p trend model matrix
  Eigen::VectorXd y;          // n
  Eigen::VectorXd binomial;   // n binomial variances (0 for measured values)
  Eigen::MatrixXd ftf_inv;    // (F'F)^-1, for the trend's leverage
  double max_leverage = 0.0;
  int typical_attempts = 0;   // median attempts of the trials with attempts (0 when none)
  int residual_df = 0;
  double residual_ms = 0.0;          // ordinary least squares SSE / (n - p)
  double residual_ms_floored = 0.0;  // the same, at least variance_floor
  double variance_floor = 0.0;
  double mean_binomial = 0.0;
  int pure_error_df = 0;
  double pure_error_ms = 0.0;
  NoiseRule noise_rule = NoiseRule::kResidual;
  double fixed_noise2 = 0.0;  // noise² for kResidual and kPureError
  int noise_df = 0;
  double spacing = 1.0;       // the length scales' prior median
};

struct Surrogate::Impl {
  SurrogateData data;
  SurrogateHyperparameters hyper;
  double log_posterior = 0.0;
  Eigen::LLT<Eigen::MatrixXd> llt;    // Sigma = amplitude² K + diag(noise² + b) = L L'
  Eigen::MatrixXd g;                  // L^-1 F
  Eigen::LLT<Eigen::MatrixXd> a_llt;  // F' Sigma^-1 F
  Eigen::VectorXd beta;               // generalised least-squares trend coefficients
  Eigen::VectorXd weights;            // Sigma^-1 (y - F beta)
  double quantile = 0.0;
  // Whether the hyperparameters are a MAP estimate (Fit; FitKnownNoise, whose given ones are the logit surface's MAP)
  // whose uncertainty the intervals of Predict take in (HyperparameterSigmaPoints); false for WithHyperparameters,
  // Believe and amplitude 0.
  bool marginal = false;
  mutable std::once_flag sigma_once;
  mutable std::vector<std::shared_ptr<const Impl>> sigma_points;  // built on the first Predict

  double Mean(const double* x) const;
  // Posterior variance of the mean response at x; the trend row in `leverage_row` when not null.
  double Variance(const std::vector<double>& x, Eigen::VectorXd* leverage_row) const;
  // Mean and Variance at x with one cross-covariance for both.
  void MeanVariance(const std::vector<double>& x, double* mean, double* variance) const;
};

double SquaredDistance(const std::vector<double>& a, const std::vector<double>& b);
double Matern52(double r);
StatusOr<SurrogateData> PrepareData(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                    const SurrogateOptions& options);
// amplitude² k(x, xs_i) for every row of xs.
Eigen::VectorXd CrossCovariance(const SurrogateData& d, const SurrogateHyperparameters& h, const double* x,
                                const Eigen::MatrixXd& xs);
// amplitude² K(xs, xs) + diag(extra_diagonal) + jitter.
Eigen::MatrixXd TrialCovariance(const SurrogateData& d, const SurrogateHyperparameters& h, const Eigen::MatrixXd& xs,
                                const Eigen::VectorXd& extra_diagonal);
StatusOr<std::shared_ptr<Surrogate::Impl>> BuildPosterior(SurrogateData data, const SurrogateHyperparameters& hyper,
                                                          double log_posterior);
// The posteriors at the hyperparameters kSigmaPointSds posterior SDs either way of the MAP along each principal axis
// of the Laplace approximation of their posterior (defined with the MAP search below).
std::vector<std::shared_ptr<const Surrogate::Impl>> HyperparameterSigmaPoints(const Surrogate::Impl& im);


namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Two settings closer than this (coded) are the same setting (replicates).
constexpr double kSameSetting = 1e-9;
// Too few pure-error df to fix the noise at: the 95 % range of chi²(df)/df is 0.07..3.1 at 3 df but 0.001..5 at 1 df.
constexpr int kMinPureErrorDf = 3;
// The binomial part can exceed the replicates' observed variance by chance; the run-to-run part is then kept at this
// fraction of the pure-error mean square rather than 0 (some run-to-run scatter is always there, and the noise
// matrix stays well conditioned).
constexpr double kNoiseFloorFraction = 0.01;
// Variance scales below this fraction of the response's variance (or 1 when the response is constant) are treated as
// this: an exact fit has residual mean square 0, but a prior median and a noise level must be positive.
constexpr double kRelativeVarianceFloor = 1e-6;
// Diagonal jitter relative to the covariance's largest diagonal entry: Matérn matrices of nearby settings are nearly
// singular in floating point; 1e-10 is far below any noise that matters and well above the rounding of a Cholesky.
constexpr double kJitter = 1e-10;

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

double BinomialVariance(double y, int attempts, double scale) {
  if (attempts <= 0) return 0.0;
  const double successes = std::clamp(y / scale, 0.0, 1.0) * attempts;
  const double p = (successes + 0.5) / (attempts + 1.0);
  return scale * scale * p * (1.0 - p) / attempts;
}

int TypicalAttempts(const std::vector<SurrogateTrial>& trials) {
  std::vector<double> attempts;
  for (const SurrogateTrial& t : trials) {
    if (t.attempts > 0) attempts.push_back(t.attempts);
  }
  return attempts.empty() ? 0 : static_cast<int>(std::lround(Median(std::move(attempts))));
}

PureError PooledPureError(const std::vector<SurrogateTrial>& trials, double proportion_scale) {
  PureError pe;
  std::vector<bool> used(trials.size(), false);
  int replicated = 0;
  for (size_t i = 0; i < trials.size(); ++i) {
    if (used[i]) continue;
    std::vector<size_t> group{i};
    for (size_t j = i + 1; j < trials.size(); ++j) {
      if (!used[j] && SquaredDistance(trials[i].coded, trials[j].coded) <= kSameSetting * kSameSetting) {
        group.push_back(j);
        used[j] = true;
      }
    }
    if (group.size() < 2) continue;
    double mean = 0.0;
    for (size_t g : group) mean += trials[g].y / static_cast<double>(group.size());
    for (size_t g : group) {
      pe.ss += (trials[g].y - mean) * (trials[g].y - mean);
      pe.mean_binomial += BinomialVariance(trials[g].y, trials[g].attempts, proportion_scale);
    }
    replicated += static_cast<int>(group.size());
    pe.df += static_cast<int>(group.size()) - 1;
  }
  if (replicated > 0) pe.mean_binomial /= replicated;
  return pe;
}

Status SurrogateOptions::Validate(int k) const {
  if (!(proportion_scale > 0.0) || !std::isfinite(proportion_scale)) {
    return InvalidArgumentError("surrogate: proportion_scale must be finite and > 0");
  }
  if (!(confidence > 0.0 && confidence < 1.0)) return InvalidArgumentError("surrogate: confidence must be in (0, 1)");
  if (max_fit_trials < 2) return InvalidArgumentError("surrogate: max_fit_trials must be >= 2");
  if (warm_start) {
    if (static_cast<int>(warm_start->length_scales.size()) != k) {
      return InvalidArgumentError("surrogate: warm_start.length_scales needs one value per factor");
    }
    for (double l : warm_start->length_scales) {
      if (!(l > 0.0) || !std::isfinite(l)) return InvalidArgumentError("surrogate: warm_start.length_scales must be > 0");
    }
    if (!(warm_start->amplitude >= 0.0) || !std::isfinite(warm_start->amplitude) || !(warm_start->noise >= 0.0) ||
        !std::isfinite(warm_start->noise)) {
      return InvalidArgumentError("surrogate: warm_start.amplitude and warm_start.noise must be finite and >= 0");
    }
  }
  return Status::Ok();
}

double SquaredDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return s;
}

double Matern52(double r) {
  const double s = std::sqrt(5.0) * r;
  return (1.0 + s + s * s / 3.0) * std::exp(-s);
}

// An empty SurrogateData of n trials of k factors for the trend `terms` (matrices sized, nothing filled).
SurrogateData SizedData(const std::vector<Term>& terms, const SurrogateOptions& options, int k, int n) {
  SurrogateData d;
  d.terms = terms;
  d.options = options;
  d.k = k;
  const int p = static_cast<int>(terms.size());
  d.f.resize(n, p);
  d.x.resize(n, k);
  d.y.resize(n);
  d.binomial.resize(n);
  return d;
}

// (F'F)^-1 and the largest trend leverage over the trials (F filled).
void SetLeverage(SurrogateData* d) {
  const Eigen::Index p = d->f.cols();
  d->ftf_inv = (d->f.transpose() * d->f).ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  d->max_leverage = 0.0;
  for (Eigen::Index i = 0; i < d->f.rows(); ++i) {
    const Eigen::VectorXd fi = d->f.row(i).transpose();
    d->max_leverage = std::max(d->max_leverage, fi.dot(d->ftf_inv * fi));
  }
}

// ---- Data preparation shared by Fit and WithHyperparameters ----

StatusOr<SurrogateData> PrepareData(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                    const SurrogateOptions& options) {
  if (terms.empty()) return InvalidArgumentError("surrogate: the trend needs at least one term");
  const int k = static_cast<int>(terms.front().powers.size());
  FIELDTUNE_RETURN_IF_ERROR(options.Validate(k));
  for (const Term& t : terms) {
    if (static_cast<int>(t.powers.size()) != k) return InvalidArgumentError("surrogate: terms of different sizes");
  }
  for (const SurrogateTrial& t : trials) {
    if (static_cast<int>(t.coded.size()) != k) {
      return InvalidArgumentError("surrogate: a trial needs " + std::to_string(k) + " coded settings");
    }
    for (double c : t.coded) {
      if (!std::isfinite(c)) return InvalidArgumentError("surrogate: a trial has a non-finite setting");
    }
    if (!std::isfinite(t.y)) return InvalidArgumentError("surrogate: a trial has a non-finite value");
    if (t.attempts < 0) return InvalidArgumentError("surrogate: attempts must be >= 0");
  }
  const int n = static_cast<int>(trials.size());
  const int p = static_cast<int>(terms.size());
  if (n < p + 1) {
    return InvalidArgumentError("surrogate: " + std::to_string(n) + " trials cannot fit a " + std::to_string(p) +
                                "-term trend with residual degrees of freedom");
  }
  SurrogateData d = SizedData(terms, options, k, n);
  d.trials = trials;
  for (int i = 0; i < n; ++i) {
    const std::vector<double> row = ModelRow(terms, trials[i].coded);
    for (int c = 0; c < p; ++c) d.f(i, c) = row[c];
    for (int j = 0; j < k; ++j) d.x(i, j) = trials[i].coded[j];
    d.y(i) = trials[i].y;
    d.binomial(i) = BinomialVariance(trials[i].y, trials[i].attempts, options.proportion_scale);
  }
  d.typical_attempts = TypicalAttempts(trials);

  // Ordinary least squares: leverage, residual mean square (the scale of the priors and of the noise without
  // replicates).
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(d.f);
  if (qr.rank() < p) return InvalidArgumentError("surrogate: the trials cannot estimate every term of the trend");
  SetLeverage(&d);
  const Eigen::VectorXd beta = qr.solve(d.y);
  const double sse = (d.y - d.f * beta).squaredNorm();
  d.residual_df = n - p;
  const double mean_y = d.y.mean();
  const double var_y = (d.y.array() - mean_y).square().sum() / std::max(1, n - 1);
  d.variance_floor = kRelativeVarianceFloor * (var_y > 0.0 ? var_y : 1.0);
  d.residual_ms = sse / d.residual_df;
  d.mean_binomial = d.binomial.mean();

  const PureError pe = PooledPureError(trials, options.proportion_scale);
  d.pure_error_df = pe.df;
  if (pe.df > 0) d.pure_error_ms = pe.ss / pe.df;
  // Run-to-run variance beyond the binomial part, as the header states.
  if (!options.residual) {
    d.noise_rule = SurrogateData::NoiseRule::kResidual;
    const double extra = d.residual_ms - d.mean_binomial;
    d.fixed_noise2 = d.mean_binomial > 0.0 ? std::max(extra, kNoiseFloorFraction * d.residual_ms) : d.residual_ms;
    d.noise_df = d.residual_df;
  } else if (pe.df >= kMinPureErrorDf) {
    d.noise_rule = SurrogateData::NoiseRule::kPureError;
    d.fixed_noise2 = std::max(d.pure_error_ms - pe.mean_binomial, kNoiseFloorFraction * d.pure_error_ms);
    d.noise_df = pe.df;
  } else {
    d.noise_rule = SurrogateData::NoiseRule::kFitted;
    d.fixed_noise2 = kNaN;
    d.noise_df = d.residual_df;
  }
  d.fixed_noise2 = std::isnan(d.fixed_noise2) ? kNaN : std::max(d.fixed_noise2, d.variance_floor);
  d.residual_ms_floored = std::max(d.residual_ms, d.variance_floor);

  // The design's spacing (core/point_class.h), the length scales' prior median.
  std::vector<std::vector<double>> settings;
  for (const SurrogateTrial& t : trials) settings.push_back(t.coded);
  d.spacing = DesignSpacing(settings);
  return d;
}

// ---- Posterior ----

Eigen::VectorXd CrossCovariance(const SurrogateData& d, const SurrogateHyperparameters& h, const double* x,
                                const Eigen::MatrixXd& xs) {
  const double a2 = h.amplitude * h.amplitude;
  Eigen::VectorXd kv(xs.rows());
  for (Eigen::Index i = 0; i < xs.rows(); ++i) {
    double s = 0.0;
    for (int j = 0; j < d.k; ++j) {
      const double u = (x[j] - xs(i, j)) / h.length_scales[j];
      s += u * u;
    }
    kv(i) = a2 * Matern52(std::sqrt(s));
  }
  return kv;
}

Eigen::MatrixXd TrialCovariance(const SurrogateData& d, const SurrogateHyperparameters& h, const Eigen::MatrixXd& xs,
                                const Eigen::VectorXd& extra_diagonal) {
  const Eigen::Index n = xs.rows();
  const double a2 = h.amplitude * h.amplitude;
  Eigen::MatrixXd c(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    c(i, i) = a2;
    for (Eigen::Index j = 0; j < i; ++j) {
      double s = 0.0;
      for (int q = 0; q < d.k; ++q) {
        const double u = (xs(i, q) - xs(j, q)) / h.length_scales[q];
        s += u * u;
      }
      c(i, j) = c(j, i) = a2 * Matern52(std::sqrt(s));
    }
  }
  c.diagonal() += extra_diagonal;
  const double jitter = kJitter * std::max(c.diagonal().maxCoeff(), d.variance_floor);
  c.diagonal().array() += jitter;
  return c;
}

StatusOr<std::shared_ptr<Surrogate::Impl>> BuildPosterior(SurrogateData data, const SurrogateHyperparameters& hyper,
                                                          double log_posterior) {
  auto impl = std::make_shared<Surrogate::Impl>();
  impl->data = std::move(data);
  impl->hyper = hyper;
  impl->log_posterior = log_posterior;
  const SurrogateData& d = impl->data;
  const double noise2 = hyper.noise * hyper.noise;
  const Eigen::VectorXd noise = (d.binomial.array() + noise2).matrix();
  impl->llt.compute(TrialCovariance(d, hyper, d.x, noise));
  if (impl->llt.info() != Eigen::Success) return InternalError("surrogate: the trial covariance is not positive definite");
  impl->g = impl->llt.matrixL().solve(d.f);                  // L^-1 F
  const Eigen::VectorXd ly = impl->llt.matrixL().solve(d.y);  // L^-1 y
  impl->a_llt.compute(impl->g.transpose() * impl->g);         // F' Sigma^-1 F
  if (impl->a_llt.info() != Eigen::Success) return InternalError("surrogate: the trend is not estimable");
  impl->beta = impl->a_llt.solve(impl->g.transpose() * ly);
  impl->weights = impl->llt.solve(d.y - d.f * impl->beta);    // Sigma^-1 (y - F beta)
  impl->quantile = d.noise_df > 0 ? TQuantile(0.5 + 0.5 * d.options.confidence, d.noise_df) : kNaN;
  return impl;
}

double Surrogate::Impl::Mean(const double* x) const {
  const std::vector<double> xv(x, x + data.k);
  const std::vector<double> row = ModelRow(data.terms, xv);
  double m = 0.0;
  for (size_t c = 0; c < row.size(); ++c) m += row[c] * beta(static_cast<Eigen::Index>(c));
  if (hyper.amplitude > 0.0) m += CrossCovariance(data, hyper, x, data.x).dot(weights);
  return m;
}

double Surrogate::Impl::Variance(const std::vector<double>& x, Eigen::VectorXd* leverage_row) const {
  const std::vector<double> row = ModelRow(data.terms, x);
  Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(row.data(), static_cast<Eigen::Index>(row.size()));
  if (leverage_row != nullptr) *leverage_row = f;
  double v = 0.0;
  if (hyper.amplitude > 0.0) {
    const Eigen::VectorXd kv = CrossCovariance(data, hyper, x.data(), data.x);
    const Eigen::VectorXd w = llt.matrixL().solve(kv);
    v = hyper.amplitude * hyper.amplitude - w.squaredNorm();
    f -= g.transpose() * w;
  }
  const Eigen::VectorXd z = a_llt.matrixL().solve(f);
  return std::max(0.0, v + z.squaredNorm());
}

StatusOr<Surrogate> Surrogate::WithHyperparameters(const std::vector<Term>& terms,
                                                   const std::vector<SurrogateTrial>& trials,
                                                   const SurrogateHyperparameters& hyper,
                                                   const SurrogateOptions& options) {
  StatusOr<SurrogateData> d = PrepareData(terms, trials, options);
  if (!d.ok()) return d.status();
  if (static_cast<int>(hyper.length_scales.size()) != d->k) {
    return InvalidArgumentError("surrogate: length_scales needs one value per factor");
  }
  for (double l : hyper.length_scales) {
    if (!(l > 0.0) || !std::isfinite(l)) return InvalidArgumentError("surrogate: length scales must be > 0");
  }
  if (!(hyper.amplitude >= 0.0) || !std::isfinite(hyper.amplitude) || !(hyper.noise >= 0.0) ||
      !std::isfinite(hyper.noise)) {
    return InvalidArgumentError("surrogate: amplitude and noise must be finite and >= 0");
  }
  StatusOr<std::shared_ptr<Impl>> impl = BuildPosterior(std::move(d).value(), hyper, kNaN);
  if (!impl.ok()) return impl.status();
  return Surrogate(std::move(impl).value());
}

// The hyperparameters' uncertainty in the intervals: three-point Gauss–Hermite quadrature along each principal axis
// of the Laplace approximation (nodes at 0 and +-sqrt(3) SDs, weights 2/3 and 1/6: exact for polynomials of degree 5
// along the axis). The variance grows about exponentially in the log amplitude and the log length scales' shortening,
// so a rule exact only to degree 2 (+-1 SD, weights 1/2) would take in about half of E[amplitude²]'s growth.
constexpr double kSigmaPointSds = 1.7320508075688772;  // sqrt(3)
constexpr double kSigmaPointWeight = 1.0 / 6.0;

// The posterior variance of the mean response at x with the hyperparameters' uncertainty taken in: the mean squared
// deviation from the MAP's mean `mean` under the Laplace approximation N(MAP, H^-1) of their logs, E[s²(x) + (m(x) -
// mean)²], as a sum of one-dimensional integrals along the eigenvectors of H, each by the Gauss–Hermite rule above:
// g* + sum_j (g(+j) + g(-j) - 2 g*) / 6, g(+-j) at sqrt(3) SDs either way, g* = the MAP's variance `map_variance`.
// Never below g*: the MAP's interval is what the data say at their most likely explanation, and the other
// explanations they allow (a shorter length scale, a larger residual) only add the ways the truth can differ from it
// where the runs are sparse - at an unvisited corner the MAP of 17 runs may hold the residual at a length scale that
// shows almost no variance there, while shorter ones, nearly as likely, show a lot.
double MarginalVariance(const Surrogate::Impl& im, const std::vector<double>& x, double mean, double map_variance) {
  std::call_once(im.sigma_once, [&] { im.sigma_points = HyperparameterSigmaPoints(im); });
  if (im.sigma_points.empty()) return map_variance;
  double correction = 0.0;
  for (const std::shared_ptr<const Surrogate::Impl>& point : im.sigma_points) {
    double point_mean = 0.0, point_variance = 0.0;
    point->MeanVariance(x, &point_mean, &point_variance);
    const double d = point_mean - mean;
    correction += kSigmaPointWeight * (point_variance + d * d - map_variance);
  }
  return map_variance + std::max(0.0, correction);
}

SurrogatePrediction Surrogate::Predict(const std::vector<double>& coded, int m, int attempts) const {
  if (logit_) return logit_->Predict(coded, m, attempts);
  SurrogatePrediction out;
  out.m = m;
  Eigen::VectorXd f;
  out.mean = impl_->Mean(coded.data());
  double var = impl_->Variance(coded, &f);
  if (impl_->marginal) var = MarginalVariance(*impl_, coded, out.mean, var);
  out.se = std::sqrt(var);
  out.leverage = f.dot(impl_->data.ftf_inv * f);
  const int a = attempts < 0 ? impl_->data.typical_attempts : attempts;
  const double noise2 = impl_->hyper.noise * impl_->hyper.noise +
                        BinomialVariance(out.mean, a, impl_->data.options.proportion_scale);
  out.se_pred = std::sqrt(var + noise2 / m);
  const double t = impl_->quantile;
  out.ci_low = out.mean - t * out.se;
  out.ci_high = out.mean + t * out.se;
  out.pi_low = out.mean - t * out.se_pred;
  out.pi_high = out.mean + t * out.se_pred;
  return out;
}

double Surrogate::Mean(const std::vector<double>& coded) const {
  return logit_ ? logit_->Mean(coded) : impl_->Mean(coded.data());
}

double Surrogate::ExpectedMean(const std::vector<double>& coded) const {
  return logit_ ? logit_->ExpectedRate(coded) : impl_->Mean(coded.data());
}

void Surrogate::Impl::MeanVariance(const std::vector<double>& x, double* mean, double* variance) const {
  const std::vector<double> row = ModelRow(data.terms, x);
  Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(row.data(), static_cast<Eigen::Index>(row.size()));
  *mean = f.dot(beta);
  double v = 0.0;
  if (hyper.amplitude > 0.0) {
    const Eigen::VectorXd kv = CrossCovariance(data, hyper, x.data(), data.x);
    *mean += kv.dot(weights);
    const Eigen::VectorXd w = llt.matrixL().solve(kv);
    v = hyper.amplitude * hyper.amplitude - w.squaredNorm();
    f.noalias() -= g.transpose() * w;
  }
  const Eigen::VectorXd z = a_llt.matrixL().solve(f);
  *variance = std::max(0.0, v + z.squaredNorm());
}

void Surrogate::MeanSd(const std::vector<double>& coded, double* mean, double* sd) const {
  if (logit_) return logit_->MeanSd(coded, mean, sd);
  double variance = 0.0;
  impl_->MeanVariance(coded, mean, &variance);
  *sd = std::sqrt(variance);
}

// The trend's model rows of many settings as columns (p x m).
static Eigen::MatrixXd TrendColumns(const SurrogateData& d, const std::vector<std::vector<double>>& coded) {
  const Eigen::Index p = static_cast<Eigen::Index>(d.terms.size());
  Eigen::MatrixXd fs(p, static_cast<Eigen::Index>(coded.size()));
  for (Eigen::Index c = 0; c < fs.cols(); ++c) {
    const std::vector<double> row = ModelRow(d.terms, coded[c]);
    for (Eigen::Index r = 0; r < p; ++r) fs(r, c) = row[r];
  }
  return fs;
}

// Squared distance of two settings in units of the length scales.
static double ScaledSquaredDistance(const SurrogateData& d, const SurrogateHyperparameters& h,
                                    const std::vector<double>& x, const std::vector<double>& y) {
  double s2 = 0.0;
  for (int j = 0; j < d.k; ++j) {
    const double u = (x[j] - y[j]) / h.length_scales[j];
    s2 += u * u;
  }
  return s2;
}

std::vector<double> Surrogate::Sd(const std::vector<std::vector<double>>& coded, std::vector<double>* means) const {
  if (logit_) {  // the latent (logit-scale) SDs times the delta method's slopes
    std::vector<double> eta;
    std::vector<double> sd = logit_->latent().Sd(coded, &eta);
    for (size_t c = 0; c < coded.size(); ++c) {
      sd[c] *= logit_->Slope(eta[c]);
      eta[c] = logit_->Rate(eta[c]);
    }
    if (means != nullptr) *means = std::move(eta);
    return sd;
  }
  const SurrogateData& d = impl_->data;
  const Eigen::Index m = static_cast<Eigen::Index>(coded.size());
  Eigen::MatrixXd fs = TrendColumns(d, coded);
  Eigen::VectorXd prior = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd mean = fs.transpose() * impl_->beta;
  if (impl_->hyper.amplitude > 0.0) {
    Eigen::MatrixXd ks(d.x.rows(), m);
    for (Eigen::Index c = 0; c < m; ++c) ks.col(c) = CrossCovariance(d, impl_->hyper, coded[c].data(), d.x);
    mean += ks.transpose() * impl_->weights;
    const Eigen::MatrixXd w = impl_->llt.matrixL().solve(ks);
    prior = (impl_->hyper.amplitude * impl_->hyper.amplitude - w.colwise().squaredNorm().array()).matrix().transpose();
    fs -= impl_->g.transpose() * w;
  }
  const Eigen::MatrixXd z = impl_->a_llt.matrixL().solve(fs);
  std::vector<double> out(static_cast<size_t>(m));
  for (Eigen::Index c = 0; c < m; ++c) out[c] = std::sqrt(std::max(0.0, prior(c) + z.col(c).squaredNorm()));
  if (means != nullptr) means->assign(mean.data(), mean.data() + m);
  return out;
}

std::vector<double> Surrogate::Covariance(const std::vector<std::vector<double>>& a,
                                          const std::vector<std::vector<double>>& b) const {
  if (logit_) {  // the delta method: the latent covariances times the slopes scale mu (1 - mu) at both ends
    std::vector<double> cov = logit_->latent().Covariance(a, b);
    std::vector<double> sa(a.size()), sb(b.size());
    for (size_t i = 0; i < a.size(); ++i) sa[i] = logit_->Slope(logit_->latent().Mean(a[i]));
    for (size_t j = 0; j < b.size(); ++j) sb[j] = logit_->Slope(logit_->latent().Mean(b[j]));
    for (size_t i = 0; i < a.size(); ++i)
      for (size_t j = 0; j < b.size(); ++j) cov[i * b.size() + j] *= sa[i] * sb[j];
    return cov;
  }
  const SurrogateData& d = impl_->data;
  const Eigen::Index na = static_cast<Eigen::Index>(a.size()), nb = static_cast<Eigen::Index>(b.size());
  Eigen::MatrixXd fa = TrendColumns(d, a), fb = TrendColumns(d, b);
  // cov(x, y) = amplitude² k(x, y) - w_x'w_y + z_x'z_y with w = L^-1 k(trials, .) and z = L_A^-1 (f - G'w): the
  // residual process's posterior covariance plus the trend coefficients' (universal kriging).
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(na, nb);
  const double a2 = impl_->hyper.amplitude * impl_->hyper.amplitude;
  if (a2 > 0.0) {
    Eigen::MatrixXd ka(d.x.rows(), na), kb(d.x.rows(), nb);
    for (Eigen::Index c = 0; c < na; ++c) ka.col(c) = CrossCovariance(d, impl_->hyper, a[c].data(), d.x);
    for (Eigen::Index c = 0; c < nb; ++c) kb.col(c) = CrossCovariance(d, impl_->hyper, b[c].data(), d.x);
    const Eigen::MatrixXd wa = impl_->llt.matrixL().solve(ka), wb = impl_->llt.matrixL().solve(kb);
    for (Eigen::Index i = 0; i < na; ++i) {
      for (Eigen::Index j = 0; j < nb; ++j) cov(i, j) = a2 * Matern52(std::sqrt(ScaledSquaredDistance(d, impl_->hyper, a[i], b[j])));
    }
    cov.noalias() -= wa.transpose() * wb;
    fa.noalias() -= impl_->g.transpose() * wa;
    fb.noalias() -= impl_->g.transpose() * wb;
  }
  const Eigen::MatrixXd za = impl_->a_llt.matrixL().solve(fa), zb = impl_->a_llt.matrixL().solve(fb);
  cov.noalias() += za.transpose() * zb;
  std::vector<double> out(static_cast<size_t>(na * nb));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.data(), na, nb) = cov;
  return out;
}

struct SetPosterior::Impl {
  std::vector<std::vector<double>> coded;
  std::vector<double> length_scales;
  double a2 = 0.0;
  Eigen::MatrixXd w;  // L^-1 amplitude² k(trials, set), n x m (empty without a residual process)
  Eigen::MatrixXd z;  // L_A^-1 (f(set) - G'w), p x m
  // The logit surface's delta-method slopes scale mu (1 - mu), one per member (empty: covariances as they are).
  std::vector<double> slope;
};

SetPosterior Surrogate::OnSet(const std::vector<std::vector<double>>& coded) const {
  if (logit_) {  // the latent posterior on the set, its means and SDs on the rate scale, the slopes kept
    SetPosterior latent = logit_->latent().OnSet(coded);
    auto set = std::make_shared<SetPosterior::Impl>(*latent.impl_);
    SetPosterior out;
    out.mean_ = latent.mean_;
    out.sd_ = latent.sd_;
    set->slope.resize(coded.size());
    for (size_t c = 0; c < coded.size(); ++c) {
      set->slope[c] = logit_->Slope(latent.mean_[c]);
      out.mean_[c] = logit_->Rate(latent.mean_[c]);
      out.sd_[c] *= set->slope[c];
    }
    out.impl_ = std::move(set);
    return out;
  }
  const SurrogateData& d = impl_->data;
  const Eigen::Index m = static_cast<Eigen::Index>(coded.size());
  auto set = std::make_shared<SetPosterior::Impl>();
  set->coded = coded;
  set->length_scales = impl_->hyper.length_scales;
  set->a2 = impl_->hyper.amplitude * impl_->hyper.amplitude;
  Eigen::MatrixXd fs = TrendColumns(d, coded);
  Eigen::VectorXd mean = fs.transpose() * impl_->beta;
  Eigen::VectorXd prior = Eigen::VectorXd::Zero(m);
  if (set->a2 > 0.0) {
    Eigen::MatrixXd ks(d.x.rows(), m);
    for (Eigen::Index c = 0; c < m; ++c) ks.col(c) = CrossCovariance(d, impl_->hyper, coded[c].data(), d.x);
    mean += ks.transpose() * impl_->weights;
    set->w = impl_->llt.matrixL().solve(ks);
    prior = (set->a2 - set->w.colwise().squaredNorm().array()).matrix().transpose();
    fs -= impl_->g.transpose() * set->w;
  }
  set->z = impl_->a_llt.matrixL().solve(fs);
  SetPosterior out;
  out.mean_.assign(mean.data(), mean.data() + m);
  out.sd_.resize(static_cast<size_t>(m));
  for (Eigen::Index c = 0; c < m; ++c) out.sd_[c] = std::sqrt(std::max(0.0, prior(c) + set->z.col(c).squaredNorm()));
  out.impl_ = std::move(set);
  return out;
}

std::vector<double> SetPosterior::Covariance(const std::vector<size_t>& rows, const std::vector<size_t>& cols) const {
  const Impl& s = *impl_;
  const Eigen::Index nr = static_cast<Eigen::Index>(rows.size()), nc = static_cast<Eigen::Index>(cols.size());
  auto gather = [](const Eigen::MatrixXd& from, const std::vector<size_t>& which) {
    Eigen::MatrixXd out(from.rows(), static_cast<Eigen::Index>(which.size()));
    for (size_t i = 0; i < which.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = from.col(static_cast<Eigen::Index>(which[i]));
    return out;
  };
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(nr, nc);
  if (s.a2 > 0.0) {
    for (Eigen::Index i = 0; i < nr; ++i) {
      const std::vector<double>& a = s.coded[rows[i]];
      for (Eigen::Index j = 0; j < nc; ++j) {
        const std::vector<double>& b = s.coded[cols[j]];
        double s2 = 0.0;
        for (size_t q = 0; q < a.size(); ++q) {
          const double u = (a[q] - b[q]) / s.length_scales[q];
          s2 += u * u;
        }
        cov(i, j) = s.a2 * Matern52(std::sqrt(s2));
      }
    }
    cov.noalias() -= gather(s.w, rows).transpose() * gather(s.w, cols);
  }
  cov.noalias() += gather(s.z, rows).transpose() * gather(s.z, cols);
  if (!s.slope.empty()) {
    for (Eigen::Index i = 0; i < nr; ++i)
      for (Eigen::Index j = 0; j < nc; ++j) cov(i, j) *= s.slope[rows[i]] * s.slope[cols[j]];
  }
  std::vector<double> out(static_cast<size_t>(nr * nc));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.data(), nr, nc) = cov;
  return out;
}

double Surrogate::RunVariance(const std::vector<double>& coded) const { return RunVarianceAtMean(Mean(coded)); }

double Surrogate::RunVarianceAtMean(double mean) const {
  if (logit_) return logit_->RunVarianceAtMean(mean);
  return impl_->hyper.noise * impl_->hyper.noise +
         BinomialVariance(mean, impl_->data.typical_attempts, impl_->data.options.proportion_scale);
}

Surrogate Surrogate::Believe(const std::vector<double>& coded) const {
  if (logit_) return Surrogate(std::make_shared<const LogitPosterior>(logit_->Believe(coded)));
  return SurrogateInternal::BelieveWithVariance(
      *this, coded, BinomialVariance(Mean(coded), impl_->data.typical_attempts, impl_->data.options.proportion_scale));
}

Surrogate SurrogateInternal::BelieveWithVariance(const Surrogate& s, const std::vector<double>& coded,
                                                 double variance) {
  // The data with one more row, observed at the posterior mean; everything else (noise rule and df, spacing,
  // leverage reference, priors) is kept: a fantasy is not new evidence about any of them.
  SurrogateData d = s.impl_->data;
  const double y = s.Mean(coded);
  d.trials.push_back({coded, y, d.typical_attempts});
  const Eigen::Index n = d.x.rows();
  d.x.conservativeResize(n + 1, Eigen::NoChange);
  d.f.conservativeResize(n + 1, Eigen::NoChange);
  d.y.conservativeResize(n + 1);
  d.binomial.conservativeResize(n + 1);
  const std::vector<double> row = ModelRow(d.terms, coded);
  for (size_t c = 0; c < row.size(); ++c) d.f(n, static_cast<Eigen::Index>(c)) = row[c];
  for (int j = 0; j < d.k; ++j) d.x(n, j) = coded[j];
  d.y(n) = y;
  d.binomial(n) = variance;
  StatusOr<std::shared_ptr<Surrogate::Impl>> impl = BuildPosterior(std::move(d), s.impl_->hyper, s.impl_->log_posterior);
  if (!impl.ok()) return s;
  return Surrogate(std::move(impl).value());
}

std::vector<double> SurrogateInternal::FittedAtTrials(const Surrogate& s) {
  const Surrogate::Impl& im = *s.impl_;
  Eigen::VectorXd fitted = im.data.f * im.beta;
  if (im.hyper.amplitude > 0.0) {
    // amplitude² K(trials, trials) Sigma^-1 (y - F beta), K without the noise diagonal.
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(im.data.x.rows());
    Eigen::MatrixXd k = TrialCovariance(im.data, im.hyper, im.data.x, zero);
    k.diagonal().array() = im.hyper.amplitude * im.hyper.amplitude;
    fitted += k * im.weights;
  }
  return {fitted.data(), fitted.data() + fitted.size()};
}

const SurrogateHyperparameters& Surrogate::hyperparameters() const {
  return logit_ ? logit_->hyperparameters() : impl_->hyper;
}
double Surrogate::quantile() const { return logit_ ? logit_->quantile() : impl_->quantile; }
int Surrogate::noise_df() const { return logit_ ? logit_->noise_df() : impl_->data.noise_df; }
double Surrogate::log_posterior() const { return logit_ ? logit_->latent().log_posterior() : impl_->log_posterior; }
double Surrogate::design_spacing() const { return logit_ ? logit_->design_spacing() : impl_->data.spacing; }
double Surrogate::max_leverage() const { return logit_ ? logit_->max_leverage() : impl_->data.max_leverage; }
const std::vector<SurrogateTrial>& Surrogate::trials() const { return logit_ ? logit_->trials() : impl_->data.trials; }
int Surrogate::k() const { return logit_ ? logit_->k() : impl_->data.k; }

StatusOr<Surrogate> Surrogate::FromBinomial(const BinomialModel& model, const std::vector<SurrogateTrial>& trials,
                                            const SurrogateOptions& options) {
  StatusOr<LogitPosterior> logit = LogitPosterior::Build(model, trials, options);
  if (!logit.ok()) return logit.status();
  return Surrogate(std::make_shared<const LogitPosterior>(std::move(logit).value()));
}

// ---- MAP search of the hyperparameters ----

namespace {

// Prior log-SD of the amplitude and the noise: the data may move each a factor e from its prior median at one SD's
// cost (the residual mean square measures both to within that).
constexpr double kPriorLogSd = 1.0;
// Prior log-SD of each length scale: the design's spacing is only a guess at the size of the features (nothing in 17
// runs measures a feature narrower than their spacing, nor rules one out), so the prior is wider than the others' -
// a factor e² at one SD - and the likelihood, not the prior, decides between a smooth and a sharp explanation once
// the runs show one (a threshold, a narrow peak). With a log-SD of 1 the MAP kept the length scales near the spacing
// on every surface of the simulator, including those with a step a few hundredths wide.
constexpr double kLengthScalePriorLogSd = 2.0;
// Length-scale bounds (coded): below 0.05 (1/40 of the coded range) every run is independent of every other and the
// surrogate learns nothing between runs; above 20 the residual is flat across the region, indistinguishable from the
// trend's intercept. The prior makes both ends unlikely anyway; the bounds keep the search finite.
constexpr double kMinLengthScale = 0.05;
constexpr double kMaxLengthScale = 20.0;
// Amplitude and noise are searched within this many prior SDs of their medians (prior density e^-18 there).
constexpr double kLogBoundSds = 6.0;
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
  std::vector<double> prior_sd;      // the same order: kLengthScalePriorLogSd, then kPriorLogSd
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
    const double z = (u[i] - pr.prior_median[i]) / pr.prior_sd[i];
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
    for (int i = 0; i < dim; ++i) grad[i] += (u[i] - pr.prior_median[i]) / (pr.prior_sd[i] * pr.prior_sd[i]);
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

// The MAP problem of `data`: the likelihood subset, which hyperparameters are free, their prior medians and bounds.
Problem BuildProblem(const SurrogateData& data, std::vector<double>* lower, std::vector<double>* upper) {
  const int k = data.k;
  const int p = static_cast<int>(data.terms.size());
  Problem pr;
  pr.data = &data;
  pr.fit_noise = data.noise_rule == SurrogateData::NoiseRule::kFitted;
  pr.fixed_noise2 = data.fixed_noise2;
  const std::vector<int> subset = SpreadSubset(data, std::max(data.options.max_fit_trials, p + kMinFitDf));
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
  const double noise_median2 =
      std::max({data.residual_ms - data.mean_binomial, kNoiseFloorFraction * data.residual_ms, data.variance_floor});
  for (int j = 0; j < k; ++j) pr.prior_median.push_back(std::log(data.spacing));
  pr.prior_median.push_back(0.5 * std::log(data.residual_ms_floored));
  if (pr.fit_noise) pr.prior_median.push_back(0.5 * std::log(noise_median2));
  const int dim = Dim(pr);
  pr.prior_sd.assign(dim, kPriorLogSd);
  for (int j = 0; j < k; ++j) pr.prior_sd[j] = kLengthScalePriorLogSd;
  lower->assign(dim, 0.0);
  upper->assign(dim, 0.0);
  for (int j = 0; j < k; ++j) {
    (*lower)[j] = std::log(kMinLengthScale);
    (*upper)[j] = std::log(kMaxLengthScale);
  }
  for (int i = k; i < dim; ++i) {
    (*lower)[i] = pr.prior_median[i] - kLogBoundSds * pr.prior_sd[i];
    (*upper)[i] = pr.prior_median[i] + kLogBoundSds * pr.prior_sd[i];
  }
  return pr;
}

// The MAP hyperparameters of `data` (options.residual): L-BFGS from the deterministic starts of core/surrogate.h;
// `medians` are the prior medians in natural units (the warm start's floors). *log_posterior is the maximum.
SurrogateHyperparameters SearchMap(const SurrogateData& data, const SurrogateOptions& options,
                                   const SurrogateHyperparameters& medians, double* log_posterior) {
  const int k = data.k;
  const bool fit_noise = data.noise_rule == SurrogateData::NoiseRule::kFitted;
  std::vector<double> lower, upper;
  Problem pr = BuildProblem(data, &lower, &upper);
  const int dim = Dim(pr);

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
  *log_posterior = -best_value;
  return FromLogs(pr, best.data());
}

// Step (log units) of the central differences of the analytic gradient that give the Hessian: the logs matter to a
// few hundredths, and the gradient's rounding error over 1e-4 is far below its change.
constexpr double kHessianStep = 1e-4;

}  // namespace

std::vector<std::shared_ptr<const Surrogate::Impl>> HyperparameterSigmaPoints(const Surrogate::Impl& im) {
  std::vector<double> lower, upper;
  const Problem pr = BuildProblem(im.data, &lower, &upper);
  const int dim = Dim(pr);
  std::vector<double> u;
  for (double l : im.hyper.length_scales) u.push_back(std::log(l));
  u.push_back(std::log(im.hyper.amplitude));
  if (pr.fit_noise) u.push_back(std::log(im.hyper.noise));
  // The Hessian of the negative log posterior at the MAP, from the analytic gradient.
  Eigen::MatrixXd hessian(dim, dim);
  std::vector<double> plus(dim), minus(dim);
  for (int j = 0; j < dim; ++j) {
    std::vector<double> up = u, down = u;
    up[j] += kHessianStep;
    down[j] -= kHessianStep;
    if (!std::isfinite(NegLogPosterior(pr, up.data(), plus.data())) ||
        !std::isfinite(NegLogPosterior(pr, down.data(), minus.data()))) {
      return {};
    }
    for (int i = 0; i < dim; ++i) hessian(i, j) = (plus[i] - minus[i]) / (2.0 * kHessianStep);
  }
  hessian = (0.5 * (hessian + hessian.transpose())).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(hessian);
  if (eigen.info() != Eigen::Success) return {};
  // The posterior is never wider than the widest prior: each curvature at least the smallest prior precision (a MAP
  // on a bound, or a direction the likelihood does not see, leaves only the prior's curvature; the likelihood's may
  // even be negative there).
  double min_precision = std::numeric_limits<double>::infinity();
  for (double sd : pr.prior_sd) min_precision = std::min(min_precision, 1.0 / (sd * sd));
  std::vector<std::shared_ptr<const Surrogate::Impl>> points;
  for (int j = 0; j < dim; ++j) {
    const double sd = kSigmaPointSds / std::sqrt(std::max(eigen.eigenvalues()(j), min_precision));
    for (double sign : {1.0, -1.0}) {
      std::vector<double> v = u;
      for (int i = 0; i < dim; ++i) v[i] = std::clamp(u[i] + sign * sd * eigen.eigenvectors()(i, j), lower[i], upper[i]);
      SurrogateHyperparameters h = FromLogs(pr, v.data());
      if (!pr.fit_noise) h.noise = im.hyper.noise;
      StatusOr<std::shared_ptr<Surrogate::Impl>> point = BuildPosterior(im.data, h, kNaN);
      if (!point.ok()) return {};
      points.push_back(std::move(point).value());
    }
  }
  return points;
}

StatusOr<double> SurrogateLogPosterior(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                       const SurrogateHyperparameters& hyper, const SurrogateOptions& options) {
  StatusOr<SurrogateData> prepared = PrepareData(terms, trials, options);
  if (!prepared.ok()) return prepared.status();
  const SurrogateData& data = *prepared;
  if (static_cast<int>(hyper.length_scales.size()) != data.k || !(hyper.amplitude > 0.0) || !(hyper.noise > 0.0)) {
    return InvalidArgumentError("surrogate: log posterior needs one length scale per factor and positive amplitude "
                                "and noise");
  }
  std::vector<double> lower, upper;
  Problem pr = BuildProblem(data, &lower, &upper);
  std::vector<double> u;
  for (double l : hyper.length_scales) u.push_back(std::log(l));
  u.push_back(std::log(hyper.amplitude));
  if (pr.fit_noise) u.push_back(std::log(hyper.noise));
  return -NegLogPosterior(pr, u.data(), nullptr);
}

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

  double value = 0.0;
  const SurrogateHyperparameters h = SearchMap(data, options, medians, &value);
  StatusOr<std::shared_ptr<Impl>> impl = BuildPosterior(std::move(data), h, value);
  if (!impl.ok()) return impl.status();
  (*impl)->marginal = h.amplitude > 0.0;
  return Surrogate(std::move(impl).value());
}

StatusOr<Surrogate> SurrogateInternal::FitKnownNoise(const KnownNoiseData& in, const SurrogateOptions& options,
                                                     const std::optional<SurrogateHyperparameters>& hyper) {
  if (in.terms.empty()) return InvalidArgumentError("surrogate: the trend needs at least one term");
  const int k = static_cast<int>(in.terms.front().powers.size());
  FIELDTUNE_RETURN_IF_ERROR(options.Validate(k));
  const int n = static_cast<int>(in.coded.size());
  const int p = static_cast<int>(in.terms.size());
  if (in.y.size() != in.coded.size() || in.variances.size() != in.coded.size()) {
    return InvalidArgumentError("surrogate: one working response and variance per setting");
  }
  if (n < p || (n == p && options.residual && !hyper)) {
    return InvalidArgumentError("surrogate: the working model needs residual degrees of freedom");
  }
  if (!(in.amplitude_median > 0.0) || !std::isfinite(in.amplitude_median)) {
    return InvalidArgumentError("surrogate: the amplitude's prior median must be finite and > 0");
  }
  SurrogateData d = SizedData(in.terms, options, k, n);
  for (int i = 0; i < n; ++i) {
    if (static_cast<int>(in.coded[i].size()) != k) return InvalidArgumentError("surrogate: a setting of the wrong size");
    if (!std::isfinite(in.y[i]) || !(in.variances[i] > 0.0) || !std::isfinite(in.variances[i])) {
      return InvalidArgumentError("surrogate: working responses must be finite and their variances finite and > 0");
    }
    const std::vector<double> row = ModelRow(in.terms, in.coded[i]);
    for (int c = 0; c < p; ++c) d.f(i, c) = row[c];
    for (int j = 0; j < k; ++j) d.x(i, j) = in.coded[i][j];
    d.y(i) = in.y[i];
    d.binomial(i) = in.variances[i];  // the known noise variance of each working response
    d.trials.push_back({in.coded[i], in.y[i], 0});
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(d.f);
  if (qr.rank() < p) return InvalidArgumentError("surrogate: the settings cannot estimate every term of the trend");
  SetLeverage(&d);
  d.residual_df = n - p;
  const double var_y = (d.y.array() - d.y.mean()).square().sum() / std::max(1, n - 1);
  d.variance_floor = kRelativeVarianceFloor * (var_y > 0.0 ? var_y : 1.0);
  d.residual_ms = d.residual_ms_floored = in.amplitude_median * in.amplitude_median;
  d.mean_binomial = d.binomial.mean();
  d.noise_rule = SurrogateData::NoiseRule::kResidual;  // nothing beyond the known variances: noise 0, not searched
  d.fixed_noise2 = 0.0;
  d.noise_df = in.noise_df;
  d.spacing = DesignSpacing(in.coded);

  SurrogateHyperparameters h;
  double value = kNaN;
  if (hyper) {
    if (static_cast<int>(hyper->length_scales.size()) != k || !(hyper->amplitude >= 0.0)) {
      return InvalidArgumentError("surrogate: hyperparameters need one length scale per factor and amplitude >= 0");
    }
    h = *hyper;
  } else {
    h.length_scales.assign(k, d.spacing);
    h.amplitude = in.amplitude_median;
    if (options.residual) h = SearchMap(d, options, h, &value);
    else h.amplitude = 0.0;
  }
  h.noise = 0.0;
  StatusOr<std::shared_ptr<Surrogate::Impl>> impl = BuildPosterior(std::move(d), h, value);
  if (!impl.ok()) return impl.status();
  // Given hyperparameters here are the logit surface's MAP of an earlier Laplace round (LogitPosterior::Build), so
  // their uncertainty belongs in the intervals as much as after a search.
  (*impl)->marginal = options.residual && h.amplitude > 0.0;
  return Surrogate(std::move(impl).value());
}

}  // namespace fieldtune
