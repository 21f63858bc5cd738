// The binomial (logit) surface as a surrogate (core/surrogate.h, Surrogate::FromBinomial): a Gaussian process on the
// logit scale whose trend is the GLM's polynomial, fitted by a Laplace approximation - Newton (IRLS) on the latent
// logits with the working responses and dispersion-scaled working variances handed to the known-noise kriging of
// core/surrogate_internal.h, alternated with the MAP of its hyperparameters - and its answers on the rate scale by
// the delta method.
#include "core/logit_posterior.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/distributions.h"
#include "core/logistic_irls.h"
#include "core/surrogate_internal.h"

namespace fieldtune {
namespace {

// Newton's steps to the Laplace mode at fixed hyperparameters end when no latent logit moves more than this: far
// below the 1e-6 relative the R reference tests hold the GLM's rates and CIs to, and well above the rounding of a
// logit (|eta| <= 30, R's clamp).
constexpr double kModeTolerance = 1e-10;
// The posterior of the logits is log-concave (binomial log likelihood concave in eta, Gaussian prior), and Newton
// starts at the GLM's fit, the mode without a residual: a handful of steps reach the mode. The cap only ends a
// separated fit whose logits drift towards the clamp (the GLM reports separation itself).
constexpr int kMaxNewtonSteps = 50;
// Rounds of (MAP hyperparameters on the working model at the current mode, Newton to the mode at them): the
// hyperparameters see the mode only through the working responses and variances, which barely move once near it.
// The rounds stop when no hyperparameter's log moves more than kHyperTolerance (0.1 %, invisible in any prediction)
// or after kMaxRounds.
constexpr int kMaxRounds = 10;
constexpr double kHyperTolerance = 1e-3;
// The amplitude's prior median is at least this fraction of the mean working variance: an exact fit has a residual
// mean square of 0, but a log-normal prior needs a positive median (core/surrogate.cc's kRelativeVarianceFloor).
constexpr double kRelativeAmplitudeFloor = 1e-6;

// The working response z = eta + (p - mu) / (mu (1 - mu)) and its variance dispersion / (n mu (1 - mu)) of every
// trial at the logits `eta` (one Newton step of the binomial log likelihood as a Gaussian observation).
void Working(const std::vector<double>& p, const std::vector<int>& n, const std::vector<double>& eta,
             double dispersion, KnownNoiseData* data) {
  for (size_t i = 0; i < p.size(); ++i) {
    const double mu = LogitInverse(eta[i]);
    const double w = mu * (1.0 - mu);
    data->y[i] = std::clamp(eta[i], -30.0, 30.0) + (p[i] - mu) / w;
    data->variances[i] = dispersion / (n[i] * w);
  }
}

double MaxLogChange(const SurrogateHyperparameters& a, const SurrogateHyperparameters& b) {
  double d = std::abs(std::log(a.amplitude) - std::log(b.amplitude));
  for (size_t j = 0; j < a.length_scales.size(); ++j) {
    d = std::max(d, std::abs(std::log(a.length_scales[j]) - std::log(b.length_scales[j])));
  }
  return d;
}

}  // namespace

StatusOr<LogitPosterior> LogitPosterior::Build(const BinomialModel& model, const std::vector<SurrogateTrial>& trials,
                                               const SurrogateOptions& options) {
  const size_t p = model.terms.size();
  if (p == 0 || model.beta.size() != p) {
    return InvalidArgumentError("surrogate: the binomial model has no terms or inconsistent coefficients");
  }
  FIELDTUNE_RETURN_IF_ERROR(options.Validate(static_cast<int>(model.factors.size())));
  if (!std::isfinite(model.dispersion) || !(model.dispersion > 0.0) || (model.quasi && model.df_residual < 1)) {
    return InvalidArgumentError("surrogate: the binomial model has no dispersion estimate (no residual df)");
  }
  std::vector<int> attempts;
  std::vector<double> rate;
  KnownNoiseData data;
  data.terms = model.terms;
  data.noise_df = model.df_residual;
  for (const SurrogateTrial& t : trials) {
    if (t.coded.size() != model.factors.size()) return InvalidArgumentError("surrogate: a trial has the wrong settings");
    if (t.attempts <= 0) return InvalidArgumentError("surrogate: the binomial surface needs every trial's attempts");
    if (!std::isfinite(t.y)) return InvalidArgumentError("surrogate: a trial has a non-finite value");
    attempts.push_back(t.attempts);
    rate.push_back(std::clamp(t.y / options.proportion_scale, 0.0, 1.0));
    data.coded.push_back(t.coded);
  }
  if (attempts.empty()) return InvalidArgumentError("surrogate: the binomial surface needs trials");
  const size_t n = trials.size();
  data.y.resize(n);
  data.variances.resize(n);

  // The GLM's logits at the trials: the mode without a residual process, and Newton's start.
  std::vector<double> eta(n);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double> row = ModelRow(model.terms, trials[i].coded);
    eta[i] = 0.0;
    for (size_t c = 0; c < p; ++c) eta[i] += row[c] * model.beta[c];
  }
  Working(rate, attempts, eta, model.dispersion, &data);
  // The amplitude's prior median (core/surrogate.h): the polynomial's residual mean square on the working scale, the
  // GLM's working residuals z - eta, what the polynomial misses where the design went. Without residual df there is
  // nothing to measure a residual by: amplitude 0, the GLM itself.
  const bool residual = options.residual && n > p;
  double mean_variance = 0.0, ss = 0.0;
  for (size_t i = 0; i < n; ++i) {
    ss += (data.y[i] - eta[i]) * (data.y[i] - eta[i]);
    mean_variance += data.variances[i] / static_cast<double>(n);
  }
  data.amplitude_median =
      std::sqrt(std::max(n > p ? ss / static_cast<double>(n - p) : 0.0, kRelativeAmplitudeFloor * mean_variance));

