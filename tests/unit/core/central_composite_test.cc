// Tests for core/designs/central_composite: rsm::ccd.pick's alphas (every row of the reference table), rsm::ccd's
// inscribed two-block design, and the exact identities rotatability and orthogonal blocking.
#include "core/designs/central_composite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/design.h"
#include "tests/unit/core/design_matrix_util.h"

namespace fieldtune {
namespace {

constexpr double kPrinted = 1e-8;     // reference values printed with 8 to 10 decimals
constexpr double kIdentity = 1e-9;    // algebraic identities evaluated in floating point
constexpr double kRelIdentity = 1e-10;

struct CcdOptions {
  int k = 2;
  int centre = 0;
  int axial_centre = 0;
  int blocks = 1;
  AlphaKind alpha = AlphaKind::kRotatable;
  Fraction fraction = Fraction::kFull;
  double alpha_value = 0.0;
  bool inscribed = false;
};

StatusOr<Design> MakeCcd(const CcdOptions& o) {
  DesignSpec spec;
  spec.type = DesignType::kCentralComposite;
  spec.k = o.k;
  spec.centre_points = o.centre;
  spec.axial_centre_points = o.axial_centre;
  spec.blocks = o.blocks;
  spec.alpha_kind = o.alpha;
  spec.alpha_value = o.alpha_value;
  spec.fraction = o.fraction;
  spec.inscribed = o.inscribed;
  return GenerateDesign(spec);
}

// R rsm 2.10.6, ccd.pick(5, n.c = c(8,16), blks.c = c(1,2,4), wbr.s = 1:2, restrict = "N<=65") (rsm JSS vignette).
struct CcdPickRow {
  int n_c, n0_c, blks_c, n_s, n0_s, bbr_c, wbr_s, bbr_s, n;
  double alpha_rot, alpha_orth;
};
constexpr CcdPickRow kCcdPick[] = {
    {16, 6, 1, 10, 1, 1, 1, 1, 33, 2.00000000, 2.000000000},
    {16, 8, 1, 10, 2, 1, 1, 1, 36, 2.00000000, 2.000000000},
    {16, 10, 1, 10, 3, 1, 1, 1, 39, 2.00000000, 2.000000000},
    {16, 5, 2, 20, 1, 1, 2, 1, 63, 2.00000000, 2.000000000},
    {16, 8, 2, 10, 7, 1, 1, 1, 65, 2.37841423, 2.380476143},
    {8, 4, 4, 10, 7, 1, 1, 1, 65, 2.37841423, 2.380476143},
    {16, 1, 2, 10, 2, 1, 1, 1, 46, 2.37841423, 2.376354103},
    {16, 5, 2, 10, 5, 1, 1, 1, 57, 2.37841423, 2.390457219},
    {16, 4, 2, 10, 4, 1, 1, 1, 54, 2.37841423, 2.366431913},
    {8, 2, 4, 10, 4, 1, 1, 1, 54, 2.37841423, 2.366431913},
};

TEST(CentralCompositeTest, AlphaFormulasMatchEveryCcdPickRow) {
  for (const CcdPickRow& row : kCcdPick) {
    const double rot = RotatableAlpha(row.n_c * row.blks_c * row.bbr_c, row.wbr_s * row.bbr_s);
    const double orth = OrthogonalBlockingAlpha(row.n_c, row.n0_c, row.n_s, row.n0_s, row.wbr_s);
    EXPECT_NEAR(rot, row.alpha_rot, kPrinted) << "n.c " << row.n_c << " n0.c " << row.n0_c << " blks.c " << row.blks_c;
    EXPECT_NEAR(orth, row.alpha_orth, kPrinted) << "n.c " << row.n_c << " n0.c " << row.n0_c << " n0.s " << row.n0_s;
  }
}

TEST(CentralCompositeTest, GeneratedCcdPickDesignsHaveItsSizeAlphaAndOrthogonalBlocks) {
  // Every row with one axial replicate is a 5-factor CCD we can build: n.c * blks.c = 16 is the half fraction
  // (I = ABCDE), 32 the full factorial in blks.c blocks; plus one axial block.
  for (const CcdPickRow& row : kCcdPick) {
    if (row.wbr_s != 1) continue;
    CcdOptions o;
    o.k = 5;
    o.centre = row.n0_c;
    o.axial_centre = row.n0_s;
    o.blocks = row.blks_c + 1;
    o.alpha = AlphaKind::kOrthogonal;
    o.fraction = row.n_c * row.blks_c == 16 ? Fraction::kHalf : Fraction::kFull;
    StatusOr<Design> design = MakeCcd(o);
    ASSERT_TRUE(design.ok()) << design.status().ToString();
    const std::string label = "n.c " + std::to_string(row.n_c) + " n0.c " + std::to_string(row.n0_c) + " blks.c " +
                              std::to_string(row.blks_c) + " n0.s " + std::to_string(row.n0_s);
    EXPECT_EQ(design->runs.size(), static_cast<size_t>(row.n)) << label;
    EXPECT_NEAR(design->alpha, row.alpha_orth, kPrinted) << label;
    EXPECT_EQ(design->blocks, row.blks_c + 1);
    for (int b = 1; b <= row.blks_c; ++b) {
      int factorial = 0, centre = 0;
      for (const DesignRun& run : design->runs) {
        if (run.block != b) continue;
        factorial += run.point_type == PointType::kFactorial ? 1 : 0;
        centre += run.point_type == PointType::kCentre ? 1 : 0;
      }
      EXPECT_EQ(factorial, row.n_c) << label << " block " << b;
      EXPECT_EQ(centre, row.n0_c) << label << " block " << b;
    }
    EXPECT_NEAR(testing::MaxBlockModelCrossProduct(*design, ModelOrder::kQuadratic), 0.0, kIdentity) << label;
    // Its rotatable alpha is alpha.rot of the same row.
    o.alpha = AlphaKind::kRotatable;
    StatusOr<Design> rotatable = MakeCcd(o);
    ASSERT_TRUE(rotatable.ok());
    EXPECT_NEAR(rotatable->alpha, row.alpha_rot, kPrinted) << label;
  }
}

TEST(CentralCompositeTest, InscribedTwoBlockDesignMatchesRsm) {
  // R rsm 2.10.6: ccd(2, n0 = c(1,1), inscribed = TRUE, randomize = FALSE) (default alpha "orthogonal").
  // Columns: std.order within block, x1, x2, Block.
  const double kTable[10][4] = {
      {1, -0.7071067812, -0.7071067812, 1}, {2, 0.7071067812, -0.7071067812, 1},
      {3, -0.7071067812, 0.7071067812, 1},  {4, 0.7071067812, 0.7071067812, 1},
      {5, 0.0000000000, 0.0000000000, 1},   {1, -1.0000000000, 0.0000000000, 2},
      {2, 1.0000000000, 0.0000000000, 2},   {3, 0.0000000000, -1.0000000000, 2},
      {4, 0.0000000000, 1.0000000000, 2},   {5, 0.0000000000, 0.0000000000, 2}};
  constexpr double kPrinted10 = 1e-10;
  CcdOptions o;
  o.k = 2;
  o.centre = 1;
  o.axial_centre = 1;
  o.blocks = 2;
  o.alpha = AlphaKind::kOrthogonal;
  o.inscribed = true;
  StatusOr<Design> design = MakeCcd(o);
  ASSERT_TRUE(design.ok()) << design.status().ToString();
  ASSERT_EQ(design->runs.size(), 10u);
  EXPECT_NEAR(design->alpha, std::sqrt(2.0), kPrinted10);
  int first_of_block = 0;
  for (int i = 0; i < 10; ++i) {
    const DesignRun& run = design->runs[i];
    if (i > 0 && run.block != design->runs[i - 1].block) first_of_block = i;
    EXPECT_EQ(run.std_order, i + 1);
    EXPECT_EQ(i - first_of_block + 1, static_cast<int>(kTable[i][0])) << "row " << i + 1;
    EXPECT_EQ(run.block, static_cast<int>(kTable[i][3])) << "row " << i + 1;
    EXPECT_NEAR(run.coded[0], kTable[i][1], kPrinted10) << "row " << i + 1;
    EXPECT_NEAR(run.coded[1], kTable[i][2], kPrinted10) << "row " << i + 1;
  }
  EXPECT_EQ(design->runs[4].point_type, PointType::kCentre);
  EXPECT_EQ(design->runs[5].point_type, PointType::kAxial);
}

// Unit vectors in several directions: axis, face diagonal, body diagonal and a generic one.
std::vector<std::vector<double>> Directions(int k) {
  std::vector<std::vector<double>> dirs;
  for (int nonzero : {1, 2, k}) {
    std::vector<double> d(k, 0.0);
    for (int j = 0; j < nonzero; ++j) d[j] = 1.0 / std::sqrt(static_cast<double>(nonzero));
    dirs.push_back(d);
  }
  std::vector<double> generic(k);
  double norm = 0.0;
  for (int j = 0; j < k; ++j) {
    generic[j] = (j % 2 == 0 ? 0.3 : -0.7) + 0.1 * j;
    norm += generic[j] * generic[j];
  }
  for (double& x : generic) x /= std::sqrt(norm);
  dirs.push_back(generic);
  return dirs;
}

double SpreadOfSpvAtRadius(const Design& design, double radius) {
  double low = 0, high = 0;
  bool first = true;
  for (const std::vector<double>& d : Directions(design.spec.k)) {
    std::vector<double> x = d;
    for (double& v : x) v *= radius;
    const double spv = testing::ScaledPredictionVariance(design, ModelOrder::kQuadratic, x);
    low = first ? spv : std::min(low, spv);
    high = first ? spv : std::max(high, spv);
    first = false;
  }
  return (high - low) / high;
}

TEST(CentralCompositeTest, RotatableAlphaGivesEqualPredictionVarianceAtEqualRadius) {
  // Box & Hunter (1957): with alpha = F^(1/4) the full quadratic's prediction variance depends only on the radius.
  struct Case {
    int k;
    Fraction fraction;
    double alpha;  // F^(1/4)
  };
  for (const Case& c : {Case{2, Fraction::kFull, std::sqrt(2.0)}, Case{3, Fraction::kFull, std::pow(8.0, 0.25)},
                        Case{4, Fraction::kFull, 2.0}, Case{5, Fraction::kHalf, 2.0},
                        Case{5, Fraction::kFull, std::pow(32.0, 0.25)}, Case{6, Fraction::kHalf, std::pow(32.0, 0.25)}}) {
    CcdOptions o;
    o.k = c.k;
    o.fraction = c.fraction;
    o.centre = 3;
    o.axial_centre = 2;
    StatusOr<Design> design = MakeCcd(o);
    ASSERT_TRUE(design.ok()) << design.status().ToString();
    EXPECT_NEAR(design->alpha, c.alpha, kIdentity) << "k = " << c.k;
    for (double radius : {0.5, 1.0, 1.5, 2.0}) {
      EXPECT_NEAR(SpreadOfSpvAtRadius(*design, radius), 0.0, kRelIdentity) << "k = " << c.k << " radius " << radius;
    }
  }
  // Control: the face-centred CCD is not rotatable, so the identity is not trivially true.
  CcdOptions face;
  face.k = 3;
  face.centre = 3;
  face.alpha = AlphaKind::kFaceCentred;
  StatusOr<Design> design = MakeCcd(face);
  ASSERT_TRUE(design.ok());
  EXPECT_GT(SpreadOfSpvAtRadius(*design, 1.0), 1e-3);
}

TEST(CentralCompositeTest, OrthogonalAlphaBlocksOrthogonally) {
  struct Case {
    int k, blocks, centre, axial_centre;
  };
  for (const Case& c : {Case{2, 2, 3, 3}, Case{3, 2, 4, 2}, Case{3, 3, 2, 2}, Case{4, 3, 2, 2}, Case{5, 5, 2, 4},
                        Case{6, 3, 1, 6}}) {
    CcdOptions o;
    o.k = c.k;
    o.blocks = c.blocks;
    o.centre = c.centre;
    o.axial_centre = c.axial_centre;
    o.alpha = AlphaKind::kOrthogonal;
    StatusOr<Design> design = MakeCcd(o);
    ASSERT_TRUE(design.ok()) << design.status().ToString();
    const int factorial_per_block = (1 << c.k) / (c.blocks - 1);
    EXPECT_NEAR(design->alpha,
                std::sqrt(factorial_per_block * (2.0 * c.k + c.axial_centre) / (2.0 * (factorial_per_block + c.centre))),
                kIdentity);
    EXPECT_NEAR(testing::MaxBlockModelCrossProduct(*design, ModelOrder::kQuadratic), 0.0, kIdentity)
        << "k " << c.k << " blocks " << c.blocks;
    for (const std::string& word : design->block_confounded) EXPECT_GE(word.size(), 3u) << word;
  }
  // Control: the rotatable alpha (1.6818) differs from the orthogonal one (1.6330) for k = 3 in 3 blocks.
  CcdOptions o;
  o.k = 3;
  o.blocks = 3;
  o.centre = 2;
  o.axial_centre = 2;
  StatusOr<Design> design = MakeCcd(o);
  ASSERT_TRUE(design.ok());
  EXPECT_GT(testing::MaxBlockModelCrossProduct(*design, ModelOrder::kQuadratic), 0.1);
}

TEST(CentralCompositeTest, UnblockedStandardOrderAndAlphaKinds) {
  CcdOptions o;
  o.k = 3;
  o.centre = 4;
  o.axial_centre = 2;
  o.alpha = AlphaKind::kFaceCentred;
  StatusOr<Design> face = MakeCcd(o);
  ASSERT_TRUE(face.ok());
  EXPECT_EQ(face->alpha, 1.0);
  ASSERT_EQ(face->runs.size(), 8u + 6u + 6u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(face->runs[i].point_type, PointType::kFactorial);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(face->runs[i].coded[j], ((i >> j) & 1) ? 1.0 : -1.0);
  }
  for (int a = 0; a < 6; ++a) {  // -alpha A, +alpha A, -alpha B, ...
    const DesignRun& run = face->runs[8 + a];
    EXPECT_EQ(run.point_type, PointType::kAxial);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(run.coded[j], j == a / 2 ? (a % 2 == 0 ? -1.0 : 1.0) : 0.0);
  }
  for (int i = 14; i < 20; ++i) EXPECT_EQ(face->runs[i].point_type, PointType::kCentre);
  for (const DesignRun& run : face->runs) EXPECT_EQ(run.block, 1);

  o.alpha = AlphaKind::kSpherical;
  StatusOr<Design> spherical = MakeCcd(o);
  ASSERT_TRUE(spherical.ok());
  EXPECT_NEAR(spherical->alpha, std::sqrt(3.0), kIdentity);
  EXPECT_NEAR(spherical->runs[9].coded[0], std::sqrt(3.0), kIdentity);

  o.alpha = AlphaKind::kCustom;
  o.alpha_value = 1.25;
  o.inscribed = true;
  StatusOr<Design> custom = MakeCcd(o);
  ASSERT_TRUE(custom.ok());
  EXPECT_EQ(custom->alpha, 1.25);
  EXPECT_NEAR(custom->runs[9].coded[0], 1.0, kIdentity);     // axial at +-1 when inscribed
  EXPECT_NEAR(custom->runs[0].coded[0], -0.8, kIdentity);    // factorial at +-1/alpha
}

TEST(CentralCompositeTest, HalfFractionAndRefusedSpecs) {
  CcdOptions o;
  o.k = 5;
  o.fraction = Fraction::kHalf;
  o.centre = 6;
  StatusOr<Design> half = MakeCcd(o);
  ASSERT_TRUE(half.ok());
  EXPECT_EQ(half->runs.size(), 16u + 10u + 6u);
  EXPECT_EQ(half->defining_relation, "I = ABCDE");
  for (int i = 0; i < 16; ++i) {
    double product = 1.0;
    for (double x : half->runs[i].coded) product *= x;
    EXPECT_EQ(product, 1.0);
  }
  // The half fraction of 5 factors cannot be split further without confounding a 2FI (AB = CDE).
  o.blocks = 3;
  EXPECT_EQ(MakeCcd(o).status().code(), StatusCode::kInvalidArgument);
  o = CcdOptions{};
  o.k = 4;
  o.fraction = Fraction::kHalf;
  EXPECT_EQ(MakeCcd(o).status().code(), StatusCode::kInvalidArgument);  // resolution IV
  o = CcdOptions{};
  o.blocks = 4;  // 3 factorial blocks
  EXPECT_EQ(MakeCcd(o).status().code(), StatusCode::kInvalidArgument);
  o.blocks = 3;  // k = 2: AB would be confounded with blocks
  EXPECT_EQ(MakeCcd(o).status().code(), StatusCode::kInvalidArgument);
  o = CcdOptions{};
  o.alpha = AlphaKind::kCustom;
  o.alpha_value = 0.0;
  EXPECT_EQ(MakeCcd(o).status().code(), StatusCode::kInvalidArgument);
  o = CcdOptions{};
  o.k = 1;
  EXPECT_EQ(MakeCcd(o).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fieldtune
