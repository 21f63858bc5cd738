// Ground-truth response functions for the field simulator (tests/sim/): true success rates in percent over the coded
// cube of three factors, and their true optimum. Value types and pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace fieldtune {

enum class GroundTruthKind {
  kSeedSurface,  // "seed": the seed paper's fitted quadratic, clipped to [0, 100] %
  kLogistic,     // "logistic": a saturating logistic surface (a plateau near 90 % towards one edge)
  kNarrowBump,   // "bump": a gentle quadratic plus a narrow Gaussian bump between the design points
  kRisingRidge,  // "ridge": a curved rising ridge whose top lies on the boundary
};

const char* GroundTruthName(GroundTruthKind kind);  // "seed", "logistic", "bump", "ridge"
StatusOr<GroundTruthKind> ParseGroundTruth(const std::string& name);
std::vector<GroundTruthKind> AllGroundTruths();

inline constexpr int kGroundTruthFactors = 3;

// True success rate in percent, in [0, 100], at coded settings (three values, each expected in [-1, 1]).
double TrueSuccessRate(GroundTruthKind kind, const std::vector<double>& coded);

struct TrueOptimum {
  std::vector<double> coded;
  double value = 0.0;  // percent
};

// The maximum of TrueSuccessRate over the coded cube [-1, 1]^3: a 41^3 grid, then coordinate refinement to 1e-6.
TrueOptimum FindTrueOptimum(GroundTruthKind kind);

}  // namespace fieldtune
