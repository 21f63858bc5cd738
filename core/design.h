// Experimental designs in coded units: Box–Behnken, central composite, 2- and 3-level full factorials, with centre
// points, replicates, blocks and a seeded run order. Value types; thread-compatible. GenerateDesign is pure (thread-safe).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace fieldtune {

enum class DesignType {
  kBoxBehnken,        // "box_behnken": Box & Behnken (1960) tables for k = 3..7, as R rsm::bbd and Design-Expert
  kCentralComposite,  // "central_composite": 2-level factorial part + 2k axial points + centre points
  kFactorial2Level,   // "factorial_2level": 2^k (or 2^(k-1)) at coded -1/+1
  kFactorial3Level,   // "factorial_3level": 3^k at coded -1/0/+1
  // "maximin_latin_hypercube": `points` runs, each factor at `points` equally spaced levels from -1 to +1 used once,
  // spread by the maximin distance (core/designs/latin_hypercube.h), then centre points.
  kMaximinLatinHypercube,
};

// Canonical names come from the design registry (core/designs/design_registry.h).
const char* DesignTypeName(DesignType type);
StatusOr<DesignType> ParseDesignType(const std::string& name);

// Axial distance of a central composite design, relative to the factorial points at +-1.
enum class AlphaKind {
  kRotatable,    // "rotatable": (factorial points / axial replicates)^(1/4)
  kOrthogonal,   // "orthogonal": blocks orthogonal to the quadratic model, as rsm::ccd / ccd.pick compute it
  kSpherical,    // "spherical": sqrt(k)
  kFaceCentred,  // "face_centred": 1
  kCustom,       // "custom": DesignSpec::alpha_value
};
const char* AlphaKindName(AlphaKind kind);
StatusOr<AlphaKind> ParseAlphaKind(const std::string& name);

enum class Fraction {
  kFull,  // "full"
  kHalf,  // "half": 2^(k-1) with the last factor = product of the others, defining relation I = AB...K
};
StatusOr<Fraction> ParseFraction(const std::string& name);

enum class PointType {
  kFactorial,  // "factorial": a point of the 2- or 3-level factorial grid
  kAxial,      // "axial": a CCD star point
  kCentre,     // "centre": all factors at coded 0
  kEdge,       // "edge": a Box–Behnken point (some factors at +-1, the others at 0)
  kLatin,      // "latin": a run of a Latin hypercube
};
const char* PointTypeName(PointType type);

struct DesignSpec {
  DesignType type = DesignType::kBoxBehnken;
  int k = 3;  // number of factors
  // Centre runs in each block. For a CCD: in each factorial block (rsm's n0[1]); with one block the CCD has
  // centre_points + axial_centre_points centre runs in all.
  int centre_points = 0;
  int axial_centre_points = 0;  // CCD only: centre runs in the axial block (rsm's n0[2]); 0 for other types
  AlphaKind alpha_kind = AlphaKind::kRotatable;  // CCD only
  double alpha_value = 0.0;                      // CCD with kCustom: the axial distance (> 0)
  bool inscribed = false;  // CCD only: scale all points by 1/alpha so the axial points sit at +-1 (rsm inscribed=TRUE)
  Fraction fraction = Fraction::kFull;  // CCD (k >= 5) and 2-level factorial (k >= 3)
  int points = 0;  // maximin Latin hypercube only: the number of Latin runs (and of levels per factor); 0 for others
  int replicates = 1;  // copies of every non-centre point (the whole set repeated within its block)
  // Number of blocks. Box–Behnken: 1, or 3 for k = 4 and 2 for k = 5 (rsm's blocking). CCD: 1 (no blocks), or
  // 1 + 2^b (2^b factorial blocks, split by confounding interactions of 3 or more factors, then one axial block).
  // 2-level factorial: 2^b by the same confounding. 3-level factorial: 1, or 3 for k >= 3 (x1+...+xk mod 3).
  int blocks = 1;
  bool randomize = false;  // shuffle the run order within each block
  uint64_t seed = 0;       // run-order seed (splitmix64 + Fisher–Yates; see core/designs/run_order.h)
};

struct DesignRun {
  int std_order = 0;  // 1-based standard order over the whole design (blocks in order)
  int run_order = 0;  // 1-based run order; blocks stay contiguous and in order; == std_order when not randomised
  int block = 1;      // 1-based block
  std::vector<double> coded;  // one coded setting per factor
  PointType point_type = PointType::kFactorial;
};

struct Design {
  DesignSpec spec;
  std::vector<DesignRun> runs;  // in standard order: runs[i].std_order == i + 1
  int blocks = 1;
  // CCD: axial distance relative to the factorial points (before the inscribed scaling); 0 for other types.
  double alpha = 0.0;
  std::string defining_relation;                // "I = ABCDE" for a half fraction; empty otherwise
  std::vector<std::string> block_confounded;    // effects confounded with the factorial blocks, e.g. {"ABC", "ADE", "BCDE"}
};

// Builds the design `spec` describes. InvalidArgument names the bad field (k out of range for the type, negative
// centre points, a block count the type cannot make without confounding main effects or two-factor interactions,
// fraction or alpha options that do not apply, ...).
StatusOr<Design> GenerateDesign(const DesignSpec& spec);

}  // namespace fieldtune
