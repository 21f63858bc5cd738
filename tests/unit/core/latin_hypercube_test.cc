// Tests for core/designs/latin_hypercube: the Latin property (every factor at n distinct equally spaced levels, each
// once), the maximin distance against an exhaustive search over every Latin hypercube for small n and k (with and
// without an appended centre run), exact run counts, the full quadratic's estimability,
// determinism and the spec's errors.
#include "core/designs/latin_hypercube.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "core/design.h"
#include "tests/unit/core/design_matrix_util.h"

namespace fieldtune {
namespace {

constexpr double kIdentity = 1e-12;  // coded levels computed in floating point
// Smallest / largest eigenvalue of X'X above which a design estimates its model without near-aliasing (an aliased
// term gives a ratio at rounding level, ~1e-16).
constexpr double kWellConditioned = 1e-3;

// Smallest squared Euclidean distance between two runs on the doubled level grid (coordinate 2 level), counting the
// centre (coordinate n - 1 in every factor) as a run too when `with_centre`.
int MinSquaredDistance(std::vector<std::vector<int>> points, bool with_centre = false) {
  const int n = static_cast<int>(points.size());
  for (auto& row : points) {
    for (int& v : row) v *= 2;
  }
  if (with_centre) points.push_back(std::vector<int>(points[0].size(), n - 1));
  int best = INT32_MAX;
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t j = i + 1; j < points.size(); ++j) {
      int d2 = 0;
      for (size_t c = 0; c < points[i].size(); ++c) d2 += (points[i][c] - points[j][c]) * (points[i][c] - points[j][c]);
      best = std::min(best, d2);
    }
  }
  return best;
}

// The largest smallest squared distance over every Latin hypercube of n runs in k factors with column 0 the identity
// (every Latin hypercube is one of these up to the order of its runs): an exhaustive search, the independent answer.
int ExhaustiveMaximin(int k, int n, bool with_centre = false) {
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::vector<std::vector<int>> all;  // every permutation of 0..n-1
  do all.push_back(perm);
  while (std::next_permutation(perm.begin(), perm.end()));
  std::vector<std::vector<int>> points(n, std::vector<int>(k));
  for (int i = 0; i < n; ++i) points[i][0] = i;
  int best = 0;
  std::vector<size_t> index(k, 0);  // the permutation used by columns 1..k-1
  while (true) {
    for (int c = 1; c < k; ++c) {
      for (int i = 0; i < n; ++i) points[i][c] = all[index[c]][i];
    }
    best = std::max(best, MinSquaredDistance(points, with_centre));
    int c = 1;
    while (c < k && ++index[c] == all.size()) index[c++] = 0;
    if (c == k) break;
  }
  return best;
}

void ExpectLatin(const std::vector<std::vector<int>>& points, int k, int n) {
  ASSERT_EQ(points.size(), static_cast<size_t>(n));
  for (int c = 0; c < k; ++c) {
    std::set<int> levels;
    for (const auto& row : points) {
      ASSERT_EQ(row.size(), static_cast<size_t>(k));
      levels.insert(row[c]);
    }
    EXPECT_EQ(levels.size(), static_cast<size_t>(n)) << "factor " << c;
    EXPECT_EQ(*levels.begin(), 0);
    EXPECT_EQ(*levels.rbegin(), n - 1);
  }
}

TEST(MaximinLatinHypercubeTest, EveryFactorTakesEachOfTheNLevelsOnce) {
  for (int k = 1; k <= 6; ++k) {
    for (int n : {2, 3, 7, 13, 24}) {
      ExpectLatin(MaximinLatinHypercubeLevels(k, n, LatinCentre::kNone), k, n);
      ExpectLatin(MaximinLatinHypercubeLevels(k, n, LatinCentre::kAvoid), k, n);
    }
  }
}

TEST(MaximinLatinHypercubeTest, ReachesTheExhaustiveMaximinDistanceForSmallDesigns) {
  struct Case {
    int k, n;
  };
  for (Case c : {Case{2, 4}, Case{2, 5}, Case{2, 6}, Case{2, 7}, Case{2, 8}, Case{3, 4}, Case{3, 5}, Case{3, 6}}) {
    const int found = MinSquaredDistance(MaximinLatinHypercubeLevels(c.k, c.n, LatinCentre::kNone));
    EXPECT_EQ(found, ExhaustiveMaximin(c.k, c.n)) << "k " << c.k << " n " << c.n;
  }
}

TEST(MaximinLatinHypercubeTest, KeepsOffAnAppendedCentreAsFarAsTheExhaustiveSearch) {
  struct Case {
    int k, n;
  };
  for (Case c : {Case{2, 4}, Case{2, 5}, Case{2, 6}, Case{2, 7}, Case{3, 4}, Case{3, 5}, Case{3, 6}}) {
    const int found = MinSquaredDistance(MaximinLatinHypercubeLevels(c.k, c.n, LatinCentre::kAvoid), true);
    EXPECT_EQ(found, ExhaustiveMaximin(c.k, c.n, true)) << "k " << c.k << " n " << c.n;
  }
}

