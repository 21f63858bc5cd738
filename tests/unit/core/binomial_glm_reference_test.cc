// FitBinomialGlm() against R 4.2.2's glm (binomial and quasibinomial): tests/data/binomial_glm_reference.csv, printed
// by tests/reference_r/binomial_glm.R, on the seed study as successes out of 300 per run (rate x 3) and on Bliss's
// beetle mortality (tests/data/beetle_bliss.csv) - coefficients, SEs, Wald tests, deviances, dispersion, per-term LR
// chi-squared / F and p, deviance lack of fit, log-likelihood, pseudo-R2 and rate predictions with CIs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <tuple>

#include "core/binomial_glm.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

using testing_util::ReadFixture;
using testing_util::Table;

// R prints 17 significant digits of a fit converged to 1e-14; ours converges to 1e-10 (predicted deviance change).
constexpr double kRelative = 1e-6;
// Below this a quantity is compared absolutely (no value in the reference is this small and nonzero but a p-value).
constexpr double kAbsoluteFloor = 1e-300;

using Key = std::tuple<std::string, std::string, std::string, std::string>;  // dataset, family, kind, name

class Reference {
 public:
  Reference() {
    const Table t = ReadFixture("binomial_glm_reference.csv");
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const auto& row = t.rows[r];
      values_[{row[0], row[1], row[2], row[3]}] = t.Number(r, "value");
    }
  }
  bool Has(const Key& key) const { return values_.count(key) > 0; }
  double Get(const Key& key) const {
    auto it = values_.find(key);
    EXPECT_NE(it, values_.end()) << "no reference " << std::get<0>(key) << "," << std::get<1>(key) << ","
                                 << std::get<2>(key) << "," << std::get<3>(key);
    return it == values_.end() ? NAN : it->second;
  }
  size_t size() const { return values_.size(); }

 private:
  std::map<Key, double> values_;
};

// Compares and remembers the largest relative difference of the whole file (printed at the end).
class Matcher {
 public:
  Matcher(const Reference& ref, std::string dataset, std::string family)
      : ref_(ref), dataset_(std::move(dataset)), family_(std::move(family)) {}

  void Expect(const std::string& kind, const std::string& name, double actual) {
    const double expected = ref_.Get({dataset_, family_, kind, name});
    const double scale = std::max(std::fabs(expected), kAbsoluteFloor);
    const double rel = std::fabs(actual - expected) / scale;
    EXPECT_LE(rel, kRelative) << dataset_ << " " << family_ << " " << kind << " " << name << ": R " << expected
                              << ", ours " << actual;
    if (rel > max_relative_) {
      max_relative_ = rel;
      worst_ = kind + " " + name;
    }
    ++compared_;
  }
  double max_relative() const { return max_relative_; }
  const std::string& worst() const { return worst_; }
  int compared() const { return compared_; }

 private:
  const Reference& ref_;
  std::string dataset_, family_;
  double max_relative_ = 0;
  std::string worst_;
  int compared_ = 0;
};

BinomialDataset SeedDataset() {
  const Table t = ReadFixture("tea_bbd_midpoint.csv");
  BinomialDataset d;
  d.factors = {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170},
               {"lM", "lM", "mm", 40, 58}};
  d.response = "success";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    BinomialObservation o;
    o.coded = {d.factors[0].ToCoded(t.Number(r, "omega")), d.factors[1].ToCoded(t.Number(r, "theta")),
               d.factors[2].ToCoded(t.Number(r, "lM"))};
    o.successes = 3.0 * t.Number(r, "success");  // 3 x 100 attempts per run
    o.attempts = 300;
    o.run = static_cast<int>(r) + 1;
    d.runs.push_back(o);
  }
  return d;
}

BinomialDataset BeetleDataset() {
  const Table t = ReadFixture("beetle_bliss.csv");
  BinomialDataset d;
  d.factors = {{"dose", "log10 CS2", "log10 mg/l", 1.6907, 1.8839}};
  d.response = "killed";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    d.runs.push_back({{d.factors[0].ToCoded(t.Number(r, "dose"))}, t.Number(r, "killed"), t.Number(r, "beetles"),
                      static_cast<int>(r) + 1});
  }
  return d;
}

std::vector<double> ParsePoint(const std::string& key) {
  std::vector<double> p;
  std::stringstream ss(key);
  std::string cell;
  while (std::getline(ss, cell, ';')) p.push_back(std::stod(cell));
  return p;
}

