// Tests for server/csv_dataset: coding, run numbers, blocks, column errors, singular factors and the term count.
#include "server/cli/analyze_dataset.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

constexpr double kCoding = 1e-12;

AnalyzeArgs Args(std::vector<std::string> extra = {}) {
  std::vector<std::string> v = {"x.csv", "--factor", "omega:2.62:3.39", "--factor", "theta:140:170", "--response",
                                "y"};
  v.insert(v.end(), extra.begin(), extra.end());
  StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs(v);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return *a;
}

CsvTable Table(const std::string& text) {
  StatusOr<CsvTable> t = ParseCsv(text);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return *t;
}

TEST(CsvDatasetTest, CodesFactorsAboutTheirMidpoints) {
  // Seed factor omega 2.62..3.39: the printed centre 3.00 codes to -0.005/0.385 (seed README).
  Dataset d = *BuildDataset(Table("theta,omega,y\n140,2.62,58\n170,3.00,44\n155,3.39,45\n"), Args());
  ASSERT_EQ(d.runs.size(), 3u);
  EXPECT_EQ(d.response, "y");
  EXPECT_EQ(d.factors[0].key, "omega") << "factor order follows --factor, not the columns";
  EXPECT_NEAR(d.runs[0].coded[0], -1.0, kCoding);
  EXPECT_NEAR(d.runs[0].coded[1], -1.0, kCoding);
  EXPECT_NEAR(d.runs[1].coded[0], -0.005 / 0.385, kCoding);
  EXPECT_NEAR(d.runs[1].coded[1], 1.0, kCoding);
  EXPECT_NEAR(d.runs[2].coded[0], 1.0, kCoding);
  EXPECT_NEAR(d.runs[2].y, 45.0, 0.0);
  EXPECT_EQ(d.runs[2].run, 3) << "no std/run column: the row number";
  EXPECT_TRUE(d.block_names.empty());
}

TEST(CsvDatasetTest, RunNumbersFromStdOrRunAndBlocksInOrderOfAppearance) {
  Dataset d = *BuildDataset(Table("Run,Std,omega,theta,day,y\n5,3,2.62,140,mon,1\n6,1,3.39,170,tue,2\n7,2,3,150,mon,3\n"),
                            Args({"--block", "day"}));
  EXPECT_EQ(d.runs[0].run, 3) << "std is preferred to run";
  EXPECT_EQ(d.runs[1].run, 1);
  EXPECT_EQ(d.block_names, (std::vector<std::string>{"mon", "tue"}));
  EXPECT_EQ(d.runs[0].block, 0);
  EXPECT_EQ(d.runs[1].block, 1);
  EXPECT_EQ(d.runs[2].block, 0);
}

TEST(CsvDatasetTest, ErrorsNameColumnAndRow) {
  StatusOr<Dataset> missing = BuildDataset(Table("omega,y\n1,2\n3,4\n"), Args());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), "factor 'theta': column 'theta' not found (columns: omega, y)");

  StatusOr<Dataset> no_y = BuildDataset(Table("omega,theta\n2.7,150\n3,160\n"), Args());
  ASSERT_FALSE(no_y.ok());
  EXPECT_EQ(no_y.status().message(), "response 'y': column 'y' not found (columns: omega, theta)");

  StatusOr<Dataset> bad_run = BuildDataset(Table("std,omega,theta,y\n1,2.7,150,1\n2.5,3,160,2\n"), Args());
  ASSERT_FALSE(bad_run.ok());
  EXPECT_EQ(bad_run.status().message(),
            "row 2 (line 3), column 'std': '2.5' is not a run number (a positive integer)");

  StatusOr<Dataset> constant = BuildDataset(Table("omega,theta,y\n2.7,150,1\n3,150,2\n"), Args());
  ASSERT_FALSE(constant.ok());
  EXPECT_NE(constant.status().message().find("factor 'theta': column 'theta' has the same value 150 in every run"),
            std::string::npos)
      << constant.status().message();
}

TEST(CsvDatasetTest, CountsTermsOfTheModel) {
  // Design-Expert / textbook term counts: quadratic in k factors has (k+1)(k+2)/2 terms; 3 factors -> 10.
  AnalysisOptions o;
  EXPECT_EQ(CountModelParameters(o, 3, 1), 10);
  EXPECT_EQ(CountModelParameters(o, 3, 2), 11) << "one more per extra block";
  o.model.order = ModelOrder::kLinear;
  EXPECT_EQ(CountModelParameters(o, 8, 1), 9);
  o.model.terms = *ParseTermList("A,B,AB", 3);
  EXPECT_EQ(CountModelParameters(o, 3, 1), 4) << "the intercept is added";
}

}  // namespace
}  // namespace fieldtune
