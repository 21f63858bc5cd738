// Coefficients, Type III ANOVA and fit statistics of one model on a FitState.
#include "core/anova.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/distributions.h"

namespace fieldtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Lack of fit is flagged as significant below this p-value.
constexpr double kLackOfFitAlpha = 0.05;
// Fewer residual degrees of freedom than this make every test weak.
constexpr int kFewResidualDf = 3;

AnovaRow TestedRow(std::string source, double ss, int df, double mse, int df_residual) {
  AnovaRow row;
  row.source = std::move(source);
  row.ss = ss;
  row.df = df;
  row.ms = df > 0 ? ss / df : kNaN;
  row.f = (df > 0 && mse > 0 && std::isfinite(mse)) ? row.ms / mse : kNaN;
  row.p = std::isfinite(row.f) ? FUpperTail(row.f, df, df_residual) : kNaN;
  return row;
}

AnovaRow UntestedRow(std::string source, double ss, int df, bool with_ms) {
  AnovaRow row;
  row.source = std::move(source);
  row.ss = ss;
  row.df = df;
  row.ms = (with_ms && df > 0) ? ss / df : kNaN;
  row.f = kNaN;
  row.p = kNaN;
  return row;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

}  // namespace

int ModelEvaluation::Position(int column) const {
  auto it = std::find(full.columns.begin(), full.columns.end(), column);
  return it == full.columns.end() ? -1 : static_cast<int>(it - full.columns.begin());
}

LackOfFit ComputeLackOfFit(const FitState& state, double sse, int df_residual) {
  LackOfFit lof;
  lof.pe_ss = state.PureErrorSs();
  lof.pe_df = state.PureErrorDf();
  lof.df = df_residual - lof.pe_df;
  if (lof.pe_df <= 0 || lof.df <= 0) return lof;
  lof.available = true;
  lof.ss = std::max(0.0, sse - lof.pe_ss);
  const double pe_ms = lof.pe_ss / lof.pe_df;
  lof.f = pe_ms > 0 ? (lof.ss / lof.df) / pe_ms : kNaN;
  lof.p = std::isfinite(lof.f) ? FUpperTail(lof.f, lof.df, lof.pe_df) : kNaN;
  return lof;
}

StatusOr<ModelEvaluation> EvaluateModel(const FitState& state, const std::vector<int>& term_indices) {
  if (state.n() == 0) return FailedPreconditionError("there are no runs to fit");
  const int nbc = state.num_block_columns();
  std::vector<int> base_columns;
  for (int c = 0; c <= nbc; ++c) base_columns.push_back(c);
  std::vector<int> requested = {0};
  for (int t : term_indices) {
    if (t < 0 || t >= static_cast<int>(state.terms().size())) return InvalidArgumentError("term index out of range");
    if (t != 0 && std::find(requested.begin(), requested.end(), t) == requested.end()) requested.push_back(t);
  }
  std::vector<int> columns = base_columns;
  for (size_t i = 1; i < requested.size(); ++i) columns.push_back(state.TermColumn(requested[i]));

  ModelEvaluation eval;
  std::vector<LeadingFit> leading;
  eval.full = FitColumns(state, columns, {1, nbc + 1}, &leading);
  if (eval.Position(0) != 0) return FailedPreconditionError("the intercept is not estimable: no runs with a response");
  for (int t : requested) {
    (eval.Position(state.TermColumn(t)) >= 0 ? eval.estimable_terms : eval.aliased_terms).push_back(t);
  }
  eval.mean = leading[0];
  eval.base = leading[1];
  eval.df_residual = state.n() - eval.full.rank();
  eval.mse = eval.df_residual > 0 ? eval.full.sse / eval.df_residual : kNaN;
  return eval;
}

