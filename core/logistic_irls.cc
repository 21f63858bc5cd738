// Newton-Raphson (IRLS) for the logit link on a column subset of a row-major model matrix, with Eigen.
#include "core/logistic_irls.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace fieldtune {
namespace {

// R's logit_linkinv clamps eta at +-30 (mu stays within DBL_EPSILON of 0 and 1).
constexpr double kEtaClamp = 30.0;
// A column is aliased when its remaining squared norm (the Schur complement's diagonal) is below this fraction of
// its own: R's QR tolerance 1e-7 on the norm, squared.
constexpr double kAliasTolerance2 = 1e-14;
constexpr int kMaxHalvings = 30;
// A step may raise the deviance by this relative amount (rounding) before it is halved.
constexpr double kDevianceSlack = 1e-12;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRowMap = Eigen::Map<const RowMatrix>;

double XLogY(double x, double y) { return x > 0 ? x * std::log(y) : 0.0; }

// One pass: eta = X beta, mu, deviance.
struct State {
  Eigen::VectorXd eta, mu;
  double deviance = 0;
};

State Evaluate(const BinomialDesign& d, const ConstRowMap& x, const Eigen::VectorXd& beta_full) {
  State s;
  s.eta = x * beta_full;
  s.mu.resize(d.n);
  for (int i = 0; i < d.n; ++i) s.mu[i] = LogitInverse(s.eta[i]);
  std::vector<double> mu(s.mu.data(), s.mu.data() + d.n);
  s.deviance = BinomialDeviance(d, mu);
  return s;
}

// X'WX (all p columns, symmetric) and the score X'(s - n mu) at `state`.
void InformationAndScore(const BinomialDesign& d, const ConstRowMap& x, const State& state, Eigen::MatrixXd* h,
                         Eigen::VectorXd* g) {
  Eigen::VectorXd sqrt_w(d.n), r(d.n);
  for (int i = 0; i < d.n; ++i) {
    const double mu = state.mu[i];
    sqrt_w[i] = std::sqrt(d.attempts[i] * mu * (1.0 - mu));
    r[i] = d.successes[i] - d.attempts[i] * mu;
  }
  const RowMatrix xw = sqrt_w.asDiagonal() * x;
  h->setZero(d.p, d.p);
  h->selfadjointView<Eigen::Lower>().rankUpdate(xw.transpose());
  *h = h->selfadjointView<Eigen::Lower>();
  *g = x.transpose() * r;
}

// The columns of `requested` that are not linearly dependent on earlier kept ones, by a Cholesky that skips a column
// whose Schur complement diagonal is below kAliasTolerance2 of its own diagonal.
std::vector<int> KeptColumns(const Eigen::MatrixXd& h, const std::vector<int>& requested, std::vector<int>* aliased) {
  std::vector<int> kept;
  Eigen::MatrixXd l(requested.size(), requested.size());
  for (int j : requested) {
    const int r = static_cast<int>(kept.size());
    const double own = h(j, j);
    Eigen::VectorXd v(r);
    for (int a = 0; a < r; ++a) {
      double s = h(kept[a], j);
      for (int b = 0; b < a; ++b) s -= l(a, b) * v[b];
      v[a] = s / l(a, a);
    }
    const double remaining = own - v.squaredNorm();
    if (!(own > 0) || !(remaining > kAliasTolerance2 * own)) {
      aliased->push_back(j);
      continue;
    }
    for (int b = 0; b < r; ++b) l(r, b) = v[b];
    l(r, r) = std::sqrt(remaining);
    kept.push_back(j);
  }
  return kept;
}

Eigen::MatrixXd Sub(const Eigen::MatrixXd& h, const std::vector<int>& cols) {
  const int r = static_cast<int>(cols.size());
  Eigen::MatrixXd out(r, r);
  for (int a = 0; a < r; ++a)
    for (int b = 0; b < r; ++b) out(a, b) = h(cols[a], cols[b]);
  return out;
}

Eigen::VectorXd Sub(const Eigen::VectorXd& g, const std::vector<int>& cols) {
  Eigen::VectorXd out(cols.size());
  for (size_t a = 0; a < cols.size(); ++a) out[a] = g[cols[a]];
  return out;
}

// Solves h s = g for the symmetric positive (semi)definite h; LDLT when the Cholesky breaks down on rounding.
Eigen::VectorXd Solve(const Eigen::MatrixXd& h, const Eigen::VectorXd& g) {
  Eigen::LLT<Eigen::MatrixXd> llt(h);
  if (llt.info() == Eigen::Success) return llt.solve(g);
  return h.ldlt().solve(g);
}

}  // namespace

double LogitInverse(double eta) {
  const double e = std::clamp(eta, -kEtaClamp, kEtaClamp);
  return 1.0 / (1.0 + std::exp(-e));
}

double BinomialDeviance(const BinomialDesign& d, const std::vector<double>& mu) {
  double dev = 0;
  for (int i = 0; i < d.n; ++i) {
    const double s = d.successes[i], n = d.attempts[i], f = n - s;
    dev += XLogY(s, s / (n * mu[i])) + XLogY(f, f / (n * (1.0 - mu[i])));
  }
  return 2.0 * dev;
}