  SurrogateOptions latent_options = options;
  latent_options.warm_start.reset();
  latent_options.residual = residual;
  std::optional<SurrogateHyperparameters> fixed;
  if (!residual) fixed = SurrogateHyperparameters{std::vector<double>(model.factors.size(), 1.0), 0.0, 0.0};
  std::optional<SurrogateHyperparameters> previous;
  int iterations = 0;
  bool converged = false;
  std::optional<Surrogate> latent;
  for (int round = 0; round < kMaxRounds; ++round) {
    // The hyperparameters at the current mode (MAP, warm-started from the previous round; the first round from
    // options.warm_start, an earlier fit of this study's logit surface, when given), then Newton to the mode.
    if (residual) latent_options.warm_start = round == 0 ? options.warm_start : previous;
    StatusOr<Surrogate> gp = SurrogateInternal::FitKnownNoise(data, latent_options, fixed);
    if (!gp.ok()) return gp.status();
    const SurrogateHyperparameters h = gp->hyperparameters();
    converged = false;
    for (int step = 0; step < kMaxNewtonSteps; ++step) {
      const std::vector<double> next = SurrogateInternal::FittedAtTrials(*gp);
      double change = 0.0;
      for (size_t i = 0; i < n; ++i) change = std::max(change, std::abs(next[i] - eta[i]));
      eta = next;
      ++iterations;
      Working(rate, attempts, eta, model.dispersion, &data);
      gp = SurrogateInternal::FitKnownNoise(data, latent_options, h);
      if (!gp.ok()) return gp.status();
      if (change < kModeTolerance) {
        converged = true;
        break;
      }
    }
    latent = std::move(gp).value();
    if (!residual || (previous && MaxLogChange(*previous, h) < kHyperTolerance)) break;
    previous = h;
  }

