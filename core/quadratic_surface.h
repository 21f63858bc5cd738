// A fitted second-order surface y = b0 + x'b + x'Bx in coded units, and the analyses on it: canonical analysis,
// canonical path, Hoerl ridge analysis and steepest ascent/descent (as R rsm's canonical(), canonical.path(), steepest()).
// Value types and pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/status.h"
#include "core/terms.h"

namespace fieldtune {

struct QuadraticSurface {
  double b0 = 0;
  std::vector<double> b;               // k linear coefficients
  std::vector<std::vector<double>> B;  // k x k symmetric: B[i][i] = b_ii, B[i][j] = b_ij / 2
  bool has_second_order = false;       // some quadratic or interaction term present

  int k() const { return static_cast<int>(b.size()); }
  double Evaluate(const std::vector<double>& coded) const;
};

// Builds the surface from coded coefficients of terms of degree <= 2 (terms of higher degree make it fail).
StatusOr<QuadraticSurface> SurfaceFromCoefficients(const std::vector<Term>& terms, const std::vector<double>& estimates);

// Canonical analysis. Eigenvalues with |value| < threshold * max|value| are treated as zero for the
// stationary point (rsm's default threshold is 0.1; pass 0 for the true stationary point): they are reported as 0,
// x_s is the pseudo-inverse solution in the canonical basis (rsm's "altered" point) and nature is
// "stationary_ridge". Eigenvalues below 1e-12 * max|value| always count as zero. Eigenvectors are unit length with
// their largest-magnitude component positive (R's eigen() signs are not reproducible; compare up to sign).
// A surface without second-order terms gives available = false; all-zero second-order terms fail (FailedPrecondition);
// a factor count different from k, a threshold outside [0, 1) or a non-finite coefficient fail (InvalidArgument).
StatusOr<CanonicalAnalysis> Canonical(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                      double threshold = 0.1);

struct PathPoint {
  double dist = 0;                 // signed distance (canonical path) or radius (ridge / steepest)
  std::vector<double> coded;
  std::vector<double> actual;
  double predicted = 0;
};

// Points stationary point + t * (eigenvector `which`), as rsm::canonical.path (which defaults to the last column,
// the most negative eigenvalue for ascent=false or the largest for ascent=true).
StatusOr<std::vector<PathPoint>> CanonicalPath(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                               const std::vector<double>& dists, bool ascent = true,
                                               double threshold = 0.1);

// Ridge analysis (Hoerl): the point of maximum (ascent) or minimum predicted value on each sphere of radius r.
// For a first-order surface it is the steepest-ascent line. Equals rsm::steepest() (which prints 3 decimals and
// evaluates yhat at the rounded point; here nothing is rounded). r = 0 is the centre; radii must be >= 0. When the
// linear part has no component along the extreme eigenvector (Hoerl's "hard case", where rsm's root search fails),
// the point is completed along that eigenvector (positive sign).
StatusOr<std::vector<PathPoint>> RidgeAnalysis(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                               const std::vector<double>& radii, bool ascent = true);

// Unit direction of steepest ascent (descent) of the linear part at the centre.
std::vector<double> SteepestDirection(const QuadraticSurface& surface, bool ascent = true);

}  // namespace fieldtune
