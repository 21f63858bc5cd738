// Box–Behnken designs for 3..7 factors from the Box & Behnken (1960) tables, laid out as R rsm::bbd (and
// Design-Expert for k = 3) list them. Pure functions; thread-safe.
#pragma once

#include <vector>

#include "core/design.h"

namespace fieldtune {

// The factor groups (0-based) of the BBD table for k factors: pairs for k = 3, 4, 5, triples for k = 6, 7, in
// rsm::bbd's order. Each group contributes a 2^2 or 2^3 factorial at +-1 (first factor of the group fastest) with
// the other factors at 0. Empty for k outside 3..7.
std::vector<std::vector<int>> BoxBehnkenGroups(int k);

// Groups per block when blocked (rsm::bbd): k = 4 -> 3 blocks of 2 groups, k = 5 -> 2 blocks of 5 groups.
// 0 when the design cannot be blocked.
int BoxBehnkenGroupsPerBlock(int k, int blocks);

StatusOr<Design> GenerateBoxBehnken(const DesignSpec& spec);

}  // namespace fieldtune
