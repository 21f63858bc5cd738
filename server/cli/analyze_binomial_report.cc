// BinomialTextReport: the same table layout as the least-squares report (server/cli/text_format.h).
#include "server/cli/analyze_binomial_report.h"

#include <sstream>

#include "server/cli/text_format.h"
#include "server/codec/binomial_json.h"

namespace fieldtune {
namespace {

using text_format::Fixed;
using text_format::PrettyTerm;
using text_format::PValue;
using text_format::Stars;
using text_format::TextTable;

constexpr int kDecimals = 4;

std::string Rate(const RatePrediction& p) {
  return Fixed(p.rate, 2) + " %  (95 % CI " + Fixed(p.ci_low, 2) + " .. " + Fixed(p.ci_high, 2) + " %)";
}

}  // namespace

std::string BinomialTextReport(const BinomialAnalysis& a) {
  std::ostringstream out;
  const bool quasi = a.family == "quasibinomial";
  out << "\nBinomial (logit) surface: " << a.response << " as successes out of attempts, family " << a.family
      << "\n";
  out << "Runs: " << a.n << "    Attempts: " << Fixed(a.attempts, 0) << "    Successes: " << Fixed(a.successes, 0)
      << "    Model: " << a.model_name << " (logit scale, coded units)\n";

  out << "\nAnalysis of deviance (Type III: each term dropped from the full model"
      << (quasi ? "; F = deviance / df / dispersion" : "; likelihood-ratio chi-squared") << ")\n";
  TextTable d("LRRRRRL", {"Source", "Deviance", "df", quasi ? "Scaled dev." : "LR chi2", quasi ? "F-value" : "",
                          "p-value", ""});
  for (const DevianceTest& t : a.deviance_table) {
    d.Add({"  " + PrettyTerm(t.term), Fixed(t.deviance, kDecimals), std::to_string(t.df), Fixed(t.lr_chisq, kDecimals),
           quasi ? Fixed(t.f, kDecimals) : "", PValue(t.p), Stars(t.p)});
  }
  d.Add({"Residual", Fixed(a.fit.deviance, kDecimals), std::to_string(a.fit.df_residual), "", "",
         quasi ? "" : PValue(a.fit.deviance_p), ""});
  if (a.lack_of_fit.available) {
    const DevianceLackOfFit& l = a.lack_of_fit;
    d.Add({"  Lack of Fit", Fixed(l.lof_deviance, kDecimals), std::to_string(l.lof_df),
           quasi ? "" : Fixed(l.lof_deviance, kDecimals), quasi ? Fixed(l.f, kDecimals) : "", PValue(l.p),
           Stars(l.p)});
    d.Add({"  Pure Error", Fixed(l.pe_deviance, kDecimals), std::to_string(l.pe_df), "", "", "", ""});
  }
  d.Add({"Null", Fixed(a.fit.null_deviance, kDecimals), std::to_string(a.fit.df_null), "", "", "", ""});
  d.Render(out);

  out << "\nFit statistics\n";
  TextTable f("LR");
  f.Add({"Dispersion used", Fixed(a.fit.dispersion, kDecimals)});
  f.Add({"Pearson chi2 / df", Fixed(a.fit.pearson_chisq, kDecimals) + " / " + std::to_string(a.fit.df_residual) +
                                  " = " + Fixed(a.fit.pearson_dispersion, kDecimals)});
  f.Add({"Deviance R2 (1 - D/D0)", Fixed(a.fit.deviance_r2, kDecimals)});
  f.Add({"McFadden R2", Fixed(a.fit.mcfadden_r2, kDecimals)});
  if (!quasi) f.Add({"AIC", Fixed(a.fit.aic, kDecimals)});
  f.Add({"IRLS iterations", std::to_string(a.fit.iterations) + (a.fit.converged ? "" : " (not converged)")});
  f.Render(out);

  out << "\nCoefficients (logit scale, coded units; Wald " << (quasi ? "t" : "z") << " tests)\n";
  TextTable c("LRRRRRR", {"Term", "Estimate", "Std Error", quasi ? "t" : "z", "p-value", "95% CI Low",
                          "95% CI High"});
  for (const GlmCoefficient& k : a.coefficients) {
    c.Add({PrettyTerm(k.term), Fixed(k.estimate, kDecimals), Fixed(k.std_error, kDecimals),
           Fixed(k.statistic, 2), PValue(k.p), Fixed(k.ci_low, kDecimals), Fixed(k.ci_high, kDecimals)});
  }
  c.Render(out);

  if (!a.contribution.empty()) {
    out << "\nContribution rates (K from the LR statistics in place of F)\n";
    TextTable k("LRR", {"Factor", "K", "Rank"});
    for (const Contribution& r : a.contribution) k.Add({r.factor, Fixed(r.k, 2), std::to_string(r.rank)});
    k.Render(out);
  }

  if (a.optimum.available) {
    out << "\nOptimum of the predicted rate over the region\n";
    TextTable o("LR");
    for (size_t j = 0; j < a.optimum.actual.size() && j < a.model.factors.size(); ++j) {
      o.Add({a.model.factors[j].key, Fixed(a.optimum.actual[j], 4) + "  (coded " + Fixed(a.optimum.coded[j], 3) + ")"});
    }
    o.Add({"rate", Rate(a.optimum.prediction)});
    o.Render(out);
    std::string flags;
    if (a.optimum.flags.on_boundary) flags += " on the region's boundary;";
    if (a.optimum.flags.outside_design_hull) flags += " less certain than at any run;";
    if (a.optimum.flags.unvisited_corner) flags += " at a corner the design never ran;";
    if (!flags.empty()) out << "  (" << flags.substr(1, flags.size() - 2) << ")\n";
  }

  if (!a.warnings.empty()) {
    out << "\nWarnings\n";
    for (const std::string& w : a.warnings) out << "  - " << w << "\n";
  }
  out << "\n" << BinomialReadMe(a) << "\n";
  return out.str();
}

}  // namespace fieldtune
