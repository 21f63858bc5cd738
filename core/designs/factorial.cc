// 2-level and 3-level factorials, the half fraction and blocking by confounded interactions.
#include "core/designs/factorial.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <map>

#include "core/factor.h"

namespace fieldtune {
namespace {

constexpr int kMaxFactorsTwoLevel = 10;   // 1024 runs
constexpr int kMaxFactorsThreeLevel = 6;  // 729 runs
constexpr int kMaxFactorsBlocked = 8;     // keeps the exhaustive generator search small
constexpr int kMaxGenerators = 3;         // at most 8 factorial blocks
constexpr int kMinConfoundedLength = 3;   // blocks never confound main effects or two-factor interactions

// Length of the shortest member of the alias class of `word` (a half fraction aliases w with w * ABC...K).
int EffectiveLength(uint32_t word, int k, Fraction fraction) {
  const int length = std::popcount(word);
  if (fraction == Fraction::kFull) return length;
  const uint32_t full = (1u << k) - 1u;
  return std::min(length, std::popcount(word ^ full));
}

// The member of the alias class used for display: the shorter one, else the one without the last factor.
uint32_t DisplayWord(uint32_t word, int k, Fraction fraction) {
  if (fraction == Fraction::kFull) return word;
  const uint32_t full = (1u << k) - 1u;
  const uint32_t other = word ^ full;
  if (std::popcount(other) != std::popcount(word)) return std::popcount(other) < std::popcount(word) ? other : word;
  return (word >> (k - 1)) & 1u ? other : word;
}

double WordProduct(const std::vector<double>& point, uint32_t word) {
  double product = 1.0;
  for (size_t j = 0; j < point.size(); ++j) {
    if ((word >> j) & 1u) product *= point[j];
  }
  return product;
}

// Every non-identity product of the generators, in the order bitmask 1 .. 2^g - 1 of generator subsets.
std::vector<uint32_t> GeneratedGroup(const std::vector<uint32_t>& generators) {
  std::vector<uint32_t> group;
  for (uint32_t subset = 1; subset < (1u << generators.size()); ++subset) {
    uint32_t word = 0;
    for (size_t g = 0; g < generators.size(); ++g) {
      if ((subset >> g) & 1u) word ^= generators[g];
    }
    group.push_back(word);
  }
  return group;
}

struct GroupScore {
  int shortest = -1;       // length of the shortest confounded word (higher is better)
  int shortest_count = 0;  // how many have that length (fewer is better)
  bool BetterThan(const GroupScore& other) const {
    if (shortest != other.shortest) return shortest > other.shortest;
    return shortest_count < other.shortest_count;
  }
};

GroupScore Score(const std::vector<uint32_t>& generators, int k, Fraction fraction) {
  GroupScore score;
  for (uint32_t word : GeneratedGroup(generators)) {
    const int length = EffectiveLength(word, k, fraction);
    if (score.shortest < 0 || length < score.shortest) {
      score.shortest = length;
      score.shortest_count = 1;
    } else if (length == score.shortest) {
      ++score.shortest_count;
    }
  }
  return score;
}

// Exhaustive search over generator sets drawn from `candidates` (first best set in lexicographic order wins).
void Search(const std::vector<uint32_t>& candidates, int k, Fraction fraction, int remaining, size_t start,
            std::vector<uint32_t>* current, std::vector<uint32_t>* best, GroupScore* best_score) {
  if (remaining == 0) {
    GroupScore score = Score(*current, k, fraction);
    if (score.BetterThan(*best_score)) {
      *best_score = score;
      *best = *current;
    }
    return;
  }
  for (size_t i = start; i < candidates.size(); ++i) {
    current->push_back(candidates[i]);
    Search(candidates, k, fraction, remaining - 1, i + 1, current, best, best_score);
    current->pop_back();
  }
}

// Lays out `points` block by block: each block's points in standard order, repeated `replicates` times, then
// `centre_points` centre runs.
std::vector<DesignRun> LayOutBlocks(const std::vector<std::vector<double>>& points, const std::vector<int>& block_of,
                                    int num_blocks, int replicates, int centre_points, PointType type) {
  const int k = points.empty() ? 0 : static_cast<int>(points[0].size());
  std::vector<DesignRun> runs;
  for (int b = 0; b < num_blocks; ++b) {
    for (int r = 0; r < replicates; ++r) {
      for (size_t i = 0; i < points.size(); ++i) {
        if (block_of[i] != b) continue;
        DesignRun run;
        run.block = b + 1;
        run.coded = points[i];
        const bool centre = std::all_of(points[i].begin(), points[i].end(), [](double x) { return x == 0.0; });
        run.point_type = centre ? PointType::kCentre : type;
        runs.push_back(std::move(run));
      }
    }
    AppendCentreRuns(k, centre_points, b + 1, &runs);
  }
  return runs;
}

bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

}  // namespace

std::vector<std::vector<double>> TwoLevelPoints(int k, Fraction fraction) {
  const int base = fraction == Fraction::kHalf ? k - 1 : k;
  std::vector<std::vector<double>> points(static_cast<size_t>(1) << base, std::vector<double>(k));
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    double product = 1.0;
    for (int j = 0; j < base; ++j) {
      points[i][j] = YatesSign(i, j);
      product *= points[i][j];
    }
    if (fraction == Fraction::kHalf) points[i][k - 1] = product;
  }
  return points;
}

