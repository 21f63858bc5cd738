// Householder QR with limited pivoting on the columns of a FitState's triangular factor.
#include "core/least_squares.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace fieldtune {

LeastSquaresFit FitColumns(const FitState& state, const std::vector<int>& columns,
                           const std::vector<int>& leading_sizes, std::vector<LeadingFit>* leading,
                           FitOutputs outputs) {
  const int p = state.num_columns();
  const int q = p + 1;
  const int s = static_cast<int>(columns.size());
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> f(state.factor().data(), q, q);
  // A = R(:, columns), b = z: X = Q R, so the QR of A is the QR of X restricted to `columns`.
  Eigen::MatrixXd a(p, s);
  for (int j = 0; j < s; ++j) a.col(j) = f.block(0, columns[j], p, 1);
  Eigen::VectorXd b = f.block(0, p, p, 1);
  const double rss_outside = f(p, p) * f(p, p);

  Eigen::VectorXd reflector(p);
  LeastSquaresFit out;
  std::vector<int> kept_local;
  kept_local.reserve(s);
  out.columns.reserve(s);
  int k = 0;  // current rank = next pivot row
  // The leading fits of `done` columns: the rank so far and the residual as the fit of those columns alone ends.
  size_t next_leading = 0;
  if (leading != nullptr) leading->clear();
  auto record_leading = [&](int done) {
    if (leading == nullptr) return;
    for (; next_leading < leading_sizes.size() && leading_sizes[next_leading] <= done; ++next_leading) {
      leading->push_back({leading_sizes[next_leading], k, rss_outside + (k < p ? b.tail(p - k).squaredNorm() : 0.0)});
    }
  };
  record_leading(0);
  for (int j = 0; j < s; record_leading(++j)) {
    const double norm0 = a.col(j).norm();  // the column norm in X (Q is orthogonal)
    const double rest = k < p ? a.col(j).tail(p - k).norm() : 0.0;
    if (norm0 == 0.0 || rest <= kAliasTolerance * norm0) {
      out.aliased_columns.push_back(columns[j]);
      continue;
    }
    // Householder reflector H = I - tau v v' on rows k..p-1 that maps a(k:, j) to (alpha, 0, ...), in one buffer for
    // every column (the reductions over it are the same as over a vector of its own: Eigen starts them at element 0).
    auto v = reflector.head(p - k);
    v = a.col(j).tail(p - k);
    const double alpha = v(0) >= 0 ? -rest : rest;
    v(0) -= alpha;
    const double vnorm2 = v.squaredNorm();
    if (vnorm2 > 0) {
      const double tau = 2.0 / vnorm2;
      for (int l = j + 1; l < s; ++l) {
        auto col = a.col(l).tail(p - k);
        col -= (tau * v.dot(col)) * v;
      }
      auto bt = b.tail(p - k);
      bt -= (tau * v.dot(bt)) * v;
    }
    a(k, j) = alpha;
    a.col(j).tail(p - k - 1).setZero();
    kept_local.push_back(j);
    out.columns.push_back(columns[j]);
    ++k;
  }
  const int r = k;
  Eigen::MatrixXd rr(r, r);
  for (int jj = 0; jj < r; ++jj) rr.col(jj) = a.col(kept_local[jj]).head(r);
  Eigen::MatrixXd rinv = Eigen::MatrixXd::Identity(r, r);
  rr.triangularView<Eigen::Upper>().solveInPlace(rinv);
  out.qty.assign(b.data(), b.data() + r);
  out.r_inverse.resize(static_cast<size_t>(r) * r);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < r; ++j) out.r_inverse[static_cast<size_t>(i) * r + j] = i <= j ? rinv(i, j) : 0.0;
  if (outputs == FitOutputs::kAll) {
    Eigen::VectorXd beta = rinv.triangularView<Eigen::Upper>() * b.head(r);
    Eigen::MatrixXd cov = rinv * rinv.transpose();
    out.beta.assign(beta.data(), beta.data() + r);
    out.cov.resize(static_cast<size_t>(r) * r);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < r; ++j) out.cov[static_cast<size_t>(i) * r + j] = cov(i, j);
  }
  out.sse = rss_outside + (r < p ? b.tail(p - r).squaredNorm() : 0.0);
  return out;
}

bool IsLeadingFit(const LeastSquaresFit& prefix, const LeastSquaresFit& fit) {
  const int r = prefix.rank();
  if (r > fit.rank()) return false;
  return std::equal(prefix.columns.begin(), prefix.columns.end(), fit.columns.begin());
}

double FittedValue(const LeastSquaresFit& fit, const std::vector<double>& row) {
  double v = 0;
  for (int i = 0; i < fit.rank(); ++i) v += fit.beta[i] * row[fit.columns[i]];
  return v;
}

double Leverage(const LeastSquaresFit& fit, const std::vector<double>& row) {
  // h = |R^-T x|^2, with (R^-T x)_j = sum_{i<=j} rinv(i, j) x_i.
  const int r = fit.rank();
  double h = 0;
  for (int j = 0; j < r; ++j) {
    double u = 0;
    for (int i = 0; i <= j; ++i) u += fit.r_inverse[static_cast<size_t>(i) * r + j] * row[fit.columns[i]];
    h += u * u;
  }
  return h;
}

}  // namespace fieldtune
