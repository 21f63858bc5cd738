// Tests for server/cli_args: the `fieldtune analyze` command line, its defaults and every usage error.
#include "server/cli/analyze_args.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace fieldtune {
namespace {

constexpr double kExact = 0.0;

std::vector<std::string> SeedArgs() {
  // The seed paper's factor limits (shared seed README, factor table).
  return {"runs.csv", "--factor", "omega:2.62:3.39", "--factor", "theta:140:170", "--factor", "lM:40:58",
          "--response", "success"};
}

TEST(CliArgsTest, ParsesTheSeedCommandWithDefaults) {
  StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs(SeedArgs());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->csv_path, "runs.csv");
  ASSERT_EQ(a->factors.size(), 3u);
  EXPECT_EQ(a->factors[0].factor.key, "omega");
  EXPECT_EQ(a->factors[0].column, "omega");
  EXPECT_NEAR(a->factors[0].factor.low, 2.62, kExact);
  EXPECT_NEAR(a->factors[0].factor.high, 3.39, kExact);
  EXPECT_NEAR(a->factors[0].factor.Mid(), 3.005, 1e-15);
  EXPECT_EQ(a->factors[2].factor.key, "lM");
  EXPECT_EQ(a->response.key, "success");
  EXPECT_EQ(a->response.column, "success");
  EXPECT_EQ(a->format, OutputFormat::kText);
  EXPECT_EQ(a->options.model.order, ModelOrder::kQuadratic);
  EXPECT_TRUE(a->options.model.terms.empty());
  EXPECT_FALSE(a->options.reduce);
  EXPECT_NEAR(a->options.alpha_out, 0.10, kExact);
  EXPECT_TRUE(a->block_column.empty());
}

TEST(CliArgsTest, ParsesEveryOptionInBothSpellings) {
  std::vector<std::string> args = {"--format=json", "--factor", "w=omega col:2.62:3.39", "--factor=t:-1.5:1e2",
                                   "--response=y=success", "--model", "2fi", "--terms", "A,B,AB",
                                   "--reduce", "--alpha-out", "0.05", "--block", "day", "runs.csv"};
  StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs(args);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->format, OutputFormat::kJson);
  EXPECT_EQ(a->factors[0].factor.key, "w");
  EXPECT_EQ(a->factors[0].column, "omega col");
  EXPECT_NEAR(a->factors[1].factor.low, -1.5, kExact);
  EXPECT_NEAR(a->factors[1].factor.high, 100.0, kExact);
  EXPECT_EQ(a->response.key, "y");
  EXPECT_EQ(a->response.column, "success");
  EXPECT_EQ(a->options.model.order, ModelOrder::kTwoFactorInteraction);
  ASSERT_EQ(a->options.model.terms.size(), 4u) << "intercept added before A, B, AB";
  EXPECT_EQ(a->options.model.terms[3].Name(), "AB");
  EXPECT_TRUE(a->options.reduce);
  EXPECT_NEAR(a->options.alpha_out, 0.05, kExact);
  EXPECT_EQ(a->block_column, "day");
  EXPECT_EQ(a->csv_path, "runs.csv");
}

TEST(CliArgsTest, SeveralResponsesRepeatedOrCommaSeparated) {
  std::vector<std::string> args = SeedArgs();
  args.insert(args.end(), {"--response", "speed=picks per min,cost", "--response=mass"});
  StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs(args);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->responses.size(), 4u);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"success", "success"}, {"speed", "picks per min"}, {"cost", "cost"}, {"mass", "mass"}};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(a->responses[i].key, expected[i].first);
    EXPECT_EQ(a->responses[i].column, expected[i].second);
  }
  EXPECT_EQ(a->response.key, "success") << "the first response";
}

TEST(CliArgsTest, HelpWins) {
  StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs({"--bogus", "--help"});
  ASSERT_FALSE(a.ok()) << "an unknown option before --help is still an error";
  StatusOr<AnalyzeArgs> b = ParseAnalyzeArgs({"--help"});
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(b->help);
}

struct BadCase {
  std::vector<std::string> args;
  std::string message;  // the exact error
};

TEST(CliArgsTest, UsageErrorsAreOneClearLine) {
  const std::vector<std::string> base = SeedArgs();
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  const std::vector<BadCase> cases = {
      {with({"--frobnicate"}), "unknown option '--frobnicate' (see fieldtune analyze --help)"},
      {with({"--factor", "speed:5:5"}), "factor 'speed': low 5 must be less than high 5"},
      {with({"--factor", "speed:9:1"}), "factor 'speed': low 9 must be less than high 1"},
      {with({"--factor", "speed"}), "bad --factor 'speed': expected KEY:LOW:HIGH or KEY=COLUMN:LOW:HIGH"},
      {with({"--factor", "speed:1"}), "bad --factor 'speed:1': expected KEY:LOW:HIGH or KEY=COLUMN:LOW:HIGH"},
      {with({"--factor", "speed:a:2"}), "bad --factor 'speed:a:2': low 'a' is not a number"},
      {with({"--factor", "speed:1:nan"}), "bad --factor 'speed:1:nan': high 'nan' is not a number"},
      {with({"--factor", ":1:2"}), "bad --factor ':1:2': empty name"},
      {with({"--factor", "omega:1:2"}), "factor 'omega' is given twice"},
      {with({"--response", "success"}), "response 'success' is given twice"},
      {with({"--response", "speed,success"}), "response 'success' is given twice"},
      {with({"--response", "speed,"}), "bad --response '': empty name"},
      {with({"--response", "omega"}), "column 'omega' is both a factor and the response"},
      {with({"--model", "sextic"}), "bad --model: unknown model 'sextic' (mean, linear, 2fi, quadratic, cubic)"},
      {with({"--format", "xml"}), "bad --format 'xml': expected text or json"},
      {with({"--alpha-out", "1.5"}), "bad --alpha-out '1.5': expected a number between 0 and 1"},
      {with({"--reduce=yes"}), "option --reduce takes no value"},
      {with({"--block"}), "option --block needs a value"},
      {with({"other.csv"}), "unexpected argument 'other.csv' (the CSV file is already 'runs.csv')"},
      {with({"--block", "theta"}), "column 'theta' is both a factor and the block column"},
      {{"--factor", "a:0:1", "--response", "y"}, "no CSV file given (see fieldtune analyze --help)"},
      {{"f.csv", "--response", "y"}, "no --factor given (at least one is needed)"},
      {{"f.csv", "--factor", "a:0:1"}, "no --response given"},
      {{"f.csv", "--factor", "a:0:1", "--response", "a"}, "column 'a' is both a factor and the response"},
  };
  for (const BadCase& c : cases) {
    StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs(c.args);
    ASSERT_FALSE(a.ok()) << "expected failure: " << c.message;
    EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(a.status().message(), c.message);
    EXPECT_EQ(a.status().message().find('\n'), std::string::npos);
  }
}

TEST(CliArgsTest, BadTermListNamesTheList) {
  std::vector<std::string> args = SeedArgs();
  args.insert(args.end(), {"--terms", "A,D"});  // 3 factors: there is no D
  StatusOr<AnalyzeArgs> a = ParseAnalyzeArgs(args);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message().rfind("bad --terms 'A,D': ", 0), 0u) << a.status().message();
}

TEST(CliArgsTest, FactorSpecColumnMayContainColons) {
  StatusOr<FactorSpec> f = ParseFactorSpec("t=time:h:0:24");
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->factor.key, "t");
  EXPECT_EQ(f->column, "time:h");
  EXPECT_NEAR(f->factor.high, 24.0, kExact);
}

}  // namespace
}  // namespace fieldtune