std::string EffectWord(uint32_t word) {
  std::string name;
  for (int j = 0; j < 26; ++j) {
    if ((word >> j) & 1u) name += FactorLetter(j);
  }
  return name;
}

StatusOr<std::vector<int>> BlockTwoLevel(const std::vector<std::vector<double>>& points, int k, Fraction fraction,
                                         int num_blocks, std::vector<std::string>* confounded) {
  confounded->clear();
  if (num_blocks == 1) return std::vector<int>(points.size(), 0);
  if (!IsPowerOfTwo(num_blocks) || num_blocks > (1 << kMaxGenerators)) {
    return InvalidArgumentError("blocks: a 2-level factorial part splits into 2, 4 or 8 blocks, not " +
                                std::to_string(num_blocks));
  }
  if (k > kMaxFactorsBlocked) {
    return InvalidArgumentError("blocks: blocking is supported for at most " + std::to_string(kMaxFactorsBlocked) +
                                " factors");
  }
  const int generators = std::countr_zero(static_cast<unsigned>(num_blocks));
  const uint32_t full = (1u << k) - 1u;
  std::vector<uint32_t> candidates;
  for (uint32_t word = 1; word <= full; ++word) {
    // One member per alias class: for a half fraction, the one without the last factor.
    if (fraction == Fraction::kHalf && ((word >> (k - 1)) & 1u)) continue;
    if (EffectiveLength(word, k, fraction) >= kMinConfoundedLength) candidates.push_back(word);
  }
  std::stable_sort(candidates.begin(), candidates.end(), [&](uint32_t a, uint32_t b) {
    return EffectiveLength(a, k, fraction) > EffectiveLength(b, k, fraction);
  });
  std::vector<uint32_t> current, best;
  GroupScore best_score;
  Search(candidates, k, fraction, generators, 0, &current, &best, &best_score);
  if (best.empty() || best_score.shortest < kMinConfoundedLength) {
    return InvalidArgumentError("blocks: " + std::to_string(num_blocks) + " blocks of this " + std::to_string(k) +
                                "-factor factorial would confound a main effect or a two-factor interaction");
  }
  for (uint32_t word : GeneratedGroup(best)) confounded->push_back(EffectWord(DisplayWord(word, k, fraction)));

  std::map<uint32_t, int> block_of_signature;
  std::vector<int> block_of(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    uint32_t signature = 0;
    for (size_t g = 0; g < best.size(); ++g) {
      if (WordProduct(points[i], best[g]) < 0) signature |= 1u << g;
    }
    auto it = block_of_signature.emplace(signature, static_cast<int>(block_of_signature.size())).first;
    block_of[i] = it->second;
  }
  assert(static_cast<int>(block_of_signature.size()) == num_blocks);
  return block_of;
}

