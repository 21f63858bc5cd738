// An Analysis filled by hand with the numbers the seed paper prints (shared seed README: coded model, the full ANOVA
// table, R², contribution rates; the canonical eigenvalues from issue 2). For the JSON and text-report tests,
// which check how these values are carried, not how they are computed. Not thread-relevant (test data).
#pragma once

#include <limits>

#include "core/analysis.h"

namespace fieldtune::testing {

inline Analysis SeedAnalysisAsPrinted() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Analysis a;
  a.response = "success";
  a.model = "quadratic";
  a.n = 17;
  a.terms = {"Intercept", "A", "B", "C", "AB", "AC", "BC", "A^2", "B^2", "C^2"};
  a.fitted.factors = {{"omega", "omega", "rad/s", 2.62, 3.39},
                      {"theta", "theta", "deg", 140, 170},
                      {"lM", "lM", "mm", 40, 58}};
  // Coded coefficients of the paper; SE/t/p/CI/VIF are not printed there and stay 0 (VIF NaN for the intercept).
  const double estimates[] = {40.80, 6.625, -3.125, -6.25, 9.25, -6.00, 13.50, 7.975, 6.475, 7.225};
  for (size_t i = 0; i < a.terms.size(); ++i) {
    CoefficientRow c;
    c.term = a.terms[i];
    c.estimate = estimates[i];
    c.vif = i == 0 ? kNaN : 1.0;
    a.coefficients.push_back(c);
  }
  a.anova = {{"model", 2698.45, 9, 299.83, 5.87, 0.0146},   {"A", 351.12, 1, 351.12, 6.87, 0.0343},
             {"B", 78.13, 1, 78.13, 1.53, 0.2561},          {"C", 312.50, 1, 312.50, 6.12, 0.0426},
             {"AB", 342.25, 1, 342.25, 6.70, 0.0360},       {"AC", 144.00, 1, 144.00, 2.82, 0.1370},
             {"BC", 729.00, 1, 729.00, 14.27, 0.0069},      {"A^2", 267.79, 1, 267.79, 5.24, 0.0558},
             {"B^2", 176.53, 1, 176.53, 3.46, 0.1054},      {"C^2", 219.79, 1, 219.79, 4.30, 0.0767},
             {"residual", 357.55, 7, 51.08, kNaN, kNaN},    {"lack_of_fit", 216.75, 3, 72.25, 2.05, 0.2492},
             {"pure_error", 140.80, 4, 35.20, kNaN, kNaN}, {"total", 3056.00, 16, kNaN, kNaN, kNaN}};
  a.fit.r2 = 0.883;
  a.fit.adj_r2 = 0.733;   // "adjusted R² ≈ 0.733" (seed README)
  a.fit.pred_r2 = -0.21;  // "predicted R² ≈ −0.21"
  a.fit.press = kNaN;     // not printed: undefined here
  a.fit.adeq_precision = kNaN;
  a.equation.coded = "success = +40.80 +6.63*A -3.13*B -6.25*C +9.25*AB -6.00*AC +13.50*BC +7.98*A^2 +6.48*B^2 +7.23*C^2";
  a.contribution = {{"omega", 2.41, 1}, {"theta", 1.94, 3}, {"lM", 2.39, 2}};
  a.canonical.available = true;
  a.canonical.eigenvalues = {13.875, 10.484, -2.684};
  a.canonical.nature = "saddle";
  a.warnings = {"Predicted R² is negative: the overall mean predicts new runs better than this model."};
  return a;
}

}  // namespace fieldtune::testing
