// BinomialAnalysisToJson: field-by-field mapping of core/binomial_glm.h onto snake_case JSON.
#include "server/codec/binomial_json.h"

#include <cstdio>

#include "server/codec/analysis_json.h"
#include "server/codec/optimum_json.h"

namespace fieldtune {
namespace {

using nlohmann::json;

json RateJson(const RatePrediction& p) {
  return {{"rate", JsonNumber(p.rate)},       {"ci_low", JsonNumber(p.ci_low)}, {"ci_high", JsonNumber(p.ci_high)},
          {"eta", JsonNumber(p.eta)},         {"se_eta", JsonNumber(p.se_eta)}};
}

json LackOfFitJson(const DevianceLackOfFit& l) {
  if (!l.available) return nullptr;
  return {{"settings", l.settings},           {"lof_deviance", JsonNumber(l.lof_deviance)}, {"lof_df", l.lof_df},
          {"pe_deviance", JsonNumber(l.pe_deviance)}, {"pe_df", l.pe_df},
          {"pe_dispersion", JsonNumber(l.pe_dispersion)}, {"chisq_p", JsonNumber(l.chisq_p)},
          {"f", JsonNumber(l.f)},             {"f_p", JsonNumber(l.f_p)},                {"p", JsonNumber(l.p)}};
}

json FitJson(const GlmFitStatistics& f) {
  return {{"deviance", JsonNumber(f.deviance)},
          {"df_residual", f.df_residual},
          {"null_deviance", JsonNumber(f.null_deviance)},
          {"df_null", f.df_null},
          {"deviance_p", JsonNumber(f.deviance_p)},
          {"pearson_chisq", JsonNumber(f.pearson_chisq)},
          {"dispersion", JsonNumber(f.dispersion)},
          {"pearson_dispersion", JsonNumber(f.pearson_dispersion)},
          {"deviance_r2", JsonNumber(f.deviance_r2)},
          {"mcfadden_r2", JsonNumber(f.mcfadden_r2)},
          {"log_likelihood", JsonNumber(f.log_likelihood)},
          {"aic", JsonNumber(f.aic)},
          {"iterations", f.iterations},
          {"converged", f.converged}};
}

json OptimumJson(const RateOptimum& o) {
  if (!o.available) return nullptr;
  json j = RateJson(o.prediction);
  j["coded"] = JsonNumbers(o.coded);
  j["actual"] = JsonNumbers(o.actual);
  j["on_boundary"] = o.flags.on_boundary;
  j["outside_design_hull"] = o.flags.outside_design_hull;
  j["unvisited_corner"] = o.flags.unvisited_corner;
  return j;
}

}  // namespace

nlohmann::json RateOptimumJson(const std::vector<Factor>& factors, const RateOptimum& o) {
  json j = RateJson(o.prediction);
  j["settings"] = SettingsJson(factors, o.coded);
  j["flags"] = {{"on_boundary", o.flags.on_boundary},
                {"outside_design_hull", o.flags.outside_design_hull},
                {"unvisited_corner", o.flags.unvisited_corner}};
  return j;
}

std::string BinomialReadMe(const BinomialAnalysis& a) {
  const double phi = a.fit.pearson_dispersion;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.2f", phi);
  std::string s = "Read the binomial (logit) surface: it weights each run by its attempts and the rate's binomial "
                  "variance and its intervals stay inside 0..100 %; the least-squares table is what Design-Expert "
                  "reports. ";
  if (a.family == "quasibinomial") {
    s += std::string("The runs vary ") + buf +
         " times as much as binomial sampling alone (Pearson dispersion); the quasi-binomial tests and intervals "
         "include that.";
  } else {
    s += std::string("Pearson dispersion ") + buf +
         (phi > 1.5 ? ": the runs vary more than binomial sampling, read the quasi-binomial family."
                    : ": binomial sampling explains the run-to-run variation.");
  }
  if (a.separation.detected) s += " Separation: see the warning before reading any estimate.";
  return s;
}

nlohmann::json BinomialAnalysisToJson(const BinomialAnalysis& a) {
  json coefficients = json::array();
  for (const GlmCoefficient& c : a.coefficients) {
    coefficients.push_back({{"term", c.term}, {"estimate", JsonNumber(c.estimate)},
                            {"std_error", JsonNumber(c.std_error)}, {"statistic", JsonNumber(c.statistic)},
                            {"p", JsonNumber(c.p)}, {"ci_low", JsonNumber(c.ci_low)},
                            {"ci_high", JsonNumber(c.ci_high)}});
  }
  json table = json::array();
  for (const DevianceTest& t : a.deviance_table) {
    table.push_back({{"term", t.term}, {"df", t.df}, {"deviance", JsonNumber(t.deviance)},
                     {"lr_chisq", JsonNumber(t.lr_chisq)}, {"chisq_p", JsonNumber(t.chisq_p)},
                     {"f", JsonNumber(t.f)}, {"f_p", JsonNumber(t.f_p)}, {"p", JsonNumber(t.p)}});
  }
  json contribution = json::array();
  for (const Contribution& c : a.contribution) {
    contribution.push_back({{"factor", c.factor}, {"k", JsonNumber(c.k)}, {"rank", c.rank}});
  }
  json runs = json::array();
  for (const RunFit& r : a.runs) {
    runs.push_back({{"run", r.run}, {"observed", JsonNumber(r.observed)}, {"fitted", JsonNumber(r.fitted)},
                    {"pearson_residual", JsonNumber(r.pearson_residual)},
                    {"deviance_residual", JsonNumber(r.deviance_residual)}});
  }
  return {{"response", a.response},
          {"family", a.family},
          {"link", "logit"},
          {"model", a.model_name},
          {"n", a.n},
          {"attempts", JsonNumber(a.attempts)},
          {"successes", JsonNumber(a.successes)},
          {"terms", a.terms},
          {"aliased", a.aliased},
          {"coefficients", coefficients},
          {"deviance_table", table},
          {"lack_of_fit", LackOfFitJson(a.lack_of_fit)},
          {"fit", FitJson(a.fit)},
          {"contribution", contribution},
          {"optimum", OptimumJson(a.optimum)},
          {"separation",
           {{"detected", a.separation.detected}, {"runs", a.separation.runs}, {"terms", a.separation.terms}}},
          {"runs", runs},
          {"warnings", a.warnings},
          {"read_me", BinomialReadMe(a)}};
}

}  // namespace fieldtune
