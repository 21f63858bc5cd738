// Tests for PredictSurfaceGrid (core/surface_grid.cc): the seed paper's coded model (JIA et al. 2022, see
// seed_bbd_fixture.h) on the grid, the grid's axes, and the options' validation naming the bad field.
#include <gtest/gtest.h>

#include "core/surface_grid.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

using testing::SeedModel;

constexpr double kExactTolerance = 1e-12;  // sums of a few products of exact decimals

// The paper's coded model, written out: 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2
// + 6.475B^2 + 7.225C^2.
double PaperModel(double a, double b, double c) {
  return 40.80 + 6.625 * a - 3.125 * b - 6.25 * c + 9.25 * a * b - 6.00 * a * c + 13.50 * b * c + 7.975 * a * a +
         6.475 * b * b + 7.225 * c * c;
}

TEST(SurfaceGridTest, GridIsThePaperModelOverAandCWithBHeld) {
  SurfaceGridOptions options;
  options.x = 0;
  options.y = 2;
  options.held = {0.0, -0.4, 0.0};
  options.points = 5;
  StatusOr<SurfaceGrid> grid = PredictSurfaceGrid(SeedModel(), options);
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  ASSERT_EQ(grid->x_coded, (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  ASSERT_EQ(grid->y_coded, grid->x_coded);
  ASSERT_EQ(grid->mean.size(), 5u);
  for (int r = 0; r < 5; ++r) {
    ASSERT_EQ(grid->mean[r].size(), 5u);
    for (int c = 0; c < 5; ++c) {
      EXPECT_NEAR(grid->mean[r][c], PaperModel(grid->x_coded[c], -0.4, grid->y_coded[r]), kExactTolerance)
          << "row " << r << " column " << c;
      EXPECT_EQ(grid->mean[r][c], Predict(SeedModel(), {grid->x_coded[c], -0.4, grid->y_coded[r]}).mean);
    }
  }
}

TEST(SurfaceGridTest, CornerOfTheDefaultGridIsTheUnvisitedCorner88_725) {
  SurfaceGridOptions options;  // x = A, y = B, C held at 0 -> use held to put C at -1
  options.held = {0, 0, -1};
  StatusOr<SurfaceGrid> grid = PredictSurfaceGrid(SeedModel(), options);
  ASSERT_TRUE(grid.ok());
  ASSERT_EQ(grid->x_coded.size(), 31u);
  EXPECT_EQ(grid->x_coded.front(), -1.0);
  EXPECT_EQ(grid->x_coded.back(), 1.0);
  EXPECT_NEAR(grid->mean[0][30], 88.725, kExactTolerance);  // A = +1, B = -1, C = -1 (README: 88.7 %)
}

TEST(SurfaceGridTest, ValidateNamesTheBadField) {
  const auto message = [](SurfaceGridOptions o, int k = 3) { return o.Validate(k).message(); };
  SurfaceGridOptions ok;
  EXPECT_TRUE(ok.Validate(3).ok());
  SurfaceGridOptions o = ok;
  o.x = 3;
  EXPECT_NE(message(o).find("x must"), std::string::npos);
  o = ok;
  o.y = 0;
  EXPECT_NE(message(o).find("x and y"), std::string::npos);
  o = ok;
  o.points = 1;
  EXPECT_NE(message(o).find("points"), std::string::npos);
  o.points = 102;
  EXPECT_NE(message(o).find("points"), std::string::npos);
  o = ok;
  o.range = 0;
  EXPECT_NE(message(o).find("range"), std::string::npos);
  o = ok;
  o.held = {0, 0};
  EXPECT_NE(message(o).find("held"), std::string::npos);
  EXPECT_NE(message(ok, 1).find("at least 2 factors"), std::string::npos);
  EXPECT_EQ(PredictSurfaceGrid(FittedModel{}, ok).status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace fieldtune
