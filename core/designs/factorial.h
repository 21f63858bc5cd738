// 2-level and 3-level full factorials, the 2-level half fraction, and their blocking by confounding; the factorial
// part is shared with the central composite design. Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/design.h"

namespace fieldtune {

// Coded level (-1 or +1) of factor `j` in run `index` (0-based) of a 2-level design in standard (Yates) order:
// the first factor changes fastest, as R expand.grid and Design-Expert list it.
inline double YatesSign(int index, int j) { return ((index >> j) & 1) ? 1.0 : -1.0; }

// The points of 2^k (kFull) or of 2^(k-1) with the last factor = product of the others (kHalf), in standard order.
std::vector<std::vector<double>> TwoLevelPoints(int k, Fraction fraction);

// Letters of the factors in `word` (bit j = factor j), e.g. 0b111 -> "ABC".
std::string EffectWord(uint32_t word);

// Splits two-level points into `num_blocks` (a power of 2) blocks by confounding interactions with blocks. The
// generators are chosen so that every effect confounded with blocks (taking the aliases of a half fraction into
// account) has 3 or more letters, maximising the shortest such word and then minimising how many words have that
// length. Returns the 0-based block of each point, blocks numbered by first appearance in `points`, and the
// confounded words in `confounded`. InvalidArgument when no such split exists.
StatusOr<std::vector<int>> BlockTwoLevel(const std::vector<std::vector<double>>& points, int k, Fraction fraction,
                                         int num_blocks, std::vector<std::string>* confounded);

// Appends `count` centre runs (all factors 0) in `block` (1-based).
void AppendCentreRuns(int k, int count, int block, std::vector<DesignRun>* runs);

StatusOr<Design> GenerateFactorial2Level(const DesignSpec& spec);
StatusOr<Design> GenerateFactorial3Level(const DesignSpec& spec);

}  // namespace fieldtune
