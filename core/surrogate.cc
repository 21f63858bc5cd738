// Universal kriging with a Matérn-5/2 residual: the posterior (Cholesky of the trial covariance) and predictions.
// The MAP search of the hyperparameters is in core/surrogate_map.cc.
#include "core/surrogate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/distributions.h"
#include "core/point_class.h"
#include "core/surrogate_impl.h"

namespace fieldtune {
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
  SurrogateData d;
  d.terms = terms;
  d.trials = trials;
  d.options = options;
  d.k = k;
  d.f.resize(n, p);
  d.x.resize(n, k);
  d.y.resize(n);
  d.binomial.resize(n);
  std::vector<int> attempts;
  for (int i = 0; i < n; ++i) {
    const std::vector<double> row = ModelRow(terms, trials[i].coded);
    for (int c = 0; c < p; ++c) d.f(i, c) = row[c];
    for (int j = 0; j < k; ++j) d.x(i, j) = trials[i].coded[j];
    d.y(i) = trials[i].y;
    d.binomial(i) = BinomialVariance(trials[i].y, trials[i].attempts, options.proportion_scale);
    if (trials[i].attempts > 0) attempts.push_back(trials[i].attempts);
  }
  d.typical_attempts = attempts.empty() ? 0 : static_cast<int>(std::lround(Median({attempts.begin(), attempts.end()})));

  // Ordinary least squares: leverage, residual mean square (the scale of the priors and of the noise without
  // replicates).
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(d.f);
  if (qr.rank() < p) return InvalidArgumentError("surrogate: the trials cannot estimate every term of the trend");
  d.ftf_inv = (d.f.transpose() * d.f).ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::VectorXd beta = qr.solve(d.y);
  const double sse = (d.y - d.f * beta).squaredNorm();
  d.residual_df = n - p;
  const double mean_y = d.y.mean();
  const double var_y = (d.y.array() - mean_y).square().sum() / std::max(1, n - 1);
  d.variance_floor = kRelativeVarianceFloor * (var_y > 0.0 ? var_y : 1.0);
  d.residual_ms = sse / d.residual_df;
  d.mean_binomial = d.binomial.mean();
  d.max_leverage = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd fi = d.f.row(i).transpose();
    d.max_leverage = std::max(d.max_leverage, fi.dot(d.ftf_inv * fi));
  }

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

SurrogatePrediction Surrogate::Predict(const std::vector<double>& coded, int m, int attempts) const {
  SurrogatePrediction out;
  out.m = m;
  Eigen::VectorXd f;
  out.mean = impl_->Mean(coded.data());
  const double var = impl_->Variance(coded, &f);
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

double Surrogate::Mean(const std::vector<double>& coded) const { return impl_->Mean(coded.data()); }

void Surrogate::MeanSd(const std::vector<double>& coded, double* mean, double* sd) const {
  const Impl& im = *impl_;
  const std::vector<double> row = ModelRow(im.data.terms, coded);
  Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(row.data(), static_cast<Eigen::Index>(row.size()));
  *mean = f.dot(im.beta);
  double v = 0.0;
  if (im.hyper.amplitude > 0.0) {
    const Eigen::VectorXd kv = CrossCovariance(im.data, im.hyper, coded.data(), im.data.x);
    *mean += kv.dot(im.weights);
    const Eigen::VectorXd w = im.llt.matrixL().solve(kv);
    v = im.hyper.amplitude * im.hyper.amplitude - w.squaredNorm();
    f.noalias() -= im.g.transpose() * w;
  }
  const Eigen::VectorXd z = im.a_llt.matrixL().solve(f);
  *sd = std::sqrt(std::max(0.0, v + z.squaredNorm()));
}

std::vector<double> Surrogate::Sd(const std::vector<std::vector<double>>& coded, std::vector<double>* means) const {
  const SurrogateData& d = impl_->data;
  const Eigen::Index m = static_cast<Eigen::Index>(coded.size());
  const Eigen::Index p = static_cast<Eigen::Index>(d.terms.size());
  Eigen::MatrixXd fs(p, m);
  for (Eigen::Index c = 0; c < m; ++c) {
    const std::vector<double> row = ModelRow(d.terms, coded[c]);
    for (Eigen::Index r = 0; r < p; ++r) fs(r, c) = row[r];
  }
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

Surrogate Surrogate::Believe(const std::vector<double>& coded) const {
  // The data with one more row, observed at the posterior mean; everything else (noise rule and df, spacing,
  // leverage reference, priors) is kept: a fantasy is not new evidence about any of them.
  SurrogateData d = impl_->data;
  const double y = Mean(coded);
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
  d.binomial(n) = BinomialVariance(y, d.typical_attempts, d.options.proportion_scale);
  StatusOr<std::shared_ptr<Impl>> impl = BuildPosterior(std::move(d), impl_->hyper, impl_->log_posterior);
  if (!impl.ok()) return *this;
  return Surrogate(std::move(impl).value());
}

const SurrogateHyperparameters& Surrogate::hyperparameters() const { return impl_->hyper; }
double Surrogate::quantile() const { return impl_->quantile; }
int Surrogate::noise_df() const { return impl_->data.noise_df; }
double Surrogate::log_posterior() const { return impl_->log_posterior; }
double Surrogate::design_spacing() const { return impl_->data.spacing; }
double Surrogate::max_leverage() const { return impl_->data.max_leverage; }
const std::vector<SurrogateTrial>& Surrogate::trials() const { return impl_->data.trials; }
int Surrogate::k() const { return impl_->data.k; }

}  // namespace fieldtune