void AppendCentreRuns(int k, int count, int block, std::vector<DesignRun>* runs) {
  for (int i = 0; i < count; ++i) {
    DesignRun run;
    run.block = block;
    run.coded.assign(k, 0.0);
    run.point_type = PointType::kCentre;
    runs->push_back(std::move(run));
  }
}

StatusOr<Design> GenerateFactorial2Level(const DesignSpec& spec) {
  if (spec.k < 1 || spec.k > kMaxFactorsTwoLevel) {
    return InvalidArgumentError("k: a 2-level factorial needs 1 to " + std::to_string(kMaxFactorsTwoLevel) +
                                " factors, not " + std::to_string(spec.k));
  }
  if (spec.fraction == Fraction::kHalf && spec.k < 3) {
    return InvalidArgumentError("fraction: a half fraction needs at least 3 factors");
  }
  Design design;
  const std::vector<std::vector<double>> points = TwoLevelPoints(spec.k, spec.fraction);
  StatusOr<std::vector<int>> block_of =
      BlockTwoLevel(points, spec.k, spec.fraction, spec.blocks, &design.block_confounded);
  if (!block_of.ok()) return block_of.status();
  design.runs = LayOutBlocks(points, *block_of, spec.blocks, spec.replicates, spec.centre_points,
                             PointType::kFactorial);
  design.blocks = spec.blocks;
  if (spec.fraction == Fraction::kHalf) design.defining_relation = "I = " + EffectWord((1u << spec.k) - 1u);
  return design;
}

StatusOr<Design> GenerateFactorial3Level(const DesignSpec& spec) {
  if (spec.k < 1 || spec.k > kMaxFactorsThreeLevel) {
    return InvalidArgumentError("k: a 3-level factorial needs 1 to " + std::to_string(kMaxFactorsThreeLevel) +
                                " factors, not " + std::to_string(spec.k));
  }
  if (spec.fraction != Fraction::kFull) return InvalidArgumentError("fraction: a 3-level factorial is always full");
  if (spec.blocks != 1 && !(spec.blocks == 3 && spec.k >= 3)) {
    return InvalidArgumentError("blocks: a 3-level factorial has 1 block, or 3 when k >= 3, not " +
                                std::to_string(spec.blocks));
  }
  int count = 1;
  for (int j = 0; j < spec.k; ++j) count *= 3;
  std::vector<std::vector<double>> points(count, std::vector<double>(spec.k));
  std::vector<int> block_of(count, 0);
  std::map<int, int> block_of_residue;
  for (int i = 0; i < count; ++i) {
    int rest = i, digit_sum = 0;
    for (int j = 0; j < spec.k; ++j) {  // first factor fastest; digit 0, 1, 2 = coded -1, 0, +1
      const int digit = rest % 3;
      rest /= 3;
      points[i][j] = digit - 1.0;
      digit_sum += digit;
    }
    if (spec.blocks == 3) {
      // Confounds the (AB...K) component x1 + ... + xk (mod 3) with blocks (Montgomery, 3^k in 3 blocks).
      block_of[i] = block_of_residue.emplace(digit_sum % 3, static_cast<int>(block_of_residue.size())).first->second;
    }
  }
  Design design;
  design.runs = LayOutBlocks(points, block_of, spec.blocks, spec.replicates, spec.centre_points,
                             PointType::kFactorial);
  design.blocks = spec.blocks;
  if (spec.blocks == 3) design.block_confounded = {EffectWord((1u << spec.k) - 1u)};
  return design;
}

}  // namespace fieldtune
