// Test helpers for the design tests: model matrices of a generated design and the exact identities checked on them
// (scaled prediction variance, orthogonal blocking). Eigen stays in tests; not thread-relevant.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/design.h"
#include "core/terms.h"

namespace fieldtune::testing {

// Model matrix of `design` for the standard `order` (Design-Expert term order), in the design's coded units.
inline Eigen::MatrixXd ModelMatrix(const Design& design, ModelOrder order) {
  const std::vector<Term> terms = BuildTerms(order, design.spec.k);
  Eigen::MatrixXd x(design.runs.size(), terms.size());
  for (size_t i = 0; i < design.runs.size(); ++i) {
    const std::vector<double> row = ModelRow(terms, design.runs[i].coded);
    for (size_t j = 0; j < row.size(); ++j) x(i, j) = row[j];
  }
  return x;
}

// Scaled prediction variance N * f(x)' (X'X)^-1 f(x) (R rsm::varfcn's scale) of `order` at coded point `point`.
inline double ScaledPredictionVariance(const Design& design, ModelOrder order, const std::vector<double>& point) {
  const Eigen::MatrixXd x = ModelMatrix(design, order);
  const std::vector<double> f = ModelRow(BuildTerms(order, design.spec.k), point);
  const Eigen::VectorXd fv = Eigen::Map<const Eigen::VectorXd>(f.data(), f.size());
  const Eigen::MatrixXd xtx = x.transpose() * x;
  return static_cast<double>(x.rows()) * fv.dot(xtx.ldlt().solve(fv));
}

// Largest |z_b' x_j| over blocks b and non-intercept model columns j, with z_b = 1{block b} - n_b/N the centred block
// indicator: 0 exactly when the blocks are orthogonal to the model (Box & Hunter 1957).
inline double MaxBlockModelCrossProduct(const Design& design, ModelOrder order) {
  const Eigen::MatrixXd x = ModelMatrix(design, order);
  const double n = static_cast<double>(design.runs.size());
  double worst = 0.0;
  for (int b = 1; b <= design.blocks; ++b) {
    Eigen::VectorXd z(design.runs.size());
    double n_b = 0.0;
    for (size_t i = 0; i < design.runs.size(); ++i) n_b += design.runs[i].block == b ? 1.0 : 0.0;
    for (size_t i = 0; i < design.runs.size(); ++i) z(i) = (design.runs[i].block == b ? 1.0 : 0.0) - n_b / n;
    for (int j = 1; j < x.cols(); ++j) worst = std::max(worst, std::abs(z.dot(x.col(j))));
  }
  return worst;
}

}  // namespace fieldtune::testing
