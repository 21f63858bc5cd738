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
// A chord step (with a stale information matrix) is kept while it shrinks the predicted decrease by this factor.
constexpr double kChordGain = 1e-2;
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

// Rows per block of the X'WX accumulation: a block of weighted rows stays in cache (no n x p temporary).
constexpr int kBlockRows = 256;

// The score X'(s - n mu) at `state`.
Eigen::VectorXd Score(const BinomialDesign& d, const ConstRowMap& x, const State& state) {
  Eigen::VectorXd r(d.n);
  for (int i = 0; i < d.n; ++i) r[i] = d.successes[i] - d.attempts[i] * state.mu[i];
  return x.transpose() * r;
}

// X'WX over all p columns (symmetric, full) at `state`, W = n mu (1 - mu).
Eigen::MatrixXd Information(const BinomialDesign& d, const ConstRowMap& x, const State& state) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(d.p, d.p);
  RowMatrix block(kBlockRows, d.p);
  for (int start = 0; start < d.n; start += kBlockRows) {
    const int rows = std::min(kBlockRows, d.n - start);
    for (int i = 0; i < rows; ++i) {
      const double mu = state.mu[start + i];
      block.row(i) = std::sqrt(d.attempts[start + i] * mu * (1.0 - mu)) * x.row(start + i);
    }
    h.selfadjointView<Eigen::Lower>().rankUpdate(block.topRows(rows).transpose());
  }
  return h.selfadjointView<Eigen::Lower>();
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
                    const IrlsOptions& options, const std::vector<double>& start_information) {
  const ConstRowMap x(d.x.data(), d.n, d.p);
  IrlsFit fit;
  Eigen::VectorXd beta_full = Eigen::VectorXd::Zero(d.p);
  const bool from_mustart = start_beta.size() != columns.size();
  State state;
  if (!from_mustart) {
    for (size_t a = 0; a < columns.size(); ++a) beta_full[columns[a]] = start_beta[a];
    state = Evaluate(d, x, beta_full);
  } else {
    // R's binomial initialisation: mu = (s + 0.5) / (n + 1), eta = logit(mu), and no beta yet; the first step from
    // it is the weighted least squares of the working response on X.
    state.eta.resize(d.n);
    state.mu.resize(d.n);
    for (int i = 0; i < d.n; ++i) {
      const double m = (d.successes[i] + 0.5) / (d.attempts[i] + 1.0);
      state.mu[i] = m;
      state.eta[i] = std::log(m / (1.0 - m));
    }
    state.deviance = std::numeric_limits<double>::infinity();
  }

  // The information matrix over `kept` and its factor; `fresh` when it was computed at the current estimate.
  std::vector<int> kept;
  Eigen::MatrixXd hs;
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool fresh = false;
  auto refresh = [&] {
    const Eigen::MatrixXd h = Information(d, x, state);
    if (kept.empty()) kept = KeptColumns(h, columns, &fit.aliased);
    hs = Sub(h, kept);
    llt.compute(hs);
    fresh = true;
  };
  auto solve = [&](const Eigen::VectorXd& g) -> Eigen::VectorXd {
    if (llt.info() == Eigen::Success) return llt.solve(g);
    return hs.ldlt().solve(g);
  };
  const int r0 = static_cast<int>(columns.size());
  if (!from_mustart && start_information.size() == static_cast<size_t>(r0) * r0) {
    // A caller's information matrix (e.g. the full model's, for a model without one term): the columns are known to
    // be estimable and the first steps are chord steps with it.
    kept = columns;
    hs = Eigen::Map<const Eigen::MatrixXd>(start_information.data(), r0, r0);
    llt.compute(hs);
  }

  Eigen::VectorXd step;
  double previous_decrement = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    if (iter == 0 && from_mustart) {
      refresh();
      // Working response z = eta + (s - n mu) / (n mu (1 - mu)): beta = (X'WX)^-1 X'W z = H^-1 (X'W eta + g).
      Eigen::VectorXd wz(d.n);
      for (int i = 0; i < d.n; ++i) {
        const double mu = state.mu[i];
        wz[i] = d.attempts[i] * mu * (1.0 - mu) * state.eta[i] + (d.successes[i] - d.attempts[i] * mu);
      }
      const Eigen::VectorXd b = solve(Sub(Eigen::VectorXd(x.transpose() * wz), kept));
      beta_full.setZero();
      for (size_t a = 0; a < kept.size(); ++a) beta_full[kept[a]] = b[a];
      state = Evaluate(d, x, beta_full);
      fresh = false;
      fit.iterations = 1;
      continue;
    }
    if (kept.empty()) refresh();
    const Eigen::VectorXd gs = Sub(Score(d, x, state), kept);
    step = solve(gs);
    double decrement = gs.dot(step);
    bool converged = decrement < options.tolerance * (std::fabs(state.deviance) + 0.1);
    // A stale information matrix is kept while it still shrinks the decrement quickly (a chord step costs two passes
    // over the data, a new matrix about p/2 passes); otherwise it is recomputed here for a Newton step.
    if (!fresh && !(options.chord_steps && (converged || decrement < kChordGain * previous_decrement))) {
      refresh();
      step = solve(gs);
      decrement = gs.dot(step);
      converged = decrement < options.tolerance * (std::fabs(state.deviance) + 0.1);
    }
    previous_decrement = decrement;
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
    fresh = false;
    if (converged) {
      fit.converged = true;
      break;
    }
  }
  if (kept.empty()) refresh();  // max_iterations < 1: the columns are still classified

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
    if (!fresh) refresh();
    const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(r, r);
    const Eigen::MatrixXd inv = llt.info() == Eigen::Success ? Eigen::MatrixXd(llt.solve(identity))
                                                             : Eigen::MatrixXd(hs.ldlt().solve(identity));
    fit.cov_unscaled.resize(static_cast<size_t>(r) * r);
    fit.information.resize(static_cast<size_t>(r) * r);
    for (int a = 0; a < r; ++a) {
      for (int b = 0; b < r; ++b) {
        fit.cov_unscaled[static_cast<size_t>(a) * r + b] = inv(a, b);
        fit.information[static_cast<size_t>(a) * r + b] = hs(a, b);
      }
    }
  }
  return fit;
}

}  // namespace fieldtune