double PearsonChiSquared(const BinomialDesign& d, const std::vector<double>& mu) {
  double x2 = 0;
  for (int i = 0; i < d.n; ++i) {
    const double e = d.attempts[i] * mu[i];
    const double r = d.successes[i] - e;
    x2 += r * r / (e * (1.0 - mu[i]));
  }
  return x2;
}

IrlsFit FitLogistic(const BinomialDesign& d, const std::vector<int>& columns, const std::vector<double>& start_beta,
                    const IrlsOptions& options) {
  const ConstRowMap x(d.x.data(), d.n, d.p);
  IrlsFit fit;
  Eigen::VectorXd beta_full = Eigen::VectorXd::Zero(d.p);
  State state;
  if (start_beta.size() == columns.size()) {
    for (size_t a = 0; a < columns.size(); ++a) beta_full[columns[a]] = start_beta[a];
    state = Evaluate(d, x, beta_full);
  } else {
    // R's binomial initialisation: mu = (s + 0.5) / (n + 1), eta = logit(mu), and no beta yet; the first Newton
    // step from it is the weighted least squares of the working response on X.
    state.eta.resize(d.n);
    state.mu.resize(d.n);
    for (int i = 0; i < d.n; ++i) {
      const double m = (d.successes[i] + 0.5) / (d.attempts[i] + 1.0);
      state.mu[i] = m;
      state.eta[i] = std::log(m / (1.0 - m));
    }
    state.deviance = std::numeric_limits<double>::infinity();
  }
  const bool from_mustart = start_beta.size() != columns.size();

  Eigen::MatrixXd h;
  Eigen::VectorXd g;
  std::vector<int> kept;
  Eigen::VectorXd step;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    InformationAndScore(d, x, state, &h, &g);
    if (iter == 0) kept = KeptColumns(h, columns, &fit.aliased);
    const Eigen::MatrixXd hs = Sub(h, kept);
    Eigen::VectorXd gs = Sub(g, kept);
    if (iter == 0 && from_mustart) {
      // Working response z = eta + (s - n mu) / (n mu (1 - mu)): beta = (X'WX)^-1 X'W z = H^-1 (X'W eta + g).
      Eigen::VectorXd w_eta(d.n);
      for (int i = 0; i < d.n; ++i) w_eta[i] = d.attempts[i] * state.mu[i] * (1.0 - state.mu[i]) * state.eta[i];
      gs += Sub(Eigen::VectorXd(x.transpose() * w_eta), kept);
      const Eigen::VectorXd b = Solve(hs, gs);
      beta_full.setZero();
      for (size_t a = 0; a < kept.size(); ++a) beta_full[kept[a]] = b[a];
      state = Evaluate(d, x, beta_full);
      fit.iterations = 1;
      continue;
    }
    step = Solve(hs, gs);
    const double decrement = gs.dot(step);
    const bool converged = decrement < options.tolerance * (std::fabs(state.deviance) + 0.1);
    // Step halving while the deviance rises (never needed near the optimum; the converged step is always taken).
    double t = 1.0;
    bool accepted = false;
    Eigen::VectorXd trial;
    State next;
    for (int half = 0; half <= kMaxHalvings && !accepted; ++half, t *= 0.5) {
      trial = beta_full;
      for (size_t a = 0; a < kept.size(); ++a) trial[kept[a]] += t * step[a];
      next = Evaluate(d, x, trial);
      accepted = converged || (std::isfinite(next.deviance) &&
                               next.deviance <= state.deviance + kDevianceSlack * (std::fabs(state.deviance) + 0.1));
    }
    ++fit.iterations;
    if (!accepted) break;  // no step lowers the deviance: as far as rounding lets it go
    beta_full = std::move(trial);
    state = std::move(next);
    if (converged) {
      fit.converged = true;
      break;
    }
  }
  if (kept.empty()) {  // max_iterations < 1: the columns are still classified
    InformationAndScore(d, x, state, &h, &g);
    kept = KeptColumns(h, columns, &fit.aliased);
  }

  fit.columns = kept;
  const int r = static_cast<int>(kept.size());
  fit.beta.resize(r);
  for (int a = 0; a < r; ++a) fit.beta[a] = beta_full[kept[a]];
  fit.last_step.assign(r, 0.0);
  for (int a = 0; a < r && step.size() == r; ++a) fit.last_step[a] = step[a];
  fit.eta.assign(state.eta.data(), state.eta.data() + d.n);
  fit.mu.assign(state.mu.data(), state.mu.data() + d.n);
  fit.deviance = state.deviance;
  if (options.covariance) {
    InformationAndScore(d, x, state, &h, &g);
    const Eigen::MatrixXd hs = Sub(h, kept);
    Eigen::MatrixXd inv;
    Eigen::LLT<Eigen::MatrixXd> llt(hs);
    if (llt.info() == Eigen::Success) {
      inv = llt.solve(Eigen::MatrixXd::Identity(r, r));
    } else {
      inv = hs.ldlt().solve(Eigen::MatrixXd::Identity(r, r));
    }
    fit.cov_unscaled.resize(static_cast<size_t>(r) * r);
    for (int a = 0; a < r; ++a)
      for (int b = 0; b < r; ++b) fit.cov_unscaled[static_cast<size_t>(a) * r + b] = inv(a, b);
  }
  return fit;
}

}  // namespace fieldtune
