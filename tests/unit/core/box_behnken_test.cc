// Tests for core/designs/box_behnken: the standard tables (Design-Expert / R rsm::bbd), the seed study's design,
// rsm::varfcn on the 3-factor design, and the structure and blocks of the 4- to 7-factor tables.
#include "core/designs/box_behnken.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "core/design.h"
#include "tests/unit/core/design_matrix_util.h"

namespace fieldtune {
namespace {

constexpr double kExact = 1e-12;       // coded settings are exact small integers
constexpr double kPrinted9 = 1e-8;     // reference values printed with 9 decimals
constexpr double kIdentity = 1e-9;     // algebraic identities evaluated in floating point

Design MakeBbd(int k, int centre_points, int blocks = 1) {
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  spec.k = k;
  spec.centre_points = centre_points;
  spec.blocks = blocks;
  StatusOr<Design> design = GenerateDesign(spec);
  EXPECT_TRUE(design.ok()) << design.status().ToString();
  return std::move(design).value();
}

int NonZeroCount(const DesignRun& run) {
  int count = 0;
  for (double x : run.coded) count += x != 0.0 ? 1 : 0;
  return count;
}

TEST(BoxBehnkenTest, ThreeFactorStandardOrderMatchesDesignExpertAndRsm) {
  // Design-Expert's 3-factor BBD standard order (Stat-Ease dexpy, dexpy/data/BB_03.csv, commit e79f262), followed by
  // 5 centre points; identical to R rsm 2.10.6 bbd(3, n0 = 5, randomize = FALSE).
  const double kTable[17][3] = {{-1, -1, 0}, {1, -1, 0}, {-1, 1, 0}, {1, 1, 0}, {-1, 0, -1}, {1, 0, -1},
                                {-1, 0, 1},  {1, 0, 1},  {0, -1, -1}, {0, 1, -1}, {0, -1, 1}, {0, 1, 1},
                                {0, 0, 0},   {0, 0, 0},  {0, 0, 0},   {0, 0, 0},  {0, 0, 0}};
  const Design design = MakeBbd(3, 5);
  ASSERT_EQ(design.runs.size(), 17u);
  for (int i = 0; i < 17; ++i) {
    const DesignRun& run = design.runs[i];
    EXPECT_EQ(run.std_order, i + 1);
    EXPECT_EQ(run.run_order, i + 1);
    EXPECT_EQ(run.block, 1);
    EXPECT_EQ(run.point_type, i < 12 ? PointType::kEdge : PointType::kCentre) << "std order " << i + 1;
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(run.coded[j], kTable[i][j], kExact) << "std order " << i + 1 << " factor " << j;
    }
  }
  EXPECT_EQ(design.blocks, 1);
  EXPECT_EQ(design.alpha, 0.0);
}

TEST(BoxBehnkenTest, EqualsTheSeedStudyDesign) {
  // tests/data/tea_bbd.csv: the seed paper's Table 2 in Design-Expert standard order (A omega, B theta, C lM).
  // Its levels are read as coded -1 / 0 / +1 (omega's 3.00 is the paper's rounded centre).
  const std::map<double, double> kOmega = {{2.62, -1}, {3.00, 0}, {3.39, 1}};
  const std::map<double, double> kTheta = {{140, -1}, {155, 0}, {170, 1}};
  const std::map<double, double> kLm = {{40, -1}, {49, 0}, {58, 1}};
  std::ifstream in(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv");
  ASSERT_TRUE(in.good());
  const Design design = MakeBbd(3, 5);
  std::string line;
  bool header = true;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::stringstream fields(line);
    std::string cell;
    std::vector<double> values;
    while (std::getline(fields, cell, ',')) values.push_back(std::stod(cell));
    ASSERT_EQ(values.size(), 5u) << line;
    const int std_order = static_cast<int>(values[0]);
    ASSERT_GE(std_order, 1);
    ASSERT_LE(std_order, 17);
    const DesignRun& run = design.runs[std_order - 1];
    EXPECT_EQ(run.std_order, std_order);
    EXPECT_NEAR(run.coded[0], kOmega.at(values[1]), kExact) << "std " << std_order;
    EXPECT_NEAR(run.coded[1], kTheta.at(values[2]), kExact) << "std " << std_order;
    EXPECT_NEAR(run.coded[2], kLm.at(values[3]), kExact) << "std " << std_order;
    ++rows;
  }
  EXPECT_EQ(rows, 17);
}

TEST(BoxBehnkenTest, ScaledPredictionVarianceMatchesRsmVarfcn) {
  // R rsm 2.10.6: varfcn(bbd(3, n0 = 5), ~SO(x1, x2, x3), dist = seq(0, 1.5, .25)), directions (1,0,0),
  // (1,1,0)/sqrt2, (1,1,1)/sqrt3; scaled prediction variance N x'(X'X)^-1 x.
  const double kVf[3][7] = {
      {3.400000000, 3.336083984, 3.333593750, 3.960302734, 6.162500000, 11.264990234, 20.971093750},
      {3.400000000, 3.331933594, 3.267187500, 3.624121094, 5.100000000, 8.670996094, 15.592187500},
      {3.400000000, 3.330550130, 3.245052083, 3.512060547, 4.745833333, 7.806331380, 13.799218750}};
  const Design design = MakeBbd(3, 5);
  for (int dir = 0; dir < 3; ++dir) {
    const int nonzero = dir + 1;
    for (int step = 0; step < 7; ++step) {
      const double dist = 0.25 * step;
      std::vector<double> x(3, 0.0);
      for (int j = 0; j < nonzero; ++j) x[j] = dist / std::sqrt(static_cast<double>(nonzero));
      const double vf = testing::ScaledPredictionVariance(design, ModelOrder::kQuadratic, x);
      EXPECT_NEAR(vf, kVf[dir][step], kPrinted9) << "direction " << dir + 1 << " dist " << dist;
    }
  }
  // Scratch numpy (reference file SOURCE 3): a cube corner, never a BBD point, has N*v = 23.1625.
  EXPECT_NEAR(testing::ScaledPredictionVariance(design, ModelOrder::kQuadratic, {1, 1, 1}), 23.1625, kPrinted9);
}

TEST(BoxBehnkenTest, LargerTablesHaveRsmsGroupsAndRunCounts) {
  // R rsm::bbd reference table (1-based factor numbers), k = 4..7; 2^2 (k <= 5) or 2^3 (k >= 6) points per group.
  // k = 6 is Box & Behnken's (1960) table (later rsm releases; an older one had {1,5,6} as the fifth triple).
  const std::map<int, std::vector<std::vector<int>>> kGroups = {
      {4, {{1, 2}, {3, 4}, {1, 4}, {2, 3}, {1, 3}, {2, 4}}},
      {5, {{1, 2}, {1, 3}, {3, 4}, {4, 5}, {2, 5}, {1, 4}, {1, 5}, {2, 3}, {2, 4}, {3, 5}}},
      {6, {{1, 2, 4}, {2, 3, 5}, {3, 4, 6}, {1, 4, 5}, {2, 5, 6}, {1, 3, 6}}},
      {7, {{4, 5, 6}, {1, 6, 7}, {2, 5, 7}, {1, 2, 4}, {3, 4, 7}, {1, 3, 5}, {2, 3, 6}}}};
  const std::map<int, size_t> kEdgeRuns = {{4, 24}, {5, 40}, {6, 48}, {7, 56}};
  constexpr int kCentre = 3;
  for (const auto& [k, groups] : kGroups) {
    const Design design = MakeBbd(k, kCentre);
    ASSERT_EQ(design.runs.size(), kEdgeRuns.at(k) + kCentre) << "k = " << k;
    const int group_size = static_cast<int>(groups[0].size());
    const int per_group = 1 << group_size;
    std::set<std::pair<int, int>> pairs;
    for (size_t g = 0; g < groups.size(); ++g) {
      std::set<std::vector<double>> seen;
      for (int i = 0; i < per_group; ++i) {
        const DesignRun& run = design.runs[g * per_group + i];
        EXPECT_EQ(run.point_type, PointType::kEdge);
        EXPECT_EQ(NonZeroCount(run), group_size) << "k = " << k << " std " << run.std_order;
        for (int f : groups[g]) EXPECT_EQ(std::abs(run.coded[f - 1]), 1.0) << "k = " << k << " std " << run.std_order;
        // rsm expand.grid order: the group's first factor changes fastest.
        for (int j = 0; j < group_size; ++j) {
          EXPECT_EQ(run.coded[groups[g][j] - 1], ((i >> j) & 1) ? 1.0 : -1.0) << "k = " << k << " std " << run.std_order;
        }
        seen.insert(run.coded);
      }
      EXPECT_EQ(seen.size(), static_cast<size_t>(per_group));
      for (int a = 0; a < group_size; ++a) {
        for (int b = a + 1; b < group_size; ++b) pairs.insert({groups[g][a], groups[g][b]});
      }
    }
    EXPECT_EQ(pairs.size(), static_cast<size_t>(k * (k - 1) / 2)) << "every pair of factors shares a group, k = " << k;
    for (size_t i = kEdgeRuns.at(k); i < design.runs.size(); ++i) {
      EXPECT_EQ(design.runs[i].point_type, PointType::kCentre);
      EXPECT_EQ(NonZeroCount(design.runs[i]), 0);
    }
    // The full quadratic is estimable: X'X has full rank.
    const Eigen::MatrixXd x = testing::ModelMatrix(design, ModelOrder::kQuadratic);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(x.transpose() * x);
    EXPECT_EQ(lu.rank(), x.cols()) << "k = " << k;
  }
}

TEST(BoxBehnkenTest, BlocksAsRsmForFourAndFiveFactors) {
  // rsm::bbd(4, n0) blocks: 3 blocks of 2 groups (8 runs) + n0 centre runs each; bbd(5, n0): 2 blocks of 5 groups
  // (20 runs) + n0 centre runs each. Both block orthogonally for the quadratic model (Box & Behnken 1960).
  struct Case {
    int k, blocks, edge_per_block;
  };
  constexpr int kCentre = 2;
  for (const Case& c : {Case{4, 3, 8}, Case{5, 2, 20}}) {
    const Design design = MakeBbd(c.k, kCentre, c.blocks);
    EXPECT_EQ(design.blocks, c.blocks);
    ASSERT_EQ(design.runs.size(), static_cast<size_t>(c.blocks * (c.edge_per_block + kCentre)));
    size_t i = 0;
    for (int b = 1; b <= c.blocks; ++b) {
      for (int e = 0; e < c.edge_per_block; ++e, ++i) {
        EXPECT_EQ(design.runs[i].block, b);
        EXPECT_EQ(design.runs[i].point_type, PointType::kEdge);
      }
      for (int e = 0; e < kCentre; ++e, ++i) {
        EXPECT_EQ(design.runs[i].block, b);
        EXPECT_EQ(design.runs[i].point_type, PointType::kCentre);
      }
    }
    // Same points as the unblocked table, in the same order apart from the centre runs.
    const Design unblocked = MakeBbd(c.k, 0);
    size_t u = 0;
    for (const DesignRun& run : design.runs) {
      if (run.point_type == PointType::kCentre) continue;
      EXPECT_EQ(run.coded, unblocked.runs[u++].coded);
    }
    EXPECT_NEAR(testing::MaxBlockModelCrossProduct(design, ModelOrder::kQuadratic), 0.0, kIdentity) << "k = " << c.k;
  }
}

TEST(BoxBehnkenTest, ReplicatesRepeatTheEdgePointsWithinTheBlock) {
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  spec.k = 3;
  spec.centre_points = 3;
  spec.replicates = 2;
  StatusOr<Design> design = GenerateDesign(spec);
  ASSERT_TRUE(design.ok());
  ASSERT_EQ(design->runs.size(), 27u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(design->runs[i].coded, design->runs[i + 12].coded);
}

TEST(BoxBehnkenTest, RejectsWhatTheTablesDoNotCover) {
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  for (int k : {2, 8}) {
    spec.k = k;
    EXPECT_EQ(GenerateDesign(spec).status().code(), StatusCode::kInvalidArgument) << "k = " << k;
  }
  spec.k = 3;
  spec.blocks = 2;
  StatusOr<Design> blocked = GenerateDesign(spec);
  EXPECT_EQ(blocked.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(blocked.status().message().find("blocks"), std::string::npos);
  spec.blocks = 1;
  spec.fraction = Fraction::kHalf;
  EXPECT_EQ(GenerateDesign(spec).status().code(), StatusCode::kInvalidArgument);
  spec.fraction = Fraction::kFull;
  spec.centre_points = -1;
  EXPECT_EQ(GenerateDesign(spec).status().code(), StatusCode::kInvalidArgument);
  spec.centre_points = 0;
  spec.axial_centre_points = 1;
  EXPECT_EQ(GenerateDesign(spec).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fieldtune
