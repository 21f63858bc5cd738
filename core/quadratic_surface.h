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
// stationary point (rsm's default threshold is 0.1; pass 0 for the true stationary point).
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
// For a first-order surface it is the steepest-ascent line. Equals rsm::steepest().
StatusOr<std::vector<PathPoint>> RidgeAnalysis(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                                               const std::vector<double>& radii, bool ascent = true);

// Unit direction of steepest ascent (descent) of the linear part at the centre.
std::vector<double> SteepestDirection(const QuadraticSurface& surface, bool ascent = true);

}  // namespace fieldtune
