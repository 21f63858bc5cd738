// Test fixture: FittedModel values built from a coded design and given coefficients, and the seed study's Box–Behnken
// model (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92, doi:10.6041/j.issn.1000-1298.2022.05.009). Test-only.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "core/factor.h"
#include "core/fitted_model.h"
#include "core/terms.h"

namespace fieldtune::testing {

// The 3-factor Box–Behnken design in Design-Expert standard order (Stat-Ease dexpy dexpy/data/BB_03.csv, = the std
// order of the paper's Table 2 in tests/data/tea_bbd.csv) followed by its 5 centre points: 17 runs, coded.
inline std::vector<std::vector<double>> SeedBbdCoded() {
  return {{-1, -1, 0}, {1, -1, 0}, {-1, 1, 0}, {1, 1, 0}, {-1, 0, -1}, {1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {0, -1, -1},
          {0, 1, -1},  {0, -1, 1}, {0, 1, 1},  {0, 0, 0}, {0, 0, 0},   {0, 0, 0},  {0, 0, 0},  {0, 0, 0}};
}

// Success rates (%) of the 17 runs in the same order (the paper's Table 2, tests/data/tea_bbd.csv).
inline std::vector<double> SeedSuccess() {
  return {58, 62, 30, 71, 56, 72, 52, 44, 74, 44, 38, 62, 45, 35, 38, 37, 49};
}

// The paper's factors with the design's own linear coding (omega centre = midpoint 3.005, half-range 0.385).
inline std::vector<Factor> SeedFactors() {
  return {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
}

// The paper's coded model in Design-Expert term order Intercept, A, B, C, AB, AC, BC, A^2, B^2, C^2:
// phi = 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2.
inline std::vector<double> SeedCoefficients() {
  return {40.80, 6.625, -3.125, -6.25, 9.25, -6.00, 13.50, 7.975, 6.475, 7.225};
}

// A FittedModel for `terms` over the coded runs `design` with coefficients `beta` and noise `sigma2` on `df` residual
// degrees of freedom: (X'X)^-1, leverages and distinct design points computed here with Eigen.
inline FittedModel ModelFromDesign(std::vector<Factor> factors, const std::vector<std::vector<double>>& design,
                                   std::vector<Term> terms, std::vector<double> beta, double sigma2, int df) {
  const int n = static_cast<int>(design.size());
  const int p = static_cast<int>(terms.size());
  Eigen::MatrixXd x(n, p);
  for (int r = 0; r < n; ++r) {
    const std::vector<double> row = ModelRow(terms, design[r]);
    for (int c = 0; c < p; ++c) x(r, c) = row[c];
  }
  const Eigen::MatrixXd inv = (x.transpose() * x).inverse();
  FittedModel m;
  m.factors = std::move(factors);
  m.terms = std::move(terms);
  m.beta = std::move(beta);
  m.xtx_inv.assign(p, std::vector<double>(p));
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) m.xtx_inv[i][j] = inv(i, j);
  }
  m.sigma2 = sigma2;
  m.df_residual = df;
  m.n = n;
  for (int r = 0; r < n; ++r) {
    m.max_design_leverage = std::max(m.max_design_leverage, (x.row(r) * inv * x.row(r).transpose()).value());
    if (std::find(m.design_points.begin(), m.design_points.end(), design[r]) == m.design_points.end()) {
      m.design_points.push_back(design[r]);
    }
  }
  return m;
}

// The seed model: the paper's coefficients on its BBD, sigma2 = residual SS / df = 357.55 / 7 (MSE 51.08), df 7.
inline FittedModel SeedModel() {
  return ModelFromDesign(SeedFactors(), SeedBbdCoded(), BuildTerms(ModelOrder::kQuadratic, 3), SeedCoefficients(),
                         357.55 / 7.0, 7);
}

}  // namespace fieldtune::testing
