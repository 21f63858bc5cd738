// Fitted second-order surfaces from the reference datasets (R rsm 2.10.6 coefficients), shared by the canonical and
// ridge-analysis tests. Test-only; values are inlined from the reference files named at each surface.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/quadratic_surface.h"

namespace fieldtune::testing_surfaces {

// rsm prints canonical.path() and steepest() coordinates rounded to 3 decimals and computes yhat at the rounded
// coordinates, then rounds yhat to 3 decimals: half a unit of the last printed digit.
constexpr double kPrinted3dp = 5e-4 + 1e-9;
constexpr double kPrinted4dp = 5e-5 + 1e-9;

inline double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

inline std::vector<double> Round3(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) out.push_back(Round3(x));
  return out;
}

// Surface from coefficients in BuildTerms(kQuadratic, k) order (Intercept, linear, interactions, squares).
inline QuadraticSurface QuadraticFrom(int k, const std::vector<double>& estimates) {
  StatusOr<QuadraticSurface> s = SurfaceFromCoefficients(BuildTerms(ModelOrder::kQuadratic, k), estimates);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return s.ok() ? *s : QuadraticSurface{};
}

// ChemReact (reference/chemreact_mmac_table7_6_ccd2_blocked.txt, "rsm 2.10.6 OUTPUT: Yield ~ Block + SO(x1,x2)").
// Intercept is rsm's block-B1 intercept 84.095427203 (treatment coding). x1 = (Time-85)/5, x2 = (Temp-175)/5.
inline QuadraticSurface ChemReactSurface() {
  return QuadraticFrom(2, {84.095427203, 0.932540814, 0.577712235, 0.125, -1.308555445, -0.933442161});
}
inline std::vector<Factor> ChemReactFactors() {
  return {{"Time", "Time", "min", 80, 90}, {"Temp", "Temp", "degF", 170, 180}};
}

// heli (reference/heli_bhh2_table12_5_ccd4_blocked.txt, "ave ~ block + SO(x1..x4)"). Intercept 372.8 is block 1
// (treatment coding), which is what rsm's canonical.path()/steepest() yhat use.
// Order: Intercept, x1..x4, x1:x2, x1:x3, x1:x4, x2:x3, x2:x4, x3:x4, x1^2..x4^2.
inline QuadraticSurface HeliSurface() {
  return QuadraticFrom(4, {372.8, -0.083333333, 5.083333333, 0.25, -6.083333333, -2.875, -3.75, 4.375, 4.625, -1.5,
                           -2.125, -2.0375, -1.6625, -2.5375, -0.1625});
}
// x1 = (A-12.4)/0.6, x2 = (R-2.52)/0.26, x3 = (W-1.25)/0.25, x4 = (L-2)/0.5.
inline std::vector<Factor> HeliFactors() {
  return {{"A", "A", "", 11.8, 13.0}, {"R", "R", "", 2.26, 2.78}, {"W", "W", "", 1.0, 1.5}, {"L", "L", "", 1.5, 2.5}};
}

// codata (reference/codata_bhh2_table10_17_rising_ridge.txt, "CO.conc ~ SO(x1,x2)").
inline QuadraticSurface CodataSurface() {
  return QuadraticFrom(2, {78.63333333, 4.39166667, -6.85833333, -9.0625, -4.575, -4.125});
}
// x1 = (Ethanol-0.2)/0.1, x2 = A.F.ratio - 15.
inline std::vector<Factor> CodataFactors() {
  return {{"Ethanol", "Ethanol", "", 0.1, 0.3}, {"AFratio", "A.F.ratio", "", 14, 16}};
}

// One printed row of an rsm path table: dist, coded x (3 dp), yhat (3 dp).
struct RsmPathRow {
  double dist;
  std::vector<double> coded;
  double yhat;
};

}  // namespace fieldtune::testing_surfaces
