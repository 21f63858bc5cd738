// Tests for core/designs/factorial: 2^k and 3^k counts and standard order, the half fraction's defining relation,
// blocking by confounding (exact orthogonality identities) and centre points.
#include "core/designs/factorial.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/design.h"
#include "tests/unit/core/design_matrix_util.h"

namespace fieldtune {
namespace {

constexpr double kIdentity = 1e-9;  // algebraic identities evaluated in floating point

StatusOr<Design> Make(DesignType type, int k, int centre_points = 0, int blocks = 1,
                      Fraction fraction = Fraction::kFull) {
  DesignSpec spec;
  spec.type = type;
  spec.k = k;
  spec.centre_points = centre_points;
  spec.blocks = blocks;
  spec.fraction = fraction;
  return GenerateDesign(spec);
}

TEST(Factorial2LevelTest, FullFactorialHas2ToTheKRunsInYatesOrder) {
  for (int k = 1; k <= 7; ++k) {
    StatusOr<Design> design = Make(DesignType::kFactorial2Level, k, 3);
    ASSERT_TRUE(design.ok()) << design.status().ToString();
    const int n = 1 << k;
    ASSERT_EQ(design->runs.size(), static_cast<size_t>(n + 3)) << "k = " << k;
    std::set<std::vector<double>> distinct;
    for (int i = 0; i < n; ++i) {
      const DesignRun& run = design->runs[i];
      EXPECT_EQ(run.point_type, PointType::kFactorial);
      // Standard (Yates) order, first factor fastest: factor j is +1 when bit j of (std order - 1) is set.
      for (int j = 0; j < k; ++j) EXPECT_EQ(run.coded[j], ((i >> j) & 1) ? 1.0 : -1.0) << "k " << k << " run " << i;
      distinct.insert(run.coded);
    }
    EXPECT_EQ(distinct.size(), static_cast<size_t>(n));
    for (int i = n; i < n + 3; ++i) {
      EXPECT_EQ(design->runs[i].point_type, PointType::kCentre);
      EXPECT_EQ(design->runs[i].coded, std::vector<double>(k, 0.0));
    }
    EXPECT_TRUE(design->defining_relation.empty());
  }
}

TEST(Factorial2LevelTest, HalfFractionSatisfiesIEqualsTheHighestInteraction) {
  for (int k = 3; k <= 7; ++k) {
    StatusOr<Design> design = Make(DesignType::kFactorial2Level, k, 0, 1, Fraction::kHalf);
    ASSERT_TRUE(design.ok()) << design.status().ToString();
    ASSERT_EQ(design->runs.size(), static_cast<size_t>(1 << (k - 1))) << "k = " << k;
    std::string word;
    for (int j = 0; j < k; ++j) word += static_cast<char>('A' + j);
    EXPECT_EQ(design->defining_relation, "I = " + word);
    std::set<std::vector<double>> distinct;
    for (const DesignRun& run : design->runs) {
      double product = 1.0;
      for (double x : run.coded) product *= x;
      EXPECT_EQ(product, 1.0) << "k = " << k << " std " << run.std_order;
      distinct.insert(run.coded);
    }
    EXPECT_EQ(distinct.size(), design->runs.size());
  }
  // Resolution V for k = 5: main effects and two-factor interactions are mutually orthogonal (X'X = N I).
  StatusOr<Design> half5 = Make(DesignType::kFactorial2Level, 5, 0, 1, Fraction::kHalf);
  ASSERT_TRUE(half5.ok());
  const Eigen::MatrixXd x = testing::ModelMatrix(*half5, ModelOrder::kTwoFactorInteraction);
  const Eigen::MatrixXd expected = 16.0 * Eigen::MatrixXd::Identity(x.cols(), x.cols());
  EXPECT_NEAR((x.transpose() * x - expected).cwiseAbs().maxCoeff(), 0.0, kIdentity);
}

TEST(Factorial2LevelTest, BlocksConfoundOnlyHighOrderInteractions) {
  // 2^3 in 2 blocks confounds ABC (Montgomery, Design and Analysis of Experiments, sec. 7.4).
  StatusOr<Design> two = Make(DesignType::kFactorial2Level, 3, 1, 2);
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  EXPECT_EQ(two->block_confounded, std::vector<std::string>{"ABC"});
  ASSERT_EQ(two->runs.size(), 10u);
  for (const DesignRun& run : two->runs) {
    if (run.point_type == PointType::kCentre) continue;
    const double abc = run.coded[0] * run.coded[1] * run.coded[2];
    EXPECT_EQ(run.block, abc < 0 ? 1 : 2) << "std " << run.std_order;  // block 1 holds std run 1 (ABC = -1)
  }
  EXPECT_NEAR(testing::MaxBlockModelCrossProduct(*two, ModelOrder::kTwoFactorInteraction), 0.0, kIdentity);

  // 2^5 in 4 blocks of 8: three confounded words, each of 3 or more letters; blocks orthogonal to the 2FI model.
  StatusOr<Design> four = Make(DesignType::kFactorial2Level, 5, 0, 4);
  ASSERT_TRUE(four.ok()) << four.status().ToString();
  ASSERT_EQ(four->block_confounded.size(), 3u);
  for (const std::string& word : four->block_confounded) EXPECT_GE(word.size(), 3u) << word;
  std::vector<int> sizes(5, 0);
  for (const DesignRun& run : four->runs) ++sizes[run.block];
  EXPECT_EQ(sizes, (std::vector<int>{0, 8, 8, 8, 8}));
  EXPECT_NEAR(testing::MaxBlockModelCrossProduct(*four, ModelOrder::kTwoFactorInteraction), 0.0, kIdentity);

  // 2^3 in 4 blocks must confound a two-factor interaction: refused.
  StatusOr<Design> bad = Make(DesignType::kFactorial2Level, 3, 0, 4);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Make(DesignType::kFactorial2Level, 4, 0, 3).status().code(), StatusCode::kInvalidArgument);
}

TEST(Factorial3LevelTest, FullFactorialHas3ToTheKRuns) {
  for (int k = 1; k <= 5; ++k) {
    StatusOr<Design> design = Make(DesignType::kFactorial3Level, k, 2);
    ASSERT_TRUE(design.ok()) << design.status().ToString();
    int n = 1;
    for (int j = 0; j < k; ++j) n *= 3;
    ASSERT_EQ(design->runs.size(), static_cast<size_t>(n + 2)) << "k = " << k;
    std::set<std::vector<double>> distinct;
    int centres = 0;
    for (int i = 0; i < n; ++i) {
      const DesignRun& run = design->runs[i];
      int rest = i;
      for (int j = 0; j < k; ++j, rest /= 3) EXPECT_EQ(run.coded[j], rest % 3 - 1.0) << "k " << k << " run " << i;
      distinct.insert(run.coded);
      centres += run.point_type == PointType::kCentre ? 1 : 0;
    }
    EXPECT_EQ(distinct.size(), static_cast<size_t>(n));
    EXPECT_EQ(centres, 1);  // the grid's own centre
    EXPECT_EQ(design->runs[n].point_type, PointType::kCentre);
  }
}

TEST(Factorial3LevelTest, ThreeBlocksAreOrthogonalToTheQuadratic) {
  // 3^3 in 3 blocks of 9 by x1 + x2 + x3 (mod 3): every pair of factors takes all 9 level pairs in each block.
  StatusOr<Design> design = Make(DesignType::kFactorial3Level, 3, 1, 3);
  ASSERT_TRUE(design.ok()) << design.status().ToString();
  ASSERT_EQ(design->runs.size(), 30u);
  std::vector<int> sizes(4, 0);
  for (const DesignRun& run : design->runs) ++sizes[run.block];
  EXPECT_EQ(sizes, (std::vector<int>{0, 10, 10, 10}));
  EXPECT_NEAR(testing::MaxBlockModelCrossProduct(*design, ModelOrder::kQuadratic), 0.0, kIdentity);
  EXPECT_EQ(Make(DesignType::kFactorial3Level, 2, 0, 3).status().code(), StatusCode::kInvalidArgument);
}

TEST(FactorialTest, ReplicatesAndInvalidSpecs) {
  DesignSpec spec;
  spec.type = DesignType::kFactorial2Level;
  spec.k = 2;
  spec.replicates = 3;
  spec.centre_points = 2;
  StatusOr<Design> design = GenerateDesign(spec);
  ASSERT_TRUE(design.ok());
  ASSERT_EQ(design->runs.size(), 14u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(design->runs[i].coded, design->runs[i + 4].coded);
    EXPECT_EQ(design->runs[i].coded, design->runs[i + 8].coded);
  }
  EXPECT_EQ(Make(DesignType::kFactorial2Level, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Make(DesignType::kFactorial2Level, 11).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Make(DesignType::kFactorial2Level, 2, 0, 1, Fraction::kHalf).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(Make(DesignType::kFactorial3Level, 3, 0, 1, Fraction::kHalf).status().code(),
            StatusCode::kInvalidArgument);
  spec.replicates = 0;
  EXPECT_EQ(GenerateDesign(spec).status().code(), StatusCode::kInvalidArgument);
}

TEST(DesignNamesTest, RegistryNamesRoundTrip) {
  for (DesignType type : {DesignType::kBoxBehnken, DesignType::kCentralComposite, DesignType::kFactorial2Level,
                          DesignType::kFactorial3Level}) {
    StatusOr<DesignType> parsed = ParseDesignType(DesignTypeName(type));
    ASSERT_TRUE(parsed.ok()) << DesignTypeName(type);
    EXPECT_EQ(*parsed, type);
  }
  EXPECT_STREQ(DesignTypeName(DesignType::kBoxBehnken), "box_behnken");
  EXPECT_FALSE(ParseDesignType("latin_square").ok());
  for (AlphaKind kind : {AlphaKind::kRotatable, AlphaKind::kOrthogonal, AlphaKind::kSpherical,
                         AlphaKind::kFaceCentred, AlphaKind::kCustom}) {
    StatusOr<AlphaKind> parsed = ParseAlphaKind(AlphaKindName(kind));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, kind);
  }
  EXPECT_EQ(*ParseFraction("half"), Fraction::kHalf);
  EXPECT_STREQ(PointTypeName(PointType::kEdge), "edge");
  EXPECT_STREQ(PointTypeName(PointType::kCentre), "centre");
}

}  // namespace
}  // namespace fieldtune
