// Central composite designs (Box & Wilson 1951; Box & Hunter 1957 for rotatability and orthogonal blocking).
#include "core/designs/central_composite.h"

#include <cmath>
#include <string>

#include "core/designs/factorial.h"

namespace fieldtune {
namespace {

constexpr int kMinFactors = 2;
constexpr int kMaxFactors = 10;
constexpr int kMinFactorsHalf = 5;  // 2^(k-1) must keep two-factor interactions clear: resolution V needs k >= 5

void AppendAxialRuns(int k, double alpha, int replicates, int block, std::vector<DesignRun>* runs) {
  for (int r = 0; r < replicates; ++r) {
    for (int j = 0; j < k; ++j) {
      for (double sign : {-1.0, 1.0}) {
        DesignRun run;
        run.block = block;
        run.coded.assign(k, 0.0);
        run.coded[j] = sign * alpha;
        run.point_type = PointType::kAxial;
        runs->push_back(std::move(run));
      }
    }
  }
}

}  // namespace

double RotatableAlpha(int factorial_points, int axial_replicates) {
  return std::pow(static_cast<double>(factorial_points) / axial_replicates, 0.25);
}

double OrthogonalBlockingAlpha(int n_c, int n0_c, int n_s, int n0_s, int axial_replicates) {
  const double num = static_cast<double>(n_c) * (n_s + n0_s);
  const double den = 2.0 * axial_replicates * (n_c + n0_c);
  return std::sqrt(num / den);
}

StatusOr<Design> GenerateCentralComposite(const DesignSpec& spec) {
  const int k = spec.k;
  if (k < kMinFactors || k > kMaxFactors) {
    return InvalidArgumentError("k: a central composite design needs " + std::to_string(kMinFactors) + " to " +
                                std::to_string(kMaxFactors) + " factors, not " + std::to_string(k));
  }
  if (spec.fraction == Fraction::kHalf && k < kMinFactorsHalf) {
    return InvalidArgumentError("fraction: a half-fraction central composite design needs at least " +
                                std::to_string(kMinFactorsHalf) + " factors (resolution V)");
  }
  const int factorial_blocks = spec.blocks == 1 ? 1 : spec.blocks - 1;
  if (spec.blocks < 1 || (factorial_blocks & (factorial_blocks - 1)) != 0) {
    return InvalidArgumentError("blocks: a central composite design has 1 block, or 1 + 2^b (factorial blocks and "
                                "one axial block), not " + std::to_string(spec.blocks));
  }

  Design design;
  const std::vector<std::vector<double>> points = TwoLevelPoints(k, spec.fraction);
  StatusOr<std::vector<int>> block_of = BlockTwoLevel(points, k, spec.fraction, factorial_blocks,
                                                      &design.block_confounded);
  if (!block_of.ok()) return block_of.status();

  const int r = spec.replicates;
  const int factorial_total = static_cast<int>(points.size()) * r;
  const int per_block = factorial_total / factorial_blocks;
  switch (spec.alpha_kind) {
    case AlphaKind::kRotatable:
      design.alpha = RotatableAlpha(factorial_total, r);
      break;
    case AlphaKind::kOrthogonal:
      design.alpha = OrthogonalBlockingAlpha(per_block, spec.centre_points, 2 * k * r, spec.axial_centre_points, r);
      break;
    case AlphaKind::kSpherical:
      design.alpha = std::sqrt(static_cast<double>(k));
      break;
    case AlphaKind::kFaceCentred:
      design.alpha = 1.0;
      break;
    case AlphaKind::kCustom:
      if (!(std::isfinite(spec.alpha_value) && spec.alpha_value > 0.0)) {
        return InvalidArgumentError("alpha_value: a custom alpha must be a finite number > 0");
      }
      design.alpha = spec.alpha_value;
      break;
  }

  const int axial_block = spec.blocks;  // with one block everything is block 1
  for (int b = 0; b < factorial_blocks; ++b) {
    for (int rep = 0; rep < r; ++rep) {
      for (size_t i = 0; i < points.size(); ++i) {
        if ((*block_of)[i] != b) continue;
        DesignRun run;
        run.block = b + 1;
        run.coded = points[i];
        run.point_type = PointType::kFactorial;
        design.runs.push_back(std::move(run));
      }
    }
    if (spec.blocks > 1) AppendCentreRuns(k, spec.centre_points, b + 1, &design.runs);
  }
  AppendAxialRuns(k, design.alpha, r, axial_block, &design.runs);
  const int trailing_centres = spec.blocks > 1 ? spec.axial_centre_points
                                               : spec.centre_points + spec.axial_centre_points;
  AppendCentreRuns(k, trailing_centres, axial_block, &design.runs);

  if (spec.inscribed) {
    for (DesignRun& run : design.runs) {
      for (double& x : run.coded) x /= design.alpha;
    }
  }
  design.blocks = spec.blocks;
  if (spec.fraction == Fraction::kHalf) design.defining_relation = "I = " + EffectWord((1u << k) - 1u);
  return design;
}

}  // namespace fieldtune