// Every reference number of (dataset, family) against the fit.
void MatchAll(const Reference& ref, const std::string& dataset, const BinomialDataset& data, BinomialFamily family,
              const std::vector<std::string>& points) {
  BinomialGlmOptions options;
  options.family = family;
  StatusOr<BinomialAnalysis> fit = FitBinomialGlm(data, options);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const BinomialAnalysis& a = *fit;
  const std::string fam = BinomialFamilyName(family);
  EXPECT_EQ(a.family, fam);
  EXPECT_TRUE(a.fit.converged);
  EXPECT_FALSE(a.separation.detected);
  Matcher m(ref, dataset, fam);

  for (const GlmCoefficient& c : a.coefficients) {
    m.Expect("estimate", c.term, c.estimate);
    m.Expect("se", c.term, c.std_error);
    m.Expect("statistic", c.term, c.statistic);
    m.Expect("p", c.term, c.p);
    m.Expect("ci_low", c.term, c.ci_low);
    m.Expect("ci_high", c.term, c.ci_high);
  }
  m.Expect("deviance", "", a.fit.deviance);
  m.Expect("df_residual", "", a.fit.df_residual);
  m.Expect("null_deviance", "", a.fit.null_deviance);
  m.Expect("pearson_chisq", "", a.fit.pearson_chisq);
  m.Expect("dispersion", "", a.fit.dispersion);
  m.Expect("deviance_r2", "", a.fit.deviance_r2);
  if (family == BinomialFamily::kBinomial) {
    m.Expect("log_likelihood", "", a.fit.log_likelihood);
    m.Expect("null_log_likelihood", "", a.fit.null_log_likelihood);
    m.Expect("mcfadden_r2", "", a.fit.mcfadden_r2);
    m.Expect("aic", "", a.fit.aic);
  }
  ASSERT_EQ(a.deviance_table.size(), a.coefficients.size() - 1);
  for (const DevianceTest& t : a.deviance_table) {
    m.Expect("drop_deviance", t.term, t.deviance);
    m.Expect("drop_lr_chisq", t.term, t.lr_chisq);
    m.Expect("drop_chisq_p", t.term, t.chisq_p);
    if (family == BinomialFamily::kQuasiBinomial) {
      m.Expect("drop_f", t.term, t.f);
      m.Expect("drop_f_p", t.term, t.f_p);
      EXPECT_EQ(t.p, t.f_p) << "the quasi family tests by F";
    } else {
      EXPECT_EQ(t.p, t.chisq_p) << "the binomial family tests by chi-squared";
    }
  }
  if (ref.Has({dataset, fam, "lof_deviance", ""})) {
    ASSERT_TRUE(a.lack_of_fit.available);
    m.Expect("lof_deviance", "", a.lack_of_fit.lof_deviance);
    m.Expect("lof_df", "", a.lack_of_fit.lof_df);
    m.Expect("pe_deviance", "", a.lack_of_fit.pe_deviance);
    m.Expect("pe_df", "", a.lack_of_fit.pe_df);
    if (family == BinomialFamily::kBinomial) {
      m.Expect("lof_chisq_p", "", a.lack_of_fit.chisq_p);
    } else {
      m.Expect("pe_dispersion", "", a.lack_of_fit.pe_dispersion);
      m.Expect("lof_f", "", a.lack_of_fit.f);
      m.Expect("lof_f_p", "", a.lack_of_fit.f_p);
    }
  } else {
    EXPECT_FALSE(a.lack_of_fit.available) << "no replicated settings";
  }
  for (const std::string& key : points) {
    const RatePrediction p = PredictRate(a.model, ParsePoint(key), 0.95);
    m.Expect("pred_eta", key, p.eta);
    m.Expect("pred_se_eta", key, p.se_eta);
    m.Expect("pred_rate", key, p.rate);
    m.Expect("pred_ci_low", key, p.ci_low);
    m.Expect("pred_ci_high", key, p.ci_high);
  }
  std::cout << dataset << " " << fam << ": " << m.compared() << " numbers, max relative difference from R "
            << m.max_relative() << " (" << m.worst() << ")\n";
}

TEST(BinomialGlmReferenceTest, SeedStudyBinomialMatchesR) {
  MatchAll(Reference(), "seed", SeedDataset(), BinomialFamily::kBinomial,
           {"0;0;0", "1;-1;-1", "-0.5;0.5;0.25", "1;1;1"});
}

TEST(BinomialGlmReferenceTest, SeedStudyQuasiBinomialMatchesR) {
  MatchAll(Reference(), "seed", SeedDataset(), BinomialFamily::kQuasiBinomial,
           {"0;0;0", "1;-1;-1", "-0.5;0.5;0.25", "1;1;1"});
}

TEST(BinomialGlmReferenceTest, BlissBeetlesBinomialMatchesR) {
  MatchAll(Reference(), "beetle", BeetleDataset(), BinomialFamily::kBinomial, {"-1", "0", "0.3", "1"});
}

TEST(BinomialGlmReferenceTest, BlissBeetlesQuasiBinomialMatchesR) {
  MatchAll(Reference(), "beetle", BeetleDataset(), BinomialFamily::kQuasiBinomial, {"-1", "0", "0.3", "1"});
}

// The transcription of Bliss's data: the logit-linear fit's deviance is Dobson & Barnett's 11.23 (Table 7.3), here
// as R prints it, and our linear model in coded units has the same deviance (coding does not change the fit).
TEST(BinomialGlmReferenceTest, BeetleLogitLinearDevianceIsThePublishedOne) {
  const Reference ref;
  BinomialGlmOptions options;
  options.family = BinomialFamily::kBinomial;
  options.model.order = ModelOrder::kLinear;
  StatusOr<BinomialAnalysis> fit = FitBinomialGlm(BeetleDataset(), options);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const double r_deviance = ref.Get({"beetle", "binomial", "linear_natural_deviance", ""});
  EXPECT_NEAR(r_deviance, 11.23, 0.005) << "Dobson & Barnett print 11.23";
  EXPECT_NEAR(fit->fit.deviance, r_deviance, kRelative * r_deviance);
}

}  // namespace
}  // namespace fieldtune
