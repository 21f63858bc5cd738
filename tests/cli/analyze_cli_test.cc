// Integration tests: run the real `fieldtune analyze` binary on the seed fixtures and on bad input, and check its
// JSON against the seed paper (shared seed README), its text report, its exit codes and its one-line errors.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

// The paper prints 2 decimals for coefficients, SS, MS, F; 4 for p; 3 for R^2: agree to half a printed unit.
constexpr double kTwoDecimals = 0.005;
constexpr double kThreeDecimals = 0.0005;
constexpr double kFourDecimals = 0.00005;
constexpr double kTruncation = 1e-9;  // comparing values already truncated to the printed digits
// The reference files print Design-Expert-convention values with 6 decimals (or 4 for F and p).
constexpr double kSixDecimals = 0.0000005;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class AnalyzeCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "fieldtune_cli_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr) << tmpl;
    dir_ = tmpl;
  }
  void TearDown() override {
    for (const std::string& f : files_) std::remove(f.c_str());
    rmdir(dir_.c_str());
  }

  // Runs the binary with `args`; stdout and stderr are captured through files in the temp folder.
  Result Run(const std::vector<std::string>& args) {
    const std::string out_path = Track(dir_ + "/stdout"), err_path = Track(dir_ + "/stderr");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    std::vector<std::string> all = {FIELDTUNE_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    Result r;
    int rc = posix_spawn(&pid, FIELDTUNE_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    EXPECT_EQ(rc, 0) << "cannot start " << FIELDTUNE_BINARY;
    if (rc != 0) return r;
    int status = 0;
    waitpid(pid, &status, 0);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = ReadAll(out_path);
    r.err = ReadAll(err_path);
    return r;
  }

  // Writes `text` to a file in the temp folder and returns its path.
  std::string WriteFile(const std::string& name, const std::string& text) {
    const std::string path = Track(dir_ + "/" + name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // The 17 data lines of tests/data/tea_bbd_midpoint.csv (std,omega,theta,lM,success): no comments, no header.
  static std::vector<std::string> SeedDataLines() {
    std::istringstream in(ReadAll(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv"));
    std::vector<std::string> lines;
    bool header = false;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      if (header) lines.push_back(line);
      header = true;
    }
    return lines;
  }

  // Writes `header` and `lines` (joined with `eol`) to a file in the temp folder.
  std::string WriteTable(const std::string& name, const std::string& header, const std::vector<std::string>& lines,
                         const std::string& eol = "\n") {
    std::string text = header + eol;
    for (const std::string& l : lines) text += l + eol;
    return WriteFile(name, text);
  }

  static std::vector<std::string> SeedArgs(const std::string& csv) {
    // The seed paper's factor limits (shared seed README, factor table).
    return {"analyze", csv, "--factor", "omega:2.62:3.39", "--factor", "theta:140:170", "--factor", "lM:40:58",
            "--response", "success", "--model", "quadratic"};
  }

  static std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& extra) {
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  // A failure: non-zero `code`, nothing on stdout, exactly one line on stderr with the prefix and every `needle`.
  static void ExpectOneLineError(const Result& r, int code, const std::vector<std::string>& needles) {
    EXPECT_EQ(r.exit_code, code) << "stderr: " << r.err;
    EXPECT_EQ(r.out, "") << "nothing may go to stdout on failure";
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.rfind("fieldtune analyze: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line only: " << r.err;
    for (const std::string& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in " << r.err;
  }

  std::string Track(const std::string& path) {
    files_.push_back(path);
    return path;
  }

  std::string dir_;
  std::vector<std::string> files_;
};

const nlohmann::json& Row(const nlohmann::json& rows, const std::string& key, const std::string& value) {
  for (const nlohmann::json& r : rows) {
    if (r[key] == value) return r;
  }
  static const nlohmann::json kNull;
  ADD_FAILURE() << "no row with " << key << " = " << value;
  return kNull;
}

TEST_F(AnalyzeCliTest, SeedMidpointJsonReproducesThePaper) {
  Result r = Run(With(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv"), {"--format", "json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["response"], "success");
  EXPECT_EQ(j["n"], 17);
  ASSERT_EQ(j["terms"].size(), 10u);
  // Seed README: coded model 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A² + ...
  const nlohmann::json& intercept = Row(j["coefficients"], "term", "Intercept");
  EXPECT_NEAR(intercept["estimate"].get<double>(), 40.80, kTwoDecimals);
  EXPECT_NEAR(Row(j["coefficients"], "term", "BC")["estimate"].get<double>(), 13.50, kTwoDecimals);
  EXPECT_NEAR(Row(j["coefficients"], "term", "A^2")["estimate"].get<double>(), 7.975, kTwoDecimals);
  // ANOVA: model F 5.87 p 0.0146; lack of fit 216.75, F 2.05, p 0.2492; residual 357.55 on 7 df.
  const nlohmann::json& model = Row(j["anova"], "source", "model");
  EXPECT_NEAR(model["f"].get<double>(), 5.87, kTwoDecimals);
  EXPECT_NEAR(model["p"].get<double>(), 0.0146, kFourDecimals);
  EXPECT_NEAR(model["ss"].get<double>(), 2698.45, kTwoDecimals);
  EXPECT_EQ(model["df"], 9);
  const nlohmann::json& lof = Row(j["anova"], "source", "lack_of_fit");
  EXPECT_NEAR(lof["ss"].get<double>(), 216.75, kTwoDecimals);
  EXPECT_NEAR(lof["f"].get<double>(), 2.05, kTwoDecimals);
  EXPECT_NEAR(lof["p"].get<double>(), 0.2492, kFourDecimals);
  EXPECT_NEAR(Row(j["anova"], "source", "residual")["ss"].get<double>(), 357.55, kTwoDecimals);
  EXPECT_TRUE(Row(j["anova"], "source", "residual")["f"].is_null()) << "untested F is null, not NaN";
  EXPECT_NEAR(j["fit"]["r2"].get<double>(), 0.883, kThreeDecimals);
  // Canonical analysis (issue 2): a saddle with eigenvalues 13.875, 10.484, -2.684.
  EXPECT_EQ(j["canonical"]["nature"], "saddle");
  ASSERT_EQ(j["canonical"]["eigenvalues"].size(), 3u);
  EXPECT_NEAR(j["canonical"]["eigenvalues"][0].get<double>(), 13.875, kThreeDecimals);
  EXPECT_NEAR(j["canonical"]["eigenvalues"][1].get<double>(), 10.484, kThreeDecimals);
  EXPECT_NEAR(j["canonical"]["eigenvalues"][2].get<double>(), -2.684, kThreeDecimals);
  // Contribution rates A 2.41, B 1.94, C 2.39 (the paper truncates to 2 decimals), ranking omega > lM > theta.
  const nlohmann::json& k_omega = Row(j["contribution"], "factor", "omega");
  const nlohmann::json& k_theta = Row(j["contribution"], "factor", "theta");
  const nlohmann::json& k_lm = Row(j["contribution"], "factor", "lM");
  EXPECT_NEAR(std::floor(k_omega["k"].get<double>() * 100) / 100, 2.41, kTruncation);
  EXPECT_NEAR(std::floor(k_theta["k"].get<double>() * 100) / 100, 1.94, kTruncation);
  EXPECT_NEAR(std::floor(k_lm["k"].get<double>() * 100) / 100, 2.39, kTruncation);
  EXPECT_EQ(k_omega["rank"], 1);
  EXPECT_EQ(k_lm["rank"], 2);
  EXPECT_EQ(k_theta["rank"], 3);
  EXPECT_NE(j["equation"]["coded"].get<std::string>().find("+40.80"), std::string::npos) << j["equation"];
  EXPECT_EQ(j["diagnostics"].size(), 17u);
  EXPECT_EQ(j["diagnostics"][8]["run"], 9) << "run numbers come from the std column";
  for (const char* key : {"equation", "contribution", "fit_summary", "aliased", "removed", "warnings"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
}

TEST_F(AnalyzeCliTest, SeedAsPrintedGivesTheIndependentToolsIntercept) {
  // Issue 2: with omega's centre written 3.00 (coded -0.013), independent tools give intercept 40.885, SSE 358.06.
  Result r = Run(With(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv"), {"--format=json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(Row(j["coefficients"], "term", "Intercept")["estimate"].get<double>(), 40.885, kThreeDecimals);
  EXPECT_NEAR(Row(j["anova"], "source", "residual")["ss"].get<double>(), 358.06, kTwoDecimals);
}

TEST_F(AnalyzeCliTest, TextReportIsTheDefault) {
  Result r = Run(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"Lack of Fit", "Pure Error", "Cor Total", "Sum of Squares", "Adeq Precision",
                        "Final equation in terms of actual factors", "Canonical analysis"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << "'" << s << "' not in\n" << r.out;
  }
  // The model row as the paper prints it: SS 2698.45, 9 df, MS 299.83, F 5.87, p 0.0146.
  EXPECT_NE(r.out.find("2698.45   9       299.83     5.87   0.0146  significant"), std::string::npos) << r.out;
  // Lack of fit as the paper prints it: SS 216.75, 3 df, MS 72.25, F 2.05, p 0.2492.
  EXPECT_NE(r.out.find("Lack of Fit          216.75   3        72.25     2.05   0.2492  not significant"),
            std::string::npos)
      << r.out;
}

TEST_F(AnalyzeCliTest, ColumnMappingBomAndCrlf) {
  // A spreadsheet export: UTF-8 BOM, CRLF, other column names, run numbers in a "run" column.
  const std::string csv = WriteTable("renamed.csv", "\xEF\xBB\xBFrun,w,t,l,y", SeedDataLines(), "\r\n");
  Result r = Run({"analyze", csv, "--factor", "omega=w:2.62:3.39", "--factor", "theta=t:140:170", "--factor",
                  "lM=l:40:58", "--response", "success=y", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["response"], "success");
  EXPECT_EQ(j["n"], 17);
  EXPECT_EQ(j["diagnostics"][16]["run"], 17);
  // The same numbers as the seed paper: intercept 40.80, model F 5.87.
  EXPECT_NEAR(Row(j["coefficients"], "term", "Intercept")["estimate"].get<double>(), 40.80, kTwoDecimals);
  EXPECT_NEAR(Row(j["anova"], "source", "model")["f"].get<double>(), 5.87, kTwoDecimals);
}

TEST_F(AnalyzeCliTest, BackwardReductionKeepsHierarchy) {
  Result r = Run(With(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv"),
                      {"--reduce", "--alpha-out", "0.10", "--format", "json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  // Seed ANOVA p-values above 0.10: B 0.2561 (kept: AB and BC contain it), AC 0.1370, B² 0.1054.
  // Backward reduction removes the least significant removable term first: AC.
  ASSERT_FALSE(j["removed"].empty()) << r.out;
  EXPECT_EQ(j["removed"][0], "AC");
  bool has_b = false;
  for (const auto& t : j["terms"]) has_b = has_b || t == "B";
  EXPECT_TRUE(has_b) << "hierarchy keeps B while AB or BC stay: " << j["terms"];
  for (const auto& t : j["removed"]) {
    const nlohmann::json* none = nullptr;
    for (const auto& c : j["coefficients"]) {
      if (c["term"] == t) none = &c;
    }
    EXPECT_EQ(none, nullptr) << t << " was removed but still has a coefficient";
  }
}

TEST_F(AnalyzeCliTest, BlockedCcdMatchesDesignExpertConventions) {
  // ChemReact (Myers, Montgomery & Anderson-Cook Table 7.6; tests/data/chemreact.csv): 2 blocks, Design-Expert
  // convention values from the shared reference file: Block SS 69.531429, Model F 206.3846, R² 0.993262,
  // intercept 81.866662, lack of fit p 0.6851, stationary point Time 86.861477, Temp 176.671901.
  Result r = Run({"analyze", std::string(FIELDTUNE_TEST_DATA) + "/chemreact.csv", "--factor", "Time:80:90",
                  "--factor", "Temp:170:180", "--response", "Yield", "--block", "Block", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 14);
  EXPECT_NEAR(Row(j["anova"], "source", "block")["ss"].get<double>(), 69.531429, kSixDecimals);
  EXPECT_NEAR(Row(j["anova"], "source", "model")["f"].get<double>(), 206.3846, kFourDecimals);
  EXPECT_NEAR(Row(j["anova"], "source", "lack_of_fit")["p"].get<double>(), 0.6851, kFourDecimals);
  EXPECT_NEAR(j["fit"]["r2"].get<double>(), 0.993262, kSixDecimals);
  EXPECT_NEAR(Row(j["coefficients"], "term", "Intercept")["estimate"].get<double>(), 81.866662, kSixDecimals);
  ASSERT_EQ(j["canonical"]["stationary_point"]["actual"].size(), 2u);
  EXPECT_NEAR(j["canonical"]["stationary_point"]["actual"][0].get<double>(), 86.861477, kSixDecimals);
  EXPECT_NEAR(j["canonical"]["stationary_point"]["actual"][1].get<double>(), 176.671901, kSixDecimals);
  EXPECT_EQ(j["canonical"]["nature"], "maximum");
}

// heli (Box, Hunter & Hunter 2005 Table 12.5, as in R rsm; tests/data/heli.csv): a blocked 4-factor CCD with two
// responses, ave (flight time, to maximise) and logSD (100 log SD of the times, to minimise).
static std::vector<std::string> HeliArgs(const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"analyze", std::string(FIELDTUNE_TEST_DATA) + "/heli.csv", "--factor", "x1:-1:1",
                                   "--factor", "x2:-1:1", "--factor", "x3:-1:1", "--factor", "x4:-1:1",
                                   "--block", "block"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// An exact identity: the same computation on the same input (a single-response run and its part of a
// multi-response run), or a formula evaluated by hand on the printed JSON numbers.
constexpr double kIdentity = 1e-12;
// The optimiser's settings of the same problem run twice in one process and once in another (same starts).
constexpr double kSameOptimum = 1e-9;

TEST_F(AnalyzeCliTest, TwoResponsesAnalysedAndOptimisedTogether) {
  const std::vector<std::string> goals = {"--goal", "ave=maximize", "--goal", "logSD=minimize", "--importance",
                                          "ave=5", "--importance", "logSD=2"};
  std::vector<std::string> multi_args = HeliArgs({"--response", "ave,logSD", "--format", "json"});
  multi_args.insert(multi_args.end(), goals.begin(), goals.end());
  Result multi = Run(multi_args);
  ASSERT_EQ(multi.exit_code, 0) << multi.err;
  // The same with the responses given as two --response options: the same document.
  std::vector<std::string> repeated_args = HeliArgs({"--response", "ave", "--response", "logSD", "--format", "json"});
  repeated_args.insert(repeated_args.end(), goals.begin(), goals.end());
  Result repeated = Run(repeated_args);
  ASSERT_EQ(repeated.exit_code, 0) << repeated.err;
  EXPECT_EQ(multi.out, repeated.out);
  Result ave = Run(HeliArgs({"--response", "ave", "--goal", "ave=maximize", "--format", "json"}));
  Result logsd = Run(HeliArgs({"--response", "logSD", "--goal", "logSD=minimize", "--format", "json"}));
  ASSERT_EQ(ave.exit_code, 0) << ave.err;
  ASSERT_EQ(logsd.exit_code, 0) << logsd.err;
  const nlohmann::json j = nlohmann::json::parse(multi.out);
  const nlohmann::json singles[] = {nlohmann::json::parse(ave.out), nlohmann::json::parse(logsd.out)};

  // Per-response analyses in --response order; each equals its single-response analysis.
  ASSERT_EQ(j["responses"].size(), 2u);
  EXPECT_EQ(j["responses"][0]["response"], "ave");
  EXPECT_EQ(j["responses"][1]["response"], "logSD");
  for (int i = 0; i < 2; ++i) {
    const nlohmann::json& coefs = j["responses"][i]["coefficients"];
    ASSERT_EQ(coefs.size(), singles[i]["coefficients"].size());
    for (size_t c = 0; c < coefs.size(); ++c) {
      EXPECT_EQ(coefs[c]["term"], singles[i]["coefficients"][c]["term"]);
      EXPECT_NEAR(coefs[c]["estimate"].get<double>(), singles[i]["coefficients"][c]["estimate"].get<double>(),
                  kIdentity);
    }
  }
  // ave's coefficients are R rsm's (shared reference heli_bhh2_table12_5_ccd4_blocked.txt, printed to 9 decimals).
  const std::vector<std::pair<std::string, double>> rsm_ave = {
      {"A", -0.083333333}, {"B", 5.083333333}, {"C", 0.25},      {"D", -6.083333333}, {"AB", -2.875},
      {"AC", -3.75},       {"AD", 4.375},      {"BC", 4.625},    {"BD", -1.5},        {"CD", -2.125},
      {"A^2", -2.0375},    {"B^2", -1.6625},   {"C^2", -2.5375}, {"D^2", -0.1625}};
  constexpr double kNineDecimals = 5e-10;
  for (const auto& [term, estimate] : rsm_ave) {
    EXPECT_NEAR(Row(j["responses"][0]["coefficients"], "term", term)["estimate"].get<double>(), estimate,
                kNineDecimals)
        << term;
  }

  // One optimum block: a model optimum per response with a max/min goal, each the single-response run's optimum.
  const nlohmann::json& optimum = j["optimum"];
  ASSERT_EQ(optimum["model_optima"].size(), 2u);
  const char* goal_names[] = {"maximize", "minimize"};
  for (int i = 0; i < 2; ++i) {
    const nlohmann::json& mo = optimum["model_optima"][i];
    const nlohmann::json& so = singles[i]["optimum"]["model_optima"][0];
    EXPECT_EQ(mo["response"], j["responses"][i]["response"]);
    EXPECT_EQ(mo["goal"], goal_names[i]);
    std::printf("model optimum %s %s: %.6f at %s\n", mo["response"].get<std::string>().c_str(), goal_names[i],
                mo["predicted"].get<double>(), mo["settings"]["coded"].dump().c_str());
    EXPECT_NEAR(mo["predicted"].get<double>(), so["predicted"].get<double>(), kSameOptimum);
    for (const std::string key : {"x1", "x2", "x3", "x4"}) {
      EXPECT_NEAR(mo["settings"]["coded"][key].get<double>(), so["settings"]["coded"][key].get<double>(),
                  kSameOptimum)
          << key;
    }
  }

  // Desirability over both responses. Limits default to the observed ranges (the data table: ave 344..397,
  // logSD 51..112); each solution's d is computed here by hand from its predicted values, and D is the
  // importance-weighted geometric mean (d_ave^5 d_logSD^2)^(1/7).
  const nlohmann::json& des = optimum["desirability"];
  ASSERT_EQ(des["goals"].size(), 2u);
  const double lower[] = {344, 51}, upper[] = {397, 112};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(des["goals"][i]["lower"].get<double>(), lower[i], kIdentity);
    EXPECT_NEAR(des["goals"][i]["upper"].get<double>(), upper[i], kIdentity);
  }
  EXPECT_EQ(des["goals"][0]["importance"], 5);
  EXPECT_EQ(des["goals"][1]["importance"], 2);
  ASSERT_GE(des["solutions"].size(), 1u);
  double previous = 1.0;
  for (const nlohmann::json& s : des["solutions"]) {
    ASSERT_EQ(s["responses"].size(), 2u);
    const double y_ave = s["responses"][0]["predicted"].get<double>();
    const double y_sd = s["responses"][1]["predicted"].get<double>();
    const double d_ave = std::clamp((y_ave - lower[0]) / (upper[0] - lower[0]), 0.0, 1.0);
    const double d_sd = std::clamp((upper[1] - y_sd) / (upper[1] - lower[1]), 0.0, 1.0);
    const double overall = std::pow(std::pow(d_ave, 5) * std::pow(d_sd, 2), 1.0 / 7.0);
    std::printf("solution D %.6f (by hand %.6f): ave %.4f d %.6f, logSD %.4f d %.6f\n",
                s["desirability"].get<double>(), overall, y_ave, d_ave, y_sd, d_sd);
    EXPECT_NEAR(s["responses"][0]["desirability"].get<double>(), d_ave, kIdentity);
    EXPECT_NEAR(s["responses"][1]["desirability"].get<double>(), d_sd, kIdentity);
    EXPECT_NEAR(s["desirability"].get<double>(), overall, kIdentity);
    EXPECT_LE(s["desirability"].get<double>(), previous + kIdentity) << "best first";
    previous = s["desirability"].get<double>();
  }
  // Neither model optimum alone is the compromise: the best D lies strictly between 0 and 1.
  EXPECT_GT(des["solutions"][0]["desirability"].get<double>(), 0.0);
  EXPECT_LT(des["solutions"][0]["desirability"].get<double>(), 1.0);

  // The text report shows both analyses, both model optima and the desirability answer with each response's d.
  std::vector<std::string> text_args = HeliArgs({"--response", "ave,logSD"});
  text_args.insert(text_args.end(), goals.begin(), goals.end());
  Result text = Run(text_args);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const std::string needle :
       {"=== Response 1 of 2: ave ===", "=== Response 2 of 2: logSD ===", "Response: ave", "Response: logSD",
        "ave model maximize at", "logSD model minimize at", "desirability D ", "    ave d ", "    logSD d "}) {
    EXPECT_NE(text.out.find(needle), std::string::npos) << "'" << needle << "' not in the report";
  }
}

TEST_F(AnalyzeCliTest, ConstraintCutsOffTheUnvisitedCorner) {
  // The seed model's own maximum over the cube is 88.7 % at omega 3.39, theta 140, lM 40 (seed README); the
  // constraint omega - 0.01 theta - 0.01 lM <= 1.55 cuts that corner (1.59) off, and its ">=" form is the same.
  constexpr double kPaperMaximum = 88.7;
  constexpr double kResidual = 1e-6;  // natural units of the constraint: SLSQP's feasibility at convergence
  const std::string csv = std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv";
  Result le = Run(With(SeedArgs(csv), {"--goal", "success=maximize", "--constraint",
                                       "omega - 0.01*theta - 0.01*lM <= 1.55", "--format", "json"}));
  Result ge = Run(With(SeedArgs(csv), {"--goal", "success=maximize", "--constraint",
                                       "-omega+1e-2*theta+0.01*lM>=-1.55", "--format", "json"}));
  ASSERT_EQ(le.exit_code, 0) << le.err;
  ASSERT_EQ(ge.exit_code, 0) << ge.err;
  const nlohmann::json a = nlohmann::json::parse(le.out)["optimum"], b = nlohmann::json::parse(ge.out)["optimum"];
  const nlohmann::json& best = a["model_optima"][0];
  const nlohmann::json& x = best["settings"]["actual"];
  const double residual = x["omega"].get<double>() - 0.01 * x["theta"].get<double>() - 0.01 * x["lM"].get<double>() -
                          1.55;
  std::printf("constrained optimum %s: %.4f, residual %.3g\n", x.dump().c_str(), best["predicted"].get<double>(),
              residual);
  EXPECT_NEAR(residual, 0.0, kResidual);
  EXPECT_TRUE(best["flags"]["on_boundary"].get<bool>());
  EXPECT_LT(best["predicted"].get<double>(), kPaperMaximum);
  EXPECT_EQ(a["region"]["constraints"].size(), 1u);
  for (const std::string key : {"omega", "theta", "lM"}) {
    EXPECT_NEAR(b["model_optima"][0]["settings"]["coded"][key].get<double>(), best["settings"]["coded"][key].get<double>(),
                kSameOptimum)
        << key;
  }
  ExpectOneLineError(Run(With(SeedArgs(csv), {"--constraint", "omega+speed<=4"})), 2, {"no factor 'speed'"});
  ExpectOneLineError(Run(With(SeedArgs(csv), {"--constraint", "omega<=2"})), 2, {"excludes the design centre"});
  ExpectOneLineError(Run(With(SeedArgs(csv), {"--constraint", "omega<4<=5"})), 2, {"bad --constraint"});
  ExpectOneLineError(Run(With(SeedArgs(csv), {"--constraint", "omega=4"})), 2, {"expected one '<=' or '>='"});
}

TEST_F(AnalyzeCliTest, SuggestionsOverTwoGoalsExploreTheDesirability) {
  // Identity: the seed's success twice (key "copy" reads the same column) under two maximize goals of equal importance
  // with the default limits 30..74 % (the observed range) gives every run D = d = (y - 30) / 44, an increasing affine
  // map of y, which leaves Suggest's choices unchanged: the suggestions are the single-response ones.
  constexpr double kLow = 30, kHigh = 74;  // the seed table's lowest and best runs
  const std::string csv = std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv";
  Result single = Run(With(SeedArgs(csv), {"--goal", "success=maximize", "--suggest", "4", "--format", "json"}));
  Result two = Run(With(SeedArgs(csv), {"--response", "copy=success", "--goal", "success=maximize", "--goal",
                                        "copy=maximize", "--suggest", "4", "--format", "json"}));
  ASSERT_EQ(single.exit_code, 0) << single.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const nlohmann::json a = nlohmann::json::parse(single.out), b = nlohmann::json::parse(two.out);
  EXPECT_EQ(a["suggest"]["response"], "success");
  EXPECT_EQ(b["suggest"]["response"], "desirability");
  EXPECT_EQ(b["suggest"]["responses"], nlohmann::json::array({"success", "copy"}));
  ASSERT_EQ(a["suggestions"].size(), b["suggestions"].size());
  for (size_t i = 0; i < a["suggestions"].size(); ++i) {
    const nlohmann::json &s = a["suggestions"][i], &t = b["suggestions"][i];
    std::printf("%s %s predicted %s | D %s\n", s["reason"].get<std::string>().c_str(),
                s["settings"]["coded"].dump().c_str(), s["predicted"].dump().c_str(), t["predicted"].dump().c_str());
    EXPECT_EQ(s["reason"], t["reason"]);
    for (const std::string key : {"omega", "theta", "lM"}) {
      EXPECT_NEAR(s["settings"]["coded"][key].get<double>(), t["settings"]["coded"][key].get<double>(), kSameOptimum)
          << key;
    }
    if (s["predicted"].is_number()) {
      EXPECT_NEAR((s["predicted"].get<double>() - kLow) / (kHigh - kLow), t["predicted"].get<double>(), kSameOptimum);
    }
  }
}

TEST_F(AnalyzeCliTest, ResponseGivenTwiceIsAUsageError) {
  ExpectOneLineError(Run(HeliArgs({"--response", "ave,logSD", "--response", "ave"})), 2,
                     {"response 'ave' is given twice"});
}

TEST_F(AnalyzeCliTest, MissingFile) {
  Result r = Run(SeedArgs(dir_ + "/does_not_exist.csv"));
  ExpectOneLineError(r, 1, {"does_not_exist.csv", "cannot open"});
}

TEST_F(AnalyzeCliTest, MissingColumnIsNamed) {
  Result r = Run({"analyze", std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv", "--factor", "omega:2.62:3.39",
                  "--factor", "speed:1:2", "--response", "success"});
  ExpectOneLineError(r, 1, {"column 'speed' not found", "std, omega, theta, lM, success"});
}

TEST_F(AnalyzeCliTest, NonNumberNamesRowAndColumn) {
  std::vector<std::string> lines = SeedDataLines();
  lines[6] = "7,2.62,abc,58,52";
  const std::string csv = WriteTable("bad_value.csv", "std,omega,theta,lM,success", lines);
  Result r = Run(SeedArgs(csv));
  ExpectOneLineError(r, 1, {"row 7", "column 'theta'", "'abc' is not a number"});
}

TEST_F(AnalyzeCliTest, FewerRunsThanTermsSaysBothCounts) {
  std::vector<std::string> lines = SeedDataLines();
  lines.resize(6);
  const std::string csv = WriteTable("short.csv", "std,omega,theta,lM,success", lines);
  Result r = Run(SeedArgs(csv));
  ExpectOneLineError(r, 1, {"6 runs", "quadratic model has 10 terms"});
}

TEST_F(AnalyzeCliTest, FactorWithLowNotBelowHigh) {
  Result r = Run({"analyze", std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv", "--factor", "omega:3.39:2.62",
                  "--factor", "theta:140:170", "--factor", "lM:40:58", "--response", "success"});
  ExpectOneLineError(r, 2, {"factor 'omega'", "low 3.39 must be less than high 2.62"});
}

TEST_F(AnalyzeCliTest, BadFactorSpec) {
  Result r = Run({"analyze", std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv", "--factor", "omega-2.62-3.39",
                  "--response", "success"});
  ExpectOneLineError(r, 2, {"bad --factor 'omega-2.62-3.39'", "KEY:LOW:HIGH"});
}

TEST_F(AnalyzeCliTest, UnknownOption) {
  Result r = Run(With(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd.csv"), {"--optimise"}));
  ExpectOneLineError(r, 2, {"unknown option '--optimise'"});
}

TEST_F(AnalyzeCliTest, SingularDesign) {
  // Every run at the same magnet distance: nothing about lM can be estimated.
  std::vector<std::string> lines = SeedDataLines();
  for (std::string& line : lines) {  // std,omega,theta,lM,success: replace the lM cell by 49
    const size_t third = line.find(',', line.find(',', line.find(',') + 1) + 1);
    const size_t fourth = line.find(',', third + 1);
    line = line.substr(0, third + 1) + "49" + line.substr(fourth);
  }
  Result r = Run(SeedArgs(WriteTable("singular.csv", "std,omega,theta,lM,success", lines)));
  ExpectOneLineError(r, 1, {"lM"});
}

// R's glm values (tests/data/binomial_glm_reference.csv, printed by tests/reference_r/binomial_glm.R): the value of
// (dataset, family, kind, name).
double RReference(const std::string& dataset, const std::string& family, const std::string& kind,
                  const std::string& name) {
  std::istringstream in(ReadAll(std::string(FIELDTUNE_TEST_DATA) + "/binomial_glm_reference.csv"));
  const std::string key = dataset + "," + family + "," + kind + "," + name + ",";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(key.size()));
  }
  ADD_FAILURE() << "no R reference " << key;
  return NAN;
}

// R prints 17 digits; the CLI's JSON round-trips doubles.
constexpr double kRRelative = 1e-6;

void ExpectR(const std::string& what, double actual, double expected) {
  EXPECT_NEAR(actual, expected, kRRelative * std::fabs(expected)) << what;
}

// --family quasibinomial --attempts 300: the seed's rates as successes out of 300 (rate x 3), as R's glm sees them.
TEST_F(AnalyzeCliTest, SeedQuasiBinomialSurfaceMatchesR) {
  Result r = Run(With(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv"),
                      {"--family", "quasibinomial", "--attempts", "300", "--format", "json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"], "quadratic") << "the least-squares analysis stays";
  const nlohmann::json& b = j["binomial"];
  EXPECT_EQ(b["family"], "quasibinomial");
  EXPECT_EQ(b["model"], "quadratic");
  EXPECT_EQ(b["attempts"].get<double>(), 17 * 300);
  ExpectR("deviance", b["fit"]["deviance"].get<double>(), RReference("seed", "quasibinomial", "deviance", ""));
  ExpectR("dispersion", b["fit"]["dispersion"].get<double>(), RReference("seed", "quasibinomial", "dispersion", ""));
  for (const nlohmann::json& c : b["coefficients"]) {
    const std::string term = c["term"];
    ExpectR(term + " estimate", c["estimate"].get<double>(), RReference("seed", "quasibinomial", "estimate", term));
    ExpectR(term + " se", c["std_error"].get<double>(), RReference("seed", "quasibinomial", "se", term));
  }
  ASSERT_EQ(b["deviance_table"].size(), 9u);
  for (const nlohmann::json& t : b["deviance_table"]) {
    const std::string term = t["term"];
    ExpectR(term + " F", t["f"].get<double>(), RReference("seed", "quasibinomial", "drop_f", term));
    ExpectR(term + " p", t["p"].get<double>(), RReference("seed", "quasibinomial", "drop_f_p", term));
  }
  ExpectR("lack of fit F", b["lack_of_fit"]["f"].get<double>(), RReference("seed", "quasibinomial", "lof_f", ""));
  // The optimum's interval is a rate: inside 0..100 % (the least-squares PI reaches 114.7 %).
  const nlohmann::json& o = b["optimum"];
  ASSERT_TRUE(o.is_object());
  EXPECT_GE(o["ci_low"].get<double>(), 0.0);
  EXPECT_LE(o["ci_high"].get<double>(), 100.0);
  EXPECT_LE(o["ci_low"].get<double>(), o["rate"].get<double>());
  EXPECT_GE(o["ci_high"].get<double>(), o["rate"].get<double>());
  EXPECT_NE(b["read_me"].get<std::string>().find("Read the binomial"), std::string::npos);
}

// --successes and --attempts columns (Bliss's beetles): the logit surface is R's binomial fit and the least-squares
// response is the rate 100 x killed / beetles.
TEST_F(AnalyzeCliTest, SuccessesAndAttemptsColumnsGiveTheBinomialFitAndTheRate) {
  const std::string csv = std::string(FIELDTUNE_TEST_DATA) + "/beetle_bliss.csv";
  Result r = Run({"analyze", csv, "--factor", "dose:1.6907:1.8839", "--family", "binomial", "--successes", "killed",
                  "--attempts", "beetles", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["response"], "killed");
  const double beetles[] = {59, 60, 62, 56, 63, 59, 62, 60}, killed[] = {6, 13, 18, 28, 52, 53, 61, 60};
  double mean = 0;
  for (int i = 0; i < 8; ++i) mean += 100 * killed[i] / beetles[i] / 8;
  EXPECT_NEAR(j["fit"]["mean"].get<double>(), mean, 1e-9) << "the least-squares response is the rate in %";
  const nlohmann::json& b = j["binomial"];
  ExpectR("deviance", b["fit"]["deviance"].get<double>(), RReference("beetle", "binomial", "deviance", ""));
  ExpectR("AIC", b["fit"]["aic"].get<double>(), RReference("beetle", "binomial", "aic", ""));
  for (const nlohmann::json& t : b["deviance_table"]) {
    const std::string term = t["term"];
    ExpectR(term + " LR", t["lr_chisq"].get<double>(), RReference("beetle", "binomial", "drop_lr_chisq", term));
  }
  EXPECT_TRUE(b["lack_of_fit"].is_null()) << "no replicated settings";
}

TEST_F(AnalyzeCliTest, BinomialTextSectionFollowsTheLeastSquaresReport) {
  Result r = Run(With(SeedArgs(std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv"),
                      {"--family", "binomial", "--attempts", "300"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const size_t anova = r.out.find("ANOVA for the quadratic model");
  const size_t deviance = r.out.find("Analysis of deviance (Type III");
  ASSERT_NE(anova, std::string::npos) << r.out;
  ASSERT_NE(deviance, std::string::npos) << r.out;
  EXPECT_LT(anova, deviance);
  EXPECT_NE(r.out.find("Read the binomial (logit) surface"), std::string::npos);
  EXPECT_NE(r.out.find("quasi-binomial"), std::string::npos) << "the overdispersion is said under the binomial family";
}

TEST_F(AnalyzeCliTest, BinomialRunWithZeroAttemptsIsRefused) {
  const std::string csv = WriteFile("zero.csv", "dose,n,killed\n1.69,59,6\n1.72,0,0\n1.75,62,18\n1.78,56,28\n");
  Result r = Run({"analyze", csv, "--factor", "dose:1.69:1.78", "--model", "linear", "--family", "binomial",
                  "--successes", "killed", "--attempts", "n"});
  ExpectOneLineError(r, 1, {"row 2", "attempts 0"});
  const std::string more = WriteFile("more.csv", "dose,n,killed\n1.69,59,60\n1.72,60,13\n1.75,62,18\n");
  ExpectOneLineError(Run({"analyze", more, "--factor", "dose:1.69:1.75", "--model", "linear", "--family", "binomial",
                          "--successes", "killed", "--attempts", "n"}),
                     1, {"row 1", "outside"});
}

TEST_F(AnalyzeCliTest, BinomialUsageErrors) {
  const std::string seed = std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv";
  ExpectOneLineError(Run(With(SeedArgs(seed), {"--family", "binomial"})), 2, {"--attempts"});
  ExpectOneLineError(Run(With(SeedArgs(seed), {"--attempts", "300"})), 2, {"--family"});
  ExpectOneLineError(Run(With(SeedArgs(seed), {"--family", "poisson", "--attempts", "300"})), 2, {"--family"});
  ExpectOneLineError(Run(With(SeedArgs(seed), {"--family", "binomial", "--attempts", "trials"})), 1, {"trials"});
}

TEST_F(AnalyzeCliTest, UsageAndHelp) {
  Result help = Run({"analyze", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("usage: fieldtune analyze FILE.csv"), std::string::npos) << help.out;
  Result none = Run({});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("analyze"), std::string::npos);
  Result unknown = Run({"frobnicate"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("unknown command 'frobnicate'"), std::string::npos);
}

}  // namespace
