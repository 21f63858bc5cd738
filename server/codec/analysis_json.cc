// AnalysisToJson: field-by-field mapping of core/analysis.h onto snake_case JSON.
#include "server/codec/analysis_json.h"

#include <cmath>

namespace fieldtune {
namespace {

using nlohmann::json;

json Numbers(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(JsonNumber(v));
  return out;
}

json FactorsJson(const std::vector<Factor>& factors) {
  json out = json::array();
  for (size_t i = 0; i < factors.size(); ++i) {
    const Factor& f = factors[i];
    out.push_back({{"letter", FactorLetter(static_cast<int>(i))}, {"key", f.key}, {"label", f.label},
                   {"unit", f.unit}, {"low", JsonNumber(f.low)}, {"high", JsonNumber(f.high)}});
  }
  return out;
}

json CoefficientsJson(const std::vector<CoefficientRow>& rows) {
  json out = json::array();
  for (const CoefficientRow& c : rows) {
    out.push_back({{"term", c.term}, {"estimate", JsonNumber(c.estimate)}, {"std_error", JsonNumber(c.std_error)},
                   {"t", JsonNumber(c.t)}, {"p", JsonNumber(c.p)}, {"ci_low", JsonNumber(c.ci_low)},
                   {"ci_high", JsonNumber(c.ci_high)}, {"vif", JsonNumber(c.vif)}});
  }
  return out;
}

json AnovaJson(const std::vector<AnovaRow>& rows) {
  json out = json::array();
  for (const AnovaRow& r : rows) {
    out.push_back({{"source", r.source}, {"ss", JsonNumber(r.ss)}, {"df", r.df}, {"ms", JsonNumber(r.ms)},
                   {"f", JsonNumber(r.f)}, {"p", JsonNumber(r.p)}});
  }
  return out;
}

json FitJson(const FitStatistics& s) {
  return {{"std_dev", JsonNumber(s.std_dev)}, {"mean", JsonNumber(s.mean)},     {"cv_pct", JsonNumber(s.cv_pct)},
          {"r2", JsonNumber(s.r2)},           {"adj_r2", JsonNumber(s.adj_r2)}, {"pred_r2", JsonNumber(s.pred_r2)},
          {"press", JsonNumber(s.press)},     {"adeq_precision", JsonNumber(s.adeq_precision)}};
}

json ContributionJson(const std::vector<Contribution>& rows) {
  json out = json::array();
  for (const Contribution& c : rows) out.push_back({{"factor", c.factor}, {"k", JsonNumber(c.k)}, {"rank", c.rank}});
  return out;
}

json CanonicalJson(const CanonicalAnalysis& c) {
  if (!c.available) return nullptr;
  json vectors = json::array();
  for (const std::vector<double>& v : c.eigenvectors) vectors.push_back(Numbers(v));
  return {{"stationary_point", {{"coded", Numbers(c.stationary_coded)}, {"actual", Numbers(c.stationary_actual)}}},
          {"predicted", JsonNumber(c.predicted)},
          {"eigenvalues", Numbers(c.eigenvalues)},
          {"eigenvectors", vectors},
          {"nature", c.nature},
          {"inside_region", c.inside_region}};
}

json DiagnosticsJson(const std::vector<RunDiagnostic>& rows) {
  json out = json::array();
  for (const RunDiagnostic& d : rows) {
    out.push_back({{"run", d.run},
                   {"actual", JsonNumber(d.actual)},
                   {"predicted", JsonNumber(d.predicted)},
                   {"residual", JsonNumber(d.residual)},
                   {"leverage", JsonNumber(d.leverage)},
                   {"student_internal", JsonNumber(d.student_internal)},
                   {"student_external", JsonNumber(d.student_external)},
                   {"cooks_distance", JsonNumber(d.cooks_distance)},
                   {"dffits", JsonNumber(d.dffits)}});
  }
  return out;
}

json FitSummaryJson(const std::vector<FitSummaryRow>& rows) {
  json out = json::array();
  for (const FitSummaryRow& r : rows) {
    out.push_back({{"model", r.model},
                   {"seq_ss", JsonNumber(r.seq_ss)},
                   {"seq_df", r.seq_df},
                   {"seq_f", JsonNumber(r.seq_f)},
                   {"seq_p", JsonNumber(r.seq_p)},
                   {"lof_ss", JsonNumber(r.lof_ss)},
                   {"lof_df", r.lof_df},
                   {"lof_f", JsonNumber(r.lof_f)},
                   {"lof_p", JsonNumber(r.lof_p)},
                   {"r2", JsonNumber(r.r2)},
                   {"adj_r2", JsonNumber(r.adj_r2)},
                   {"pred_r2", JsonNumber(r.pred_r2)},
                   {"press", JsonNumber(r.press)},
                   {"aliased", r.aliased},
                   {"suggested", r.suggested}});
  }
  return out;
}

}  // namespace

json JsonNumber(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

json AnalysisToJson(const Analysis& a) {
  return {{"response", a.response},
          {"model", a.model},
          {"n", a.n},
          {"factors", FactorsJson(a.fitted.factors)},
          {"terms", a.terms},
          {"coefficients", CoefficientsJson(a.coefficients)},
          {"anova", AnovaJson(a.anova)},
          {"fit", FitJson(a.fit)},
          {"equation", {{"coded", a.equation.coded}, {"actual", a.equation.actual}}},
          {"contribution", ContributionJson(a.contribution)},
          {"canonical", CanonicalJson(a.canonical)},
          {"diagnostics", DiagnosticsJson(a.diagnostics)},
          {"fit_summary", FitSummaryJson(a.fit_summary)},
          {"aliased", a.aliased},
          {"removed", a.removed},
          {"warnings", a.warnings}};
}

}  // namespace fieldtune