TEST(MaximinLatinHypercubeTest, IsTheSameOnEveryCall) {
  EXPECT_EQ(MaximinLatinHypercubeLevels(3, 12, LatinCentre::kAvoid), MaximinLatinHypercubeLevels(3, 12, LatinCentre::kAvoid));
  EXPECT_EQ(MaximinLatinHypercubeLevels(5, 20, LatinCentre::kNone), MaximinLatinHypercubeLevels(5, 20, LatinCentre::kNone));
}

TEST(MaximinLatinHypercubeTest, CodedLevelsAreEquallySpacedFromMinusOneToOne) {
  EXPECT_NEAR(LatinLevelCoded(0, 13), -1.0, kIdentity);
  EXPECT_NEAR(LatinLevelCoded(6, 13), 0.0, kIdentity);
  EXPECT_NEAR(LatinLevelCoded(12, 13), 1.0, kIdentity);
  EXPECT_NEAR(LatinLevelCoded(1, 13) - LatinLevelCoded(0, 13), 2.0 / 12.0, kIdentity);
}

StatusOr<Design> Make(int k, int points, int centre_points, int replicates = 1) {
  DesignSpec spec;
  spec.type = DesignType::kMaximinLatinHypercube;
  spec.k = k;
  spec.points = points;
  spec.centre_points = centre_points;
  spec.replicates = replicates;
  return GenerateDesign(spec);
}

TEST(MaximinLatinHypercubeDesignTest, HasPointsTimesReplicatesLatinRunsThenTheCentreRuns) {
  StatusOr<Design> design = Make(3, 12, 1);
  ASSERT_TRUE(design.ok()) << design.status().ToString();
  ASSERT_EQ(design->runs.size(), 13u);
  const std::vector<std::vector<int>> levels = MaximinLatinHypercubeLevels(3, 12, LatinCentre::kAvoid);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(design->runs[i].point_type, PointType::kLatin);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(design->runs[i].coded[j], LatinLevelCoded(levels[i][j], 12), kIdentity);
  }
  EXPECT_EQ(design->runs[12].point_type, PointType::kCentre);
  EXPECT_EQ(design->runs[12].coded, std::vector<double>(3, 0.0));
  // Every factor at 13 distinct settings: the 12 Latin levels (none is 0 for an even count) and the centre.
  for (int j = 0; j < 3; ++j) {
    std::set<double> settings;
    for (const DesignRun& run : design->runs) settings.insert(run.coded[j]);
    EXPECT_EQ(settings.size(), 13u) << "factor " << j;
  }
  StatusOr<Design> replicated = Make(4, 9, 2, 3);
  ASSERT_TRUE(replicated.ok()) << replicated.status().ToString();
  EXPECT_EQ(replicated->runs.size(), 9u * 3u + 2u);
  EXPECT_EQ(replicated->runs[0].coded, replicated->runs[9].coded);
  EXPECT_STREQ(DesignTypeName(DesignType::kMaximinLatinHypercube), "maximin_latin_hypercube");
  EXPECT_STREQ(PointTypeName(PointType::kLatin), "latin");
}

TEST(MaximinLatinHypercubeDesignTest, TheThirteenRunStartEstimatesTheFullQuadratic) {
  // 10 quadratic terms for k = 3: X'X must be non-singular on 12 Latin runs and the centre (its smallest eigenvalue
  // well away from 0 relative to the largest).
  StatusOr<Design> design = Make(3, 12, 1);
  ASSERT_TRUE(design.ok());
  const Eigen::MatrixXd x = testing::ModelMatrix(*design, ModelOrder::kQuadratic);
  ASSERT_EQ(x.cols(), 10);
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(x.transpose() * x).eigenvalues();
  EXPECT_GT(eig.minCoeff() / eig.maxCoeff(), kWellConditioned);
}

TEST(MaximinLatinHypercubeDesignTest, BadSpecsAreInvalidArgumentNamingTheField) {
  auto expect_bad = [](const DesignSpec& spec, const std::string& field) {
    StatusOr<Design> d = GenerateDesign(spec);
    ASSERT_FALSE(d.ok()) << field;
    EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(d.status().message().rfind(field + ":", 0), 0u) << d.status().message();
  };
  DesignSpec spec;
  spec.type = DesignType::kMaximinLatinHypercube;
  spec.k = 3;
  spec.points = 1;
  expect_bad(spec, "points");
  spec.points = kMaxLatinPoints + 1;
  expect_bad(spec, "points");
  spec.points = 13;
  spec.blocks = 2;
  expect_bad(spec, "blocks");
  spec.blocks = 1;
  spec.k = kMaxLatinFactors + 1;
  expect_bad(spec, "k");
  DesignSpec bbd;
  bbd.type = DesignType::kBoxBehnken;
  bbd.points = 13;
  expect_bad(bbd, "points");
}

}  // namespace
}  // namespace fieldtune
