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
// A drop-one refit's quasi-Newton steps keep the BFGS-updated matrix while they shrink the decrease this much.
constexpr double kQuasiNewtonGain = 0.3;
// A drop-one refit whose decrement shrank at least this much in its last step is finished by the step's predicted
// decrease (when the next one, predicted by the same contraction, is below the tolerance).
constexpr double kExtrapolateContraction = 0.05;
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
                    const IrlsOptions& options) {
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
  Eigen::VectorXd step, last_step, last_score;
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
    // Quasi-Newton steps (BFGS updates of the last X'WX, O(p^2)) while they shrink the decrement fast enough, a new
    // X'WX (O(n p^2)) where they do not and for the step that converges (so convergence is judged on the exact
    // decrement, as a Newton step); the covariance is X'WX after that step.
    const Eigen::VectorXd gs = Sub(Score(d, x, state), kept);
    if (!fresh && last_step.size() > 0) {
      const Eigen::VectorXd yv = last_score - gs;
      const double ys = yv.dot(last_step);
      const Eigen::VectorXd hsv = hs * last_step;
      const double shs = last_step.dot(hsv);
      if (ys > 0 && shs > 0) {
        hs += yv * yv.transpose() / ys - hsv * hsv.transpose() / shs;
        llt.compute(hs);
      }
    }
    step = solve(gs);
    double decrement = gs.dot(step);
    const double tolerance = options.tolerance * (std::fabs(state.deviance) + 0.1);
    if (!fresh && (decrement < tolerance || !(decrement < kQuasiNewtonGain * previous_decrement))) {
      refresh();
      step = solve(gs);
      decrement = gs.dot(step);
    }
    const bool converged = decrement < tolerance;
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
    last_step = Sub(Eigen::VectorXd(trial - beta_full), kept);
    last_score = gs;
    previous_decrement = decrement;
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

std::vector<double> DropOneDeviances(const BinomialDesign& d, const IrlsFit& full, const std::vector<int>& drop,
                                     const IrlsOptions& options) {
  const ConstRowMap x(d.x.data(), d.n, d.p);
  const int r = static_cast<int>(full.columns.size());
  const int m = static_cast<int>(drop.size());
  const Eigen::Map<const Eigen::MatrixXd> information(full.information.data(), r, r);
  const Eigen::Map<const Eigen::MatrixXd> cov(full.cov_unscaled.data(), r, r);
  // The saturated log-likelihood: D = 2 (l_sat - l), l = sum s log mu + (n - s) log(1 - mu).
  double l_sat = 0;
  for (int i = 0; i < d.n; ++i) {
    const double s = d.successes[i], f = d.attempts[i] - s;
    l_sat += XLogY(s, s / d.attempts[i]) + XLogY(f, f / d.attempts[i]);
  }

  struct Model {
    std::vector<int> kept;  // X columns
    std::vector<int> pos;   // their positions in full.columns
    Eigen::VectorXd beta, beta_old, step, g_old;
    Eigen::MatrixXd h;
    Eigen::LLT<Eigen::MatrixXd> llt;
    bool fresh = false;     // h computed at beta
    bool active = true;
    bool halving = false;
    double t = 1.0, deviance = 0, deviance_old = std::numeric_limits<double>::infinity();
    double previous_decrement = std::numeric_limits<double>::infinity();
  };
  std::vector<Model> models(m);
  for (int j = 0; j < m; ++j) {
    Model& mj = models[j];
    const int dj = drop[j];
    for (int a = 0; a < r; ++a) {
      if (a == dj) continue;
      mj.kept.push_back(full.columns[a]);
      mj.pos.push_back(a);
    }
    const int q = r - 1;
    mj.beta.resize(q);
    mj.h.resize(q, q);
    for (int a = 0; a < q; ++a) {
      mj.beta[a] = full.beta[mj.pos[a]] - cov(mj.pos[a], dj) / cov(dj, dj) * full.beta[dj];
      for (int b = 0; b < q; ++b) mj.h(a, b) = information(mj.pos[a], mj.pos[b]);
    }
    mj.llt.compute(mj.h);
  }

  // Buffers allocated once (a fresh n x m matrix per pass costs page faults comparable to the arithmetic).
  Eigen::MatrixXd b_active(d.p, m), eta(d.n, m), res(d.n, m), g_all(d.p, m);
  Eigen::ArrayXd e(d.n), ex(d.n), log_mu(d.n);
  const auto succ = Eigen::Map<const Eigen::ArrayXd>(d.successes.data(), d.n);
  const auto att = Eigen::Map<const Eigen::ArrayXd>(d.attempts.data(), d.n);
  std::vector<int> active;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    active.clear();
    for (int j = 0; j < m; ++j)
      if (models[j].active) active.push_back(j);
    if (active.empty()) break;
    const int ma = static_cast<int>(active.size());
    b_active.leftCols(ma).setZero();
    for (int c = 0; c < ma; ++c) {
      const Model& mj = models[active[c]];
      for (size_t a = 0; a < mj.kept.size(); ++a) b_active(mj.kept[a], c) = mj.beta[a];
    }
    eta.leftCols(ma).noalias() = x * b_active.leftCols(ma);  // n x ma: one pass over X for every model
    for (int c = 0; c < ma; ++c) {
      // Vectorised: mu = 1 / (1 + e^-eta), log mu = -log(1 + e^-eta), log(1 - mu) = log mu - eta (Eigen's log;
      // log1p is scalar libm).
      e = eta.col(c).array().max(-kEtaClamp).min(kEtaClamp);
      ex = (-e).exp();
      log_mu = -(1.0 + ex).log();
      const double l = (succ * log_mu + (att - succ) * (log_mu - e)).sum();
      eta.col(c).array() = 1.0 / (1.0 + ex);  // mu, kept for a new X'WX
      res.col(c).array() = succ - att * eta.col(c).array();
      models[active[c]].deviance = 2.0 * (l_sat - l);
    }
    g_all.leftCols(ma).noalias() = x.transpose() * res.leftCols(ma);  // p x ma: the second pass
    for (int c = 0; c < ma; ++c) {
      Model& mj = models[active[c]];
      const double slack = kDevianceSlack * (std::fabs(mj.deviance_old) + 0.1);
      if (std::isfinite(mj.deviance_old) && !(mj.deviance <= mj.deviance_old + slack)) {
        // The step raised the deviance: halve it (the next pass evaluates the shorter step).
        mj.t *= 0.5;
        if (mj.t < std::ldexp(1.0, -kMaxHalvings)) {
          mj.deviance = mj.deviance_old;
          mj.active = false;
          continue;
        }
        mj.beta = mj.beta_old + mj.t * mj.step;
        mj.fresh = false;
        continue;
      }
      Eigen::VectorXd g(mj.kept.size());
      for (size_t a = 0; a < mj.kept.size(); ++a) g[a] = g_all(mj.kept[a], c);
      if (mj.step.size() > 0 && !mj.fresh) {
        // BFGS update of the stale X'WX with the last step s and the score change y (y's > 0: -l is convex), so the
        // chord steps become quasi-Newton steps at O(p^2) instead of a new X'WX.
        const Eigen::VectorXd sv = mj.t * mj.step;
        const Eigen::VectorXd yv = mj.g_old - g;
        const double ys = yv.dot(sv);
        const Eigen::VectorXd hsv = mj.h * sv;
        const double shs = sv.dot(hsv);
        if (ys > 0 && shs > 0) {
          mj.h += yv * yv.transpose() / ys - hsv * hsv.transpose() / shs;
          mj.llt.compute(mj.h);
        }
      }
      Eigen::VectorXd step = mj.llt.solve(g);
      double decrement = g.dot(step);
      const double tolerance = options.tolerance * (std::fabs(mj.deviance) + 0.1);
      if (!mj.fresh && !(decrement < tolerance || decrement < kQuasiNewtonGain * mj.previous_decrement)) {
        // Chord steps converge slowly for this model: its own X'WX at its current estimate.
        State state;
        state.mu = eta.col(c);
        const Eigen::MatrixXd h = Information(d, x, state);
        mj.h = Sub(h, mj.kept);
        mj.llt.compute(mj.h);
        step = mj.llt.solve(g);
        decrement = g.dot(step);
        mj.fresh = true;
      }
      if (decrement < tolerance) {
        mj.active = false;  // converged: the remaining decrease is below the tolerance
        continue;
      }
      // Converging fast: the step's decrease is the quadratic model's g'H^-1 g up to the next step's, which the
      // observed contraction (decrement / previous decrement, superlinear here) puts below the tolerance. The
      // deviance after the step is then known without a pass to evaluate it.
      const double contraction = decrement / mj.previous_decrement;
      if (std::isfinite(mj.previous_decrement) && contraction < kExtrapolateContraction &&
          contraction * decrement < tolerance) {
        mj.deviance -= decrement;
        mj.active = false;
        continue;
      }
      mj.previous_decrement = decrement;
      mj.g_old = g;
      mj.beta_old = mj.beta;
      mj.deviance_old = mj.deviance;
      mj.step = step;
      mj.t = 1.0;
      mj.beta += step;
      mj.fresh = false;
    }
  }
  std::vector<double> out(m);
  for (int j = 0; j < m; ++j) out[j] = models[j].deviance;
  return out;
}

}  // namespace fieldtune
