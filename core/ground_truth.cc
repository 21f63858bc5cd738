// Ground-truth response functions of the field simulator and their true optimum.
#include "core/ground_truth.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace fieldtune {
namespace {

constexpr std::array<GroundTruthKind, 4> kAll = {GroundTruthKind::kSeedSurface, GroundTruthKind::kLogistic,
                                                 GroundTruthKind::kNarrowBump, GroundTruthKind::kRisingRidge};

// The seed paper's coded model (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92):
// phi = 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2.
double SeedSurface(double a, double b, double c) {
  return 40.80 + 6.625 * a - 3.125 * b - 6.25 * c + 9.25 * a * b - 6.00 * a * c + 13.50 * b * c + 7.975 * a * a +
         6.475 * b * b + 7.225 * c * c;
}

// Saturates towards high A and low C; B has an interior optimum at 0.3. The top is a plateau of about 92 %.
double Logistic(double a, double b, double c) {
  const double s = -0.4 + 2.2 * a - 1.6 * c - 3.0 * (b - 0.3) * (b - 0.3);
  return 20.0 + 73.0 / (1.0 + std::exp(-s));
}

// Bump centre and width: between the Box–Behnken edge point (-1, 1, 0) and the centre, 0.33 coded from that design
// point (the bump's half-height radius), so one design run sees half of the bump and the others none: the quadratic
// misfits it and its own optimum misses it.
constexpr double kBumpCentre[3] = {-0.78, 0.78, 0.10};
constexpr double kBumpWidth = 0.28;
constexpr double kBumpHeight = 42.0;

double NarrowBump(double a, double b, double c) {
  const double base = 42.0 + 3.0 * a + 2.0 * b - 2.0 * c - 3.0 * a * a - 2.0 * b * b - 5.0 * c * c;
  const double da = a - kBumpCentre[0], db = b - kBumpCentre[1], dc = c - kBumpCentre[2];
  const double r2 = da * da + db * db + dc * dc;
  return base + kBumpHeight * std::exp(-r2 / (2.0 * kBumpWidth * kBumpWidth));
}

// A rising ridge along t = (A + B) / sqrt(2) whose crest u = (A - B) / sqrt(2) bends with t (a quartic in the factors),
// with a mild interior optimum in C. The top lies on the cube's boundary.
double RisingRidge(double a, double b, double c) {
  const double t = (a + b) / std::sqrt(2.0);
  const double u = (a - b) / std::sqrt(2.0);
  const double crest = 0.45 * t * t - 0.25;
  return 60.0 + 14.0 * t - 22.0 * (u - crest) * (u - crest) - 9.0 * (c - 0.35) * (c - 0.35);
}

}  // namespace

const char* GroundTruthName(GroundTruthKind kind) {
  switch (kind) {
    case GroundTruthKind::kSeedSurface: return "seed";
    case GroundTruthKind::kLogistic: return "logistic";
    case GroundTruthKind::kNarrowBump: return "bump";
    case GroundTruthKind::kRisingRidge: return "ridge";
  }
  return "unknown";
}

StatusOr<GroundTruthKind> ParseGroundTruth(const std::string& name) {
  for (GroundTruthKind kind : kAll) {
    if (name == GroundTruthName(kind)) return kind;
  }
  return InvalidArgumentError("unknown ground truth '" + name + "' (seed, logistic, bump, ridge)");
}

std::vector<GroundTruthKind> AllGroundTruths() { return {kAll.begin(), kAll.end()}; }

double TrueSuccessRate(GroundTruthKind kind, const std::vector<double>& coded) {
  assert(coded.size() == kGroundTruthFactors);
  const double a = coded[0], b = coded[1], c = coded[2];
  double v = 0.0;
  switch (kind) {
    case GroundTruthKind::kSeedSurface: v = SeedSurface(a, b, c); break;
    case GroundTruthKind::kLogistic: v = Logistic(a, b, c); break;
    case GroundTruthKind::kNarrowBump: v = NarrowBump(a, b, c); break;
    case GroundTruthKind::kRisingRidge: v = RisingRidge(a, b, c); break;
  }
  return std::clamp(v, 0.0, 100.0);
}

TrueOptimum FindTrueOptimum(GroundTruthKind kind) {
  constexpr int kGrid = 41;
  TrueOptimum best;
  best.value = -1.0;
  std::vector<double> x(kGroundTruthFactors);
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      for (int l = 0; l < kGrid; ++l) {
        x = {-1.0 + 2.0 * i / (kGrid - 1), -1.0 + 2.0 * j / (kGrid - 1), -1.0 + 2.0 * l / (kGrid - 1)};
        const double v = TrueSuccessRate(kind, x);
        if (v > best.value) best = {x, v};
      }
    }
  }
  // Coordinate refinement with a shrinking step, staying in the cube.
  for (double step = 2.0 / (kGrid - 1); step > 1e-6; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int d = 0; d < kGroundTruthFactors; ++d) {
        for (double sign : {-1.0, 1.0}) {
          x = best.coded;
          x[d] = std::clamp(x[d] + sign * step, -1.0, 1.0);
          const double v = TrueSuccessRate(kind, x);
          if (v > best.value + 1e-12) {
            best = {x, v};
            improved = true;
          }
        }
      }
    }
  }
  return best;
}

}  // namespace fieldtune