  LogitPosterior out(std::move(*latent));
  out.trials_ = trials;
  out.scale_ = options.proportion_scale;
  out.dispersion_ = model.dispersion;
  out.df_residual_ = model.df_residual;
  out.typical_attempts_ = TypicalAttempts(trials);
  const double upper = 0.5 + 0.5 * options.confidence;
  out.quantile_ = model.quasi ? TQuantile(upper, model.df_residual) : NormalQuantile(upper);
  out.hyper_ = out.latent_.hyperparameters();
  out.hyper_.noise = std::sqrt(model.dispersion);
  out.iterations_ = iterations;
  out.converged_ = converged;
  return out;
}

double LogitPosterior::Rate(double eta) const { return scale_ * LogitInverse(eta); }

double LogitPosterior::Slope(double eta) const {
  const double mu = LogitInverse(eta);
  return scale_ * mu * (1.0 - mu);
}

double LogitPosterior::Mean(const std::vector<double>& coded) const { return Rate(latent_.Mean(coded)); }

double LogitPosterior::ExpectedRate(const std::vector<double>& coded) const {
  double eta = 0.0, sd_eta = 0.0;
  latent_.MeanSd(coded, &eta, &sd_eta);
  constexpr double kPi = 3.14159265358979323846;
  return Rate(eta / std::sqrt(1.0 + kPi * sd_eta * sd_eta / 8.0));
}

void LogitPosterior::MeanSd(const std::vector<double>& coded, double* mean, double* sd) const {
  double eta = 0.0, sd_eta = 0.0;
  latent_.MeanSd(coded, &eta, &sd_eta);
  *mean = Rate(eta);
  *sd = Slope(eta) * sd_eta;
}

double LogitPosterior::RunVarianceAtMean(double mean) const {
  const double mu = std::clamp(mean / scale_, 0.0, 1.0);
  return dispersion_ * scale_ * scale_ * mu * (1.0 - mu) / std::max(1, typical_attempts_);
}

SurrogatePrediction LogitPosterior::Predict(const std::vector<double>& coded, int m, int attempts) const {
  const SurrogatePrediction latent = latent_.Predict(coded, 1, 0);
  SurrogatePrediction out;
  out.m = m;
  const double eta = latent.mean, se_eta = latent.se;
  const double mu = LogitInverse(eta), slope = scale_ * mu * (1.0 - mu);
  const int n = attempts > 0 ? attempts : typical_attempts_;
  // One run of n attempts has variance dispersion / (n mu (1 - mu)) on the logit scale (the GLM's weight).
  const double se_eta_pred = std::sqrt(se_eta * se_eta + dispersion_ / (m * n * mu * (1.0 - mu)));
  out.mean = scale_ * mu;
  out.se = slope * se_eta;
  out.se_pred = slope * se_eta_pred;
  out.leverage = latent.leverage;
  const double q = quantile_;
  out.ci_low = Rate(eta - q * se_eta);
  out.ci_high = Rate(eta + q * se_eta);
  out.pi_low = Rate(eta - q * se_eta_pred);
  out.pi_high = Rate(eta + q * se_eta_pred);
  return out;
}

LogitPosterior LogitPosterior::Believe(const std::vector<double>& coded) const {
  const double eta = latent_.Mean(coded);
  const double mu = LogitInverse(eta);
  LogitPosterior out(SurrogateInternal::BelieveWithVariance(
      latent_, coded, dispersion_ / (std::max(1, typical_attempts_) * mu * (1.0 - mu))));
  out.trials_ = trials_;
  out.trials_.push_back({coded, scale_ * mu, typical_attempts_});
  out.hyper_ = hyper_;
  out.dispersion_ = dispersion_;
  out.scale_ = scale_;
  out.quantile_ = quantile_;
  out.df_residual_ = df_residual_;
  out.typical_attempts_ = typical_attempts_;
  out.iterations_ = iterations_;
  out.converged_ = converged_;
  return out;
}

}  // namespace fieldtune
