// Maximin Latin hypercube designs: n runs in k factors, each factor at n equally spaced coded levels from -1 to +1
// used once each, arranged to keep the runs as far apart as possible. Deterministic; pure functions; thread-safe.
//
// Why a study whose next runs a surrogate chooses (core/suggest.h) should start from one: the classical response
// surface designs (Box–Behnken, central composite, 3^k) are built to estimate a quadratic with few runs, so they put
// every factor at 3 or 5 levels and the runs on a few shells (a Box–Behnken: the edge midpoints and the centre). A
// feature narrower than their spacing - a peak between the edge midpoints, a threshold in one factor - leaves no mark on
// those runs; the surrogate then sees a smooth quadratic, its posterior shows no promise there, and an acquisition
// that explores where the posterior promises never looks. A Latin hypercube sets each factor at n distinct levels, so
// every one-factor feature is bracketed to within 2/(n-1) coded units from the start, and the maximin arrangement
// leaves no part of the cube (interior, octants, faces) far from a run. With n above the model's term count (10 for a
// quadratic in 3 factors) the runs generically still estimate the full quadratic (tests/unit/core checks 12 runs and
// the centre for k = 3), so the surrogate's mean is the study's model from the start.
#pragma once

#include <vector>

#include "core/design.h"

namespace fieldtune {

// The level arrangement of a maximin Latin hypercube: points[i][j] in 0 .. n-1 is the level of factor j in run i;
// every column is a permutation of 0 .. n-1, and column 0 is the identity (runs listed by the first factor's level).
// The columns 1 .. k-1 are chosen by pairwise-exchange descent on the Morris–Mitchell criterion
// phi_p = (sum over pairs of d^-p)^(1/p) with p = kMaximinPhiP (Euclidean distance on the level grid), from a fixed
// set of seeded starting permutations, keeping the best: so the smallest pairwise distance is as large as the search
// finds, and among equals the number of pairs at it is small. `centre` says where the design's centre point is.
// Requires 1 <= k, 2 <= n.
enum class LatinCentre {
  kNone,    // no centre run: only the n runs' distances count
  kAvoid,   // a centre run outside the n (appended by the caller) counts in the distances, so the runs keep off it
};
std::vector<std::vector<int>> MaximinLatinHypercubeLevels(int k, int n, LatinCentre centre);

// Coded value of level `level` of `n`: -1 + 2 level / (n - 1).
double LatinLevelCoded(int level, int n);

// The design of spec.points Latin runs in spec.k factors (listed by the first factor's level; each copied
// spec.replicates times), then spec.centre_points centre runs, which the Latin runs keep off (LatinCentre::kAvoid).
// InvalidArgument for k outside 1..kMaxLatinFactors, points outside 2..kMaxLatinPoints, blocks or a fraction.
constexpr int kMaxLatinFactors = 12;  // the most factors a study has (server/codec)
// The most Latin runs: a start for a study whose surrogate chooses the rest (a field season is tens of trials), and
// small enough that the exchange search for 12 factors stays near a second.
constexpr int kMaxLatinPoints = 50;
StatusOr<Design> GenerateMaximinLatinHypercube(const DesignSpec& spec);

}  // namespace fieldtune
