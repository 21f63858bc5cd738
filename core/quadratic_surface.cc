// Second-order surface: canonical analysis, canonical path, Hoerl ridge analysis and steepest ascent.
#include "core/quadratic_surface.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/eigen_sym.h"

namespace fieldtune {
namespace {

// Eigenvalues below this fraction of max|eigenvalue| are numerically zero even when the caller's threshold is 0.
constexpr double kNumericalZeroEigen = 1e-12;
// Coded coordinates within this of +-1 still count as inside the region.
constexpr double kRegionSlack = 1e-9;
// Bisection on the Lagrange multiplier stops at this relative width.
constexpr double kRootRelTol = 1e-15;
constexpr int kMaxBisections = 2000;

double Norm(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

Status CheckFactors(const QuadraticSurface& surface, const std::vector<Factor>& factors) {
  const size_t k = surface.b.size();
  bool finite = std::isfinite(surface.b0);
  for (double v : surface.b) finite = finite && std::isfinite(v);
  if (surface.B.size() != k) return InvalidArgumentError("the second-order matrix is not k x k");
  for (const auto& row : surface.B) {
    if (row.size() != k) return InvalidArgumentError("the second-order matrix is not k x k");
    for (double v : row) finite = finite && std::isfinite(v);
  }
  if (!finite) return InvalidArgumentError("the surface has a non-finite coefficient");
  if (static_cast<int>(factors.size()) != surface.k()) {
    return InvalidArgumentError("the surface has " + std::to_string(surface.k()) + " factors but " +
                                std::to_string(factors.size()) + " were given");
  }
  return Status::Ok();
}

PathPoint MakePoint(const QuadraticSurface& surface, const std::vector<Factor>& factors, double dist,
                    std::vector<double> coded) {
  PathPoint p;
  p.dist = dist;
  p.actual = ToNatural(factors, coded);
  p.predicted = surface.Evaluate(coded);
  p.coded = std::move(coded);
  return p;
}

// Solution of (B - mu I) x = -b / 2 in the eigenbasis: x = -1/2 sum_j v_j c_j / (lambda_j - mu), c = V'b.
std::vector<double> RidgePoint(const SymmetricEigen& eig, const std::vector<double>& c, double mu) {
  const size_t k = c.size();
  std::vector<double> x(k, 0.0);
  for (size_t j = 0; j < k; ++j) {
    const double w = -0.5 * c[j] / (eig.values[j] - mu);
    for (size_t i = 0; i < k; ++i) x[i] += w * eig.vectors[j][i];
  }
  return x;
}

// Squared norm of the ridge point as a function of gap = |mu - lambda_extreme| > 0; decreasing in gap.
double RidgeNorm2(const SymmetricEigen& eig, const std::vector<double>& c, double mu) {
  double s = 0;
  for (size_t j = 0; j < c.size(); ++j) {
    const double d = eig.values[j] - mu;
    s += 0.25 * c[j] * c[j] / (d * d);
  }
  return s;
}

// The point of extreme value on the sphere of radius r > 0 (Hoerl). `sign` is +1 for ascent, -1 for descent.
std::vector<double> RidgeOnSphere(const SymmetricEigen& eig, const std::vector<double>& c, double r, double sign) {
  const size_t k = c.size();
  // Extreme eigenvalue and the scale of the problem.
  const size_t extreme = sign > 0 ? 0 : k - 1;
  const double lambda_ext = eig.values[extreme];
  double scale = 0;
  for (double v : eig.values) scale = std::max(scale, std::abs(v));
  scale = std::max(scale, Norm(c) / std::max(r, 1e-300));
  auto mu_of = [&](double gap) { return lambda_ext + sign * gap; };
  const double r2 = r * r;
  // Hard case: the linear part has no component along the extreme eigenvector(s), so the norm stays bounded as
  // mu approaches lambda_ext. Then the solution is x(lambda_ext) on the other eigenvectors plus a step along v_ext.
  double tiny = scale * 1e-14;
  if (RidgeNorm2(eig, c, mu_of(tiny)) < r2) {
    std::vector<double> x(k, 0.0);
    for (size_t j = 0; j < k; ++j) {
      if (std::abs(eig.values[j] - lambda_ext) <= tiny) continue;
      const double w = -0.5 * c[j] / (eig.values[j] - lambda_ext);
      for (size_t i = 0; i < k; ++i) x[i] += w * eig.vectors[j][i];
    }
    const double rest = std::sqrt(std::max(0.0, r2 - Dot(x, x)));
    for (size_t i = 0; i < k; ++i) x[i] += rest * eig.vectors[extreme][i];
    return x;
  }
  double lo = tiny;  // norm(lo) >= r
  double hi = scale > 0 ? scale : 1.0;
  while (RidgeNorm2(eig, c, mu_of(hi)) > r2) hi *= 2;  // norm(hi) <= r
  for (int it = 0; it < kMaxBisections && (hi - lo) > kRootRelTol * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (RidgeNorm2(eig, c, mu_of(mid)) > r2) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return RidgePoint(eig, c, mu_of(0.5 * (lo + hi)));
}

}  // namespace

double QuadraticSurface::Evaluate(const std::vector<double>& coded) const {
  assert(static_cast<int>(coded.size()) == k());
  double y = b0;
  const int n = k();
  for (int i = 0; i < n; ++i) {
    y += b[i] * coded[i];
    for (int j = 0; j < n; ++j) y += coded[i] * B[i][j] * coded[j];
  }
  return y;
}

StatusOr<QuadraticSurface> SurfaceFromCoefficients(const std::vector<Term>& terms,
                                                   const std::vector<double>& estimates) {
  if (terms.empty()) return InvalidArgumentError("no terms");
  if (terms.size() != estimates.size()) {
    return InvalidArgumentError(std::to_string(terms.size()) + " terms but " + std::to_string(estimates.size()) +
                                " estimates");
  }
  const int k = static_cast<int>(terms[0].powers.size());
  QuadraticSurface s;
  s.b.assign(k, 0.0);
  s.B.assign(k, std::vector<double>(k, 0.0));
  for (size_t t = 0; t < terms.size(); ++t) {
    const Term& term = terms[t];
    const double e = estimates[t];
    if (static_cast<int>(term.powers.size()) != k) return InvalidArgumentError("terms have different factor counts");
    if (!std::isfinite(e)) return InvalidArgumentError("term " + term.Name() + " has a non-finite estimate");
    std::vector<int> used;
    for (int i = 0; i < k; ++i) {
      if (term.powers[i] > 0) used.push_back(i);
    }
    switch (term.Degree()) {
      case 0: s.b0 += e; break;
      case 1: s.b[used[0]] += e; break;
      case 2:
        s.has_second_order = true;
        if (used.size() == 1) {
          s.B[used[0]][used[0]] += e;
        } else {
          s.B[used[0]][used[1]] += 0.5 * e;
          s.B[used[1]][used[0]] += 0.5 * e;
        }
        break;
      default:
        return InvalidArgumentError("term " + term.Name() + " has degree above 2; no second-order surface");
    }
  }
  return s;
}

StatusOr<CanonicalAnalysis> Canonical(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                      double threshold) {
  FIELDTUNE_RETURN_IF_ERROR(CheckFactors(surface, factors));
  if (!(threshold >= 0 && threshold < 1)) return InvalidArgumentError("threshold must be in [0, 1)");
  CanonicalAnalysis out;
  if (!surface.has_second_order) return out;  // first-order: no stationary point (available = false)
  const int k = surface.k();
  SymmetricEigen eig = DecomposeSymmetric(surface.B);
  double max_abs = 0;
  for (double v : eig.values) max_abs = std::max(max_abs, std::abs(v));
  if (max_abs == 0) return FailedPreconditionError("the second-order coefficients are all zero");
  const double cut = std::max(threshold, kNumericalZeroEigen) * max_abs;
  // x_s = -1/2 U diag(1/lambda) U' b over the active eigenvalues (pseudo-inverse, as rsm::canonical).
  std::vector<double> xs(k, 0.0);
  bool ridge = false;
  int positive = 0, negative = 0;
  for (int j = 0; j < k; ++j) {
    if (std::abs(eig.values[j]) <= cut) {
      ridge = true;
      eig.values[j] = 0.0;
      continue;
    }
    (eig.values[j] > 0 ? positive : negative)++;
    const double w = -0.5 * Dot(eig.vectors[j], surface.b) / eig.values[j];
    for (int i = 0; i < k; ++i) xs[i] += w * eig.vectors[j][i];
  }
  out.available = true;
  out.stationary_actual = ToNatural(factors, xs);
  out.predicted = surface.Evaluate(xs);
  out.inside_region = std::all_of(xs.begin(), xs.end(), [](double x) { return std::abs(x) <= 1 + kRegionSlack; });
  out.stationary_coded = std::move(xs);
  out.eigenvalues = eig.values;
  out.eigenvectors = eig.vectors;
  if (ridge) {
    out.nature = "stationary_ridge";
  } else if (negative == k) {
    out.nature = "maximum";
  } else if (positive == k) {
    out.nature = "minimum";
  } else {
    out.nature = "saddle";
  }
  return out;
}

StatusOr<std::vector<PathPoint>> CanonicalPath(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                               const std::vector<double>& dists, bool ascent, double threshold) {
  StatusOr<CanonicalAnalysis> can = Canonical(surface, factors, threshold);
  if (!can.ok()) return can.status();
  if (!can->available) return FailedPreconditionError("a canonical path needs a second-order surface");
  const int k = surface.k();
  const std::vector<double>& dir = can->eigenvectors[ascent ? 0 : k - 1];
  std::vector<PathPoint> path;
  path.reserve(dists.size());
  for (double d : dists) {
    std::vector<double> x(k);
    for (int i = 0; i < k; ++i) x[i] = can->stationary_coded[i] + d * dir[i];
    path.push_back(MakePoint(surface, factors, d, std::move(x)));
  }
  return path;
}

StatusOr<std::vector<PathPoint>> RidgeAnalysis(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                               const std::vector<double>& radii, bool ascent) {
  FIELDTUNE_RETURN_IF_ERROR(CheckFactors(surface, factors));
  const int k = surface.k();
  for (double r : radii) {
    if (!(r >= 0) || !std::isfinite(r)) return InvalidArgumentError("radii must be finite and >= 0");
  }
  bool second_order = false;
  for (const auto& row : surface.B) {
    for (double v : row) second_order = second_order || v != 0;
  }
  std::vector<PathPoint> path;
  path.reserve(radii.size());
  if (!second_order) {  // first-order: the straight line of steepest ascent (descent)
    const std::vector<double> d = SteepestDirection(surface, ascent);
    for (double r : radii) {
      std::vector<double> x(k);
      for (int i = 0; i < k; ++i) x[i] = r * d[i];
      path.push_back(MakePoint(surface, factors, r, std::move(x)));
    }
    return path;
  }
  const SymmetricEigen eig = DecomposeSymmetric(surface.B);
  std::vector<double> c(k);
  for (int j = 0; j < k; ++j) c[j] = Dot(eig.vectors[j], surface.b);
  for (double r : radii) {
    std::vector<double> x = r == 0 ? std::vector<double>(k, 0.0) : RidgeOnSphere(eig, c, r, ascent ? 1.0 : -1.0);
    path.push_back(MakePoint(surface, factors, r, std::move(x)));
  }
  return path;
}

std::vector<double> SteepestDirection(const QuadraticSurface& surface, bool ascent) {
  std::vector<double> d = surface.b;
  const double n = Norm(d);
  if (n == 0) return d;
  for (double& v : d) v = (ascent ? v : -v) / n;
  return d;
}

}  // namespace fieldtune
