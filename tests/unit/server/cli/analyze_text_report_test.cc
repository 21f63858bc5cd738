// Tests for server/text_report: the seed paper's ANOVA rows, fit statistics, contribution ranking and canonical
// nature appear in the report as an engineer reads them.
#include "server/cli/analyze_text_report.h"

#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/server/seed_analysis_fixture.h"

namespace fieldtune {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The line that matches `pattern` (whitespace-separated cells), or "" when none does.
std::string FindLine(const std::string& report, const std::string& pattern) {
  const std::regex re(pattern);
  for (const std::string& line : Lines(report)) {
    if (std::regex_search(line, re)) return line;
  }
  return "";
}

TEST(TextReportTest, ContainsEverySeedAnovaRow) {
  const std::string report = TextReport(testing::SeedAnalysisAsPrinted());
  // Seed README ANOVA table: source, SS, df, MS, F, p (Design-Expert row labels).
  const std::vector<std::string> rows = {
      R"(^\s*Model\s+2698\.45\s+9\s+299\.83\s+5\.87\s+0\.0146\s+significant$)",
      R"(^\s+A-omega\s+351\.12\s+1\s+351\.12\s+6\.87\s+0\.0343\s+\*$)",
      R"(^\s+B-theta\s+78\.13\s+1\s+78\.13\s+1\.53\s+0\.2561$)",
      R"(^\s+C-lM\s+312\.50\s+1\s+312\.50\s+6\.12\s+0\.0426\s+\*$)",
      R"(^\s+AB\s+342\.25\s+1\s+342\.25\s+6\.70\s+0\.0360\s+\*$)",
      R"(^\s+AC\s+144\.00\s+1\s+144\.00\s+2\.82\s+0\.1370$)",
      R"(^\s+BC\s+729\.00\s+1\s+729\.00\s+14\.27\s+0\.0069\s+\*\*$)",
      R"(^\s+A²\s+267\.79\s+1\s+267\.79\s+5\.24\s+0\.0558$)",
      R"(^\s+B²\s+176\.53\s+1\s+176\.53\s+3\.46\s+0\.1054$)",
      R"(^\s+C²\s+219\.79\s+1\s+219\.79\s+4\.30\s+0\.0767$)",
      R"(^\s*Residual\s+357\.55\s+7\s+51\.08$)",
      R"(^\s+Lack of Fit\s+216\.75\s+3\s+72\.25\s+2\.05\s+0\.2492\s+not significant$)",
      R"(^\s+Pure Error\s+140\.80\s+4\s+35\.20$)",
      R"(^\s*Cor Total\s+3056\.00\s+16$)",
  };
  for (const std::string& row : rows) {
    EXPECT_NE(FindLine(report, row), "") << "no line matches " << row << "\nreport:\n" << report;
  }
  EXPECT_NE(report.find("Sum of Squares"), std::string::npos);
  EXPECT_NE(report.find("Mean Square"), std::string::npos);
  EXPECT_NE(report.find("F-value"), std::string::npos);
  EXPECT_NE(report.find("p-value"), std::string::npos);
}

TEST(TextReportTest, FitStatisticsContributionCanonicalAndWarnings) {
  const std::string report = TextReport(testing::SeedAnalysisAsPrinted());
  EXPECT_NE(FindLine(report, R"(R²\s+0\.8830)"), "") << report;            // paper: R² = 0.883
  EXPECT_NE(FindLine(report, R"(Adjusted R²\s+0\.7330)"), "") << report;   // seed README: 0.733
  EXPECT_NE(FindLine(report, R"(Predicted R²\s+-0\.2100)"), "") << report;  // seed README: -0.21
  EXPECT_NE(FindLine(report, R"(PRESS\s+undefined)"), "") << report;
  // Contribution rates A 2.41, C 2.39, B 1.94 -> ranking omega > lM > theta (paper).
  EXPECT_NE(FindLine(report, R"(^\s+A\s+omega\s+2\.41\s+\(1\)$)"), "") << report;
  EXPECT_NE(FindLine(report, R"(^\s+C\s+lM\s+2\.39\s+\(2\)$)"), "") << report;
  EXPECT_NE(FindLine(report, R"(^\s+B\s+theta\s+1\.94\s+\(3\)$)"), "") << report;
  EXPECT_NE(report.find("Ranking: omega > lM > theta"), std::string::npos) << report;
  EXPECT_NE(report.find("Eigenvalues: 13.8750, 10.4840, -2.6840"), std::string::npos) << report;
  EXPECT_NE(report.find("Nature: saddle point"), std::string::npos) << report;
  EXPECT_NE(report.find("  - Predicted R² is negative"), std::string::npos) << report;
  EXPECT_NE(report.find("+40.80 +6.63*A"), std::string::npos) << report;
  EXPECT_NE(FindLine(report, R"(^Runs: 17\s+Model: quadratic)"), "") << report;
  EXPECT_NE(report.find("Response: success"), std::string::npos);
}

TEST(TextReportTest, SmallPValuesAndMissingCanonical) {
  Analysis a = testing::SeedAnalysisAsPrinted();
  a.anova[0].p = 3e-7;
  a.canonical = CanonicalAnalysis{};
  a.aliased = {"A^3"};
  a.removed = {"B^2"};
  // Fit summary rows from the paper's ANOVA (orthogonal BBD, so sequential = partial for the first two orders):
  // 2FI adds AB + AC + BC = 342.25 + 144.00 + 729.00 = 1215.25; quadratic adds model - linear - 2FI
  // = 2698.45 - (351.12 + 78.13 + 312.50) - 1215.25 = 741.45.
  FitSummaryRow twofi, quadratic;
  twofi.model = "2fi";
  twofi.seq_ss = 1215.25;
  twofi.seq_df = 3;
  quadratic.model = "quadratic";
  quadratic.seq_ss = 741.45;
  quadratic.seq_df = 3;
  quadratic.suggested = true;
  a.fit_summary = {twofi, quadratic};
  const std::string report = TextReport(a);
  EXPECT_NE(FindLine(report, R"(^\s+2FI vs Total\s+1215\.25\s+3)"), "") << report;
  EXPECT_NE(FindLine(report, R"(^\s+Quadratic vs 2FI\s+741\.45\s+3\s.*Suggested$)"), "") << report;
  EXPECT_NE(FindLine(report, R"(^\s*Model\s+2698\.45\s+9\s+299\.83\s+5\.87\s+< 0\.0001\s+significant$)"), "")
      << report;
  EXPECT_NE(report.find("Not available: the model has no full quadratic part."), std::string::npos);
  EXPECT_NE(report.find("Aliased terms (not estimable from these runs, left out): A³"), std::string::npos);
  EXPECT_NE(report.find("Removed by backward reduction, in order: B²"), std::string::npos);
}

}  // namespace
}  // namespace fieldtune