void FillModelResults(const FitState& state, const ModelEvaluation& eval, double confidence, Analysis* out) {
  const std::vector<Term>& all_terms = state.terms();
  const int n = state.n();
  const int nbc = state.num_block_columns();
  const double mse = eval.mse;
  const int df_res = eval.df_residual;

  out->n = n;
  out->terms.clear();
  out->term_list.clear();
  out->terms.reserve(eval.estimable_terms.size());
  out->term_list.reserve(eval.estimable_terms.size());
  for (int t : eval.estimable_terms) {
    out->terms.push_back(all_terms[t].Name());
    out->term_list.push_back(all_terms[t]);
  }
  out->aliased.clear();
  for (int t : eval.aliased_terms) out->aliased.push_back(all_terms[t].Name());
  if (!out->aliased.empty()) {
    out->warnings.push_back("Aliased terms left out of the model (not estimable from these runs): " +
                            JoinNames(out->aliased) + ".");
  }

  // ANOVA: blocks first, then the model after blocks, each term's partial (Type III) SS, residual, LOF, total.
  const double ss_total = eval.mean.sse;
  const double ss_block = eval.mean.sse - eval.base.sse;
  out->anova.clear();
  out->anova.reserve(eval.estimable_terms.size() + 6);  // block, model, the terms, residual, LOF, pure error, total
  if (nbc > 0) out->anova.push_back(UntestedRow("block", ss_block, eval.base.rank - 1, true));
  out->anova.push_back(
      TestedRow("model", eval.base.sse - eval.full.sse, eval.full.rank() - eval.base.rank, mse, df_res));
  for (size_t i = 1; i < eval.estimable_terms.size(); ++i) {
    const int pos = eval.Position(state.TermColumn(eval.estimable_terms[i]));
    const double b = eval.full.beta[pos];
    out->anova.push_back(TestedRow(out->terms[i], b * b / eval.full.Cov(pos, pos), 1, mse, df_res));
  }
  out->anova.push_back(UntestedRow("residual", eval.full.sse, df_res, true));
  const LackOfFit lof = ComputeLackOfFit(state, eval.full.sse, df_res);
  if (lof.available) {
    AnovaRow row = UntestedRow("lack_of_fit", lof.ss, lof.df, true);
    row.f = lof.f;
    row.p = lof.p;
    out->anova.push_back(row);
    out->anova.push_back(UntestedRow("pure_error", lof.pe_ss, lof.pe_df, true));
    if (lof.p < kLackOfFitAlpha) {
      out->warnings.push_back("Lack of fit is significant (p = " + std::to_string(lof.p) +
                              "): the model does not describe the response well between design points.");
    }
  }
  out->anova.push_back(UntestedRow("total", ss_total, n - 1, false));

  // Fit statistics; R² and adjusted R² exclude the block SS (Design-Expert).
  FitStatistics& fit = out->fit;
  fit.std_dev = std::sqrt(mse);
  fit.mean = state.sum_y() / n;
  fit.cv_pct = 100.0 * fit.std_dev / fit.mean;
  const double ss_adjusted = eval.base.sse;
  const int df_adjusted = n - eval.base.rank;
  fit.r2 = ss_adjusted > 0 ? 1.0 - eval.full.sse / ss_adjusted : kNaN;
  fit.adj_r2 = (ss_adjusted > 0 && df_adjusted > 0) ? 1.0 - mse / (ss_adjusted / df_adjusted) : kNaN;
  fit.pred_r2 = kNaN;
  fit.press = kNaN;
  fit.adeq_precision = kNaN;
  if (df_res < kFewResidualDf) {
    out->warnings.push_back("Only " + std::to_string(df_res) +
                            " residual degrees of freedom: the error estimate and every test are unreliable.");
  }

  // Coefficients in coded units. VIF_j = 1 / (1 - R_j^2) = [(X'X)^-1]_jj * (centred SS of column j).
  const int q = state.num_columns() + 1;
  const std::vector<double>& f = state.factor();
  auto gram = [&](int a, int b) {
    double s = 0;
    for (int i = 0; i <= std::min(a, b); ++i) s += f[static_cast<size_t>(i) * q + a] * f[static_cast<size_t>(i) * q + b];
    return s;
  };
  const double n_gram = gram(0, 0);
  const double t_crit = TQuantile(0.5 + 0.5 * confidence, df_res);
  out->coefficients.clear();
  out->coefficients.reserve(eval.estimable_terms.size());
  for (size_t i = 0; i < eval.estimable_terms.size(); ++i) {
    const int t = eval.estimable_terms[i];
    const int col = state.TermColumn(t);
    const int pos = eval.Position(col);
    CoefficientRow row;
    row.term = out->terms[i];
    row.estimate = eval.full.beta[pos];
    row.std_error = std::sqrt(mse * eval.full.Cov(pos, pos));
    row.t = row.estimate / row.std_error;
    row.p = TTwoSided(row.t, df_res);
    row.ci_low = row.estimate - t_crit * row.std_error;
    row.ci_high = row.estimate + t_crit * row.std_error;
    if (t == 0) {
      row.vif = kNaN;
    } else {
      const double sum = gram(0, col);
      row.vif = eval.full.Cov(pos, pos) * (gram(col, col) - sum * sum / n_gram);
    }
    out->coefficients.push_back(row);
  }

  // The fitted model for prediction: model terms only (blocks averaged out: their coded columns are 0 on average).
  FittedModel& fm = out->fitted;
  fm.terms = out->term_list;
  fm.beta.clear();
  std::vector<int> pos;
  for (int t : eval.estimable_terms) pos.push_back(eval.Position(state.TermColumn(t)));
  for (int p : pos) fm.beta.push_back(eval.full.beta[p]);
  fm.xtx_inv.assign(pos.size(), std::vector<double>(pos.size()));
  for (size_t i = 0; i < pos.size(); ++i)
    for (size_t j = 0; j < pos.size(); ++j) fm.xtx_inv[i][j] = eval.full.Cov(pos[i], pos[j]);
  fm.sigma2 = mse;
  fm.df_residual = df_res;
  fm.n = n;
}

StatusOr<Analysis> RefitModel(const FitState& state, const std::vector<int>& term_indices, double confidence) {
  StatusOr<ModelEvaluation> eval = EvaluateModel(state, term_indices);
  if (!eval.ok()) return eval.status();
  Analysis out;
  FillModelResults(state, *eval, confidence, &out);
  return out;
}

}  // namespace fieldtune
