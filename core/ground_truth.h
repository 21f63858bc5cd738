// Ground-truth response surfaces for the field simulator (tests/sim/): randomised families of true success rates in
// percent over the coded cube of three factors, a fresh surface per seed, and their true optimum. Value types and pure
// functions, deterministic from (family, seed); thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace fieldtune {

inline constexpr int kGroundTruthFactors = 3;

enum class GroundTruthFamily {
  kSeed,       // "seed": the seed paper's fitted quadratic (the same surface for every seed)
  kQuadratic,  // "quadratic": a concave quadratic whose optimum is at a random corner, edge, face or interior point
  kPeaks,      // "peaks": a smooth slope plus one or two Gaussian peaks (sigma 0.2-0.5 coded, 10-40 points high)
  kPlateau,    // "plateau": a saturating logistic of a linear score (optionally curved in one factor)
  kRidge,      // "ridge": a bent rising ridge in a random direction
  kCliff,      // "cliff": a rise towards a random threshold in one factor, beyond which success collapses
};

const char* GroundTruthFamilyName(GroundTruthFamily family);  // the names above
StatusOr<GroundTruthFamily> ParseGroundTruthFamily(const std::string& name);
std::vector<GroundTruthFamily> AllGroundTruthFamilies();  // in the enum's order

struct GaussianPeak {
  std::vector<double> centre;  // coded, kGroundTruthFactors values
  double sigma = 0.3;          // coded
  double height = 20.0;        // percentage points at the centre
};

// One surface. Every family is an instance of one formula, with x the coded settings:
//   s(x) = constant + linear·x + x'Qx - ridge_width * (ridge_across·x - ridge_bend * (ridge_along·x)^2 - ridge_offset)^2
//   v(x) = saturating ? floor + (ceiling - floor) / (1 + exp(-s)) : s
//        + sum over peaks of height * exp(-|x - centre|^2 / (2 sigma^2))
//        - (cliff_factor >= 0 ? cliff_drop / (1 + exp(-(cliff_sign * x[cliff_factor] - cliff_threshold) / cliff_width)) : 0)
//   true success rate = clamp(v, 0, 100).
struct GroundTruth {
  GroundTruthFamily family = GroundTruthFamily::kSeed;
  uint64_t seed = 0;
  std::string shape;  // one phrase, e.g. "optimum at a corner"

  double constant = 0.0;
  std::vector<double> linear = std::vector<double>(kGroundTruthFactors, 0.0);
  std::vector<double> quadratic = std::vector<double>(kGroundTruthFactors * kGroundTruthFactors, 0.0);  // Q, row-major, symmetric

  std::vector<double> ridge_along = std::vector<double>(kGroundTruthFactors, 0.0);   // unit vector
  std::vector<double> ridge_across = std::vector<double>(kGroundTruthFactors, 0.0);  // unit vector, orthogonal to it
  double ridge_width = 0.0, ridge_bend = 0.0, ridge_offset = 0.0;

  bool saturating = false;
  double floor = 0.0, ceiling = 100.0;

  std::vector<GaussianPeak> peaks;

  int cliff_factor = -1;  // -1: no cliff
  double cliff_sign = 1.0, cliff_threshold = 0.0, cliff_width = 0.03, cliff_drop = 0.0;
};

// The surface of `family` for `seed` (the seed family ignores the seed). Parameter ranges per family are documented
// in ground_truth.cc.
GroundTruth MakeGroundTruth(GroundTruthFamily family, uint64_t seed);

// True success rate in percent, in [0, 100], at coded settings (kGroundTruthFactors values, each expected in [-1, 1]).
double TrueSuccessRate(const GroundTruth& truth, const std::vector<double>& coded);

struct TrueOptimum {
  std::vector<double> coded;
  double value = 0.0;  // percent
};

// The maximum of TrueSuccessRate over the coded cube [-1, 1]^3: a 41^3 grid, then coordinate refinement to 1e-6.
TrueOptimum FindTrueOptimum(const GroundTruth& truth);

}  // namespace fieldtune
