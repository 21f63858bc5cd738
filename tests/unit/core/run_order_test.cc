// Tests for core/designs/run_order: the splitmix64 reference stream and seeded, per-block run orders.
#include "core/designs/run_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/design.h"

namespace fieldtune {
namespace {

TEST(SplitMix64Test, MatchesTheReferenceStreamForSeed1234567) {
  // Rosetta Code, "Pseudo-random numbers/Splitmix64": the first five outputs of splitmix64 seeded with 1234567.
  const uint64_t kExpected[] = {6457827717110365317ULL, 3203168211198807973ULL, 9817491932198370423ULL,
                                4593380528125082431ULL, 16408922859458223821ULL};
  SplitMix64 rng(1234567);
  for (uint64_t expected : kExpected) EXPECT_EQ(rng.Next(), expected);
}

TEST(SplitMix64Test, BelowStaysInRangeAndHitsEveryValue) {
  SplitMix64 rng(42);
  std::vector<int> seen(7, 0);
  for (int i = 0; i < 700; ++i) {
    const uint64_t v = rng.Below(7);
    ASSERT_LT(v, 7u);
    ++seen[v];
  }
  for (int count : seen) EXPECT_GT(count, 0);
  EXPECT_EQ(rng.Below(1), 0u);
}

TEST(ShuffleTest, FisherYatesFromSplitMix64IsAPermutationAndReproducible) {
  std::vector<int> a(17), b(17);
  std::iota(a.begin(), a.end(), 0);
  std::iota(b.begin(), b.end(), 0);
  SplitMix64 r1(2024), r2(2024);
  Shuffle(a, r1);
  Shuffle(b, r2);
  EXPECT_EQ(a, b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> identity(17);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(sorted, identity);
  EXPECT_NE(a, identity);
}

TEST(AssignRunOrderTest, WithoutRandomisationRunOrderIsStandardOrder) {
  const std::vector<int> blocks = {1, 1, 1, 2, 2, 3};
  const std::vector<int> order = AssignRunOrder(blocks, false, 99);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3, 4, 5, 6}));
}

TEST(AssignRunOrderTest, RandomisesWithinBlocksOnly) {
  std::vector<int> blocks;
  for (int b = 1; b <= 3; ++b) blocks.insert(blocks.end(), 10, b);
  const std::vector<int> order = AssignRunOrder(blocks, true, 7);
  for (int b = 0; b < 3; ++b) {
    std::vector<int> in_block(order.begin() + 10 * b, order.begin() + 10 * (b + 1));
    std::sort(in_block.begin(), in_block.end());
    for (int i = 0; i < 10; ++i) EXPECT_EQ(in_block[i], 10 * b + i + 1) << "block " << b + 1;
  }
}

// Design-level properties: a seeded run order is a permutation, reproducible, seed-dependent, and leaves the
// standard order (and the settings listed in it) unchanged.
TEST(GenerateDesignRunOrderTest, SeededRunOrderIsAReproduciblePermutation) {
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  spec.k = 3;
  spec.centre_points = 5;
  const StatusOr<Design> plain = GenerateDesign(spec);
  spec.randomize = true;
  spec.seed = 20220509;
  const StatusOr<Design> first = GenerateDesign(spec);
  const StatusOr<Design> again = GenerateDesign(spec);
  spec.seed = 20220510;
  const StatusOr<Design> other = GenerateDesign(spec);
  ASSERT_TRUE(plain.ok() && first.ok() && again.ok() && other.ok());
  const size_t n = plain->runs.size();
  ASSERT_EQ(n, 17u);
  std::vector<int> order_first, order_again, order_other;
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(first->runs[i].std_order, static_cast<int>(i) + 1);
    EXPECT_EQ(first->runs[i].coded, plain->runs[i].coded) << "std order " << i + 1;
    EXPECT_EQ(plain->runs[i].run_order, plain->runs[i].std_order);
    order_first.push_back(first->runs[i].run_order);
    order_again.push_back(again->runs[i].run_order);
    order_other.push_back(other->runs[i].run_order);
  }
  EXPECT_EQ(order_first, order_again);
  EXPECT_NE(order_first, order_other);
  std::vector<int> sorted = order_first;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(sorted[i], static_cast<int>(i) + 1);
  std::vector<int> identity(n);
  std::iota(identity.begin(), identity.end(), 1);
  EXPECT_NE(order_first, identity);
}

TEST(GenerateDesignRunOrderTest, BlockedDesignKeepsEachBlockInItsOwnRunRange) {
  // CCD for 3 factors in 3 blocks (2 factorial blocks + axial): each block's run orders are the block's own range.
  DesignSpec spec;
  spec.type = DesignType::kCentralComposite;
  spec.k = 3;
  spec.blocks = 3;
  spec.centre_points = 2;
  spec.axial_centre_points = 2;
  spec.alpha_kind = AlphaKind::kOrthogonal;
  spec.randomize = true;
  spec.seed = 5;
  const StatusOr<Design> design = GenerateDesign(spec);
  ASSERT_TRUE(design.ok()) << design.status().ToString();
  ASSERT_EQ(design->runs.size(), 20u);
  bool shuffled = false;
  for (int b = 1; b <= 3; ++b) {
    int first_std = 0, last_std = 0;
    std::vector<int> orders;
    for (const DesignRun& run : design->runs) {
      if (run.block != b) continue;
      if (first_std == 0) first_std = run.std_order;
      last_std = run.std_order;
      orders.push_back(run.run_order);
      shuffled = shuffled || run.run_order != run.std_order;
    }
    std::sort(orders.begin(), orders.end());
    ASSERT_EQ(static_cast<int>(orders.size()), last_std - first_std + 1) << "block " << b;
    for (size_t i = 0; i < orders.size(); ++i) EXPECT_EQ(orders[i], first_std + static_cast<int>(i)) << "block " << b;
  }
  EXPECT_TRUE(shuffled);
}

}  // namespace
}  // namespace fieldtune
