// Sequential model comparison per order, from nested fits of one FitState.
#include "core/fit_summary.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/anova.h"
#include "core/diagnostics.h"
#include "core/distributions.h"

namespace fieldtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Sequential p-value below which an order is significant for the suggestion.
constexpr double kSuggestAlpha = 0.05;

const ModelOrder kOrders[] = {ModelOrder::kMean, ModelOrder::kLinear, ModelOrder::kTwoFactorInteraction,
                              ModelOrder::kQuadratic, ModelOrder::kCubic};

bool IncludeOrder(ModelOrder order, int k) {
  return order != ModelOrder::kCubic || static_cast<int>(BuildTerms(ModelOrder::kCubic, k).size()) <= kMaxCubicSummaryTerms;
}

// Suggested order: the highest non-aliased order whose sequential p < 0.05 (Design-Expert also weighs lack of
// fit and predicted R²; those are shown beside it for the engineer to judge).
void MarkSuggested(std::vector<FitSummaryRow>* rows) {
  int suggested = rows->empty() ? -1 : 0;
  for (size_t i = 1; i < rows->size(); ++i) {
    if (!(*rows)[i].aliased && (*rows)[i].seq_p < kSuggestAlpha) suggested = static_cast<int>(i);
  }
  if (suggested >= 0) (*rows)[suggested].suggested = true;
}

}  // namespace

std::vector<Term> FitSummaryTerms(int k) {
  std::vector<Term> out;
  for (ModelOrder order : kOrders) {
    if (!IncludeOrder(order, k)) continue;
    for (const Term& t : BuildTerms(order, k)) {
      if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
    }
  }
  return out;
}

std::vector<FitSummaryRow> FitSummary(const FitState& state, const ModelEvaluation* model,
                                      SettingValues* model_values, bool run_pass) {
  std::vector<FitSummaryRow> rows;
  std::vector<ModelEvaluation> evals;
  const std::vector<Term>& terms = state.terms();
  for (ModelOrder order : kOrders) {
    if (!IncludeOrder(order, state.k())) continue;
    std::vector<int> indices;
    bool complete = true;
    for (const Term& t : BuildTerms(order, state.k())) {
      auto it = std::find(terms.begin(), terms.end(), t);
      if (it == terms.end()) {
        complete = false;
        break;
      }
      indices.push_back(static_cast<int>(it - terms.begin()));
    }
    if (!complete) break;
    StatusOr<ModelEvaluation> eval = EvaluateModel(state, indices, evals.empty() ? model : &evals.back());
    if (!eval.ok()) break;
    FitSummaryRow row;
    row.model = ModelOrderName(order);
    row.aliased = !eval->aliased_terms.empty();
    const double sse = eval->full.sse;
    if (evals.empty()) {
      // "Mean vs Total": the uncorrected SS of the mean.
      const int q = state.num_columns() + 1;
      double yy = 0;
      for (int i = 0; i < q; ++i) {
        const double zi = state.factor()[static_cast<size_t>(i) * q + q - 1];
        yy += zi * zi;
      }
      row.seq_ss = yy - eval->mean.sse;
      row.seq_df = 1;
      row.seq_f = row.seq_p = kNaN;
    } else {
      const ModelEvaluation& prev = evals.back();
      row.seq_ss = prev.full.sse - sse;
      row.seq_df = eval->full.rank() - prev.full.rank();
      const double mse = eval->mse;
      row.seq_f = (row.seq_df > 0 && mse > 0) ? (row.seq_ss / row.seq_df) / mse : kNaN;
      row.seq_p = std::isfinite(row.seq_f) ? FUpperTail(row.seq_f, row.seq_df, eval->df_residual) : kNaN;
    }
    const LackOfFit lof = ComputeLackOfFit(state, sse, eval->df_residual);
    row.lof_ss = lof.available ? lof.ss : kNaN;
    row.lof_df = lof.df;
    row.lof_f = lof.available ? lof.f : kNaN;
    row.lof_p = lof.available ? lof.p : kNaN;
    const double ss_adjusted = eval->base.sse;
    const int df_adjusted = state.n() - eval->base.rank();
    row.r2 = ss_adjusted > 0 ? 1.0 - sse / ss_adjusted : kNaN;
    row.adj_r2 = (ss_adjusted > 0 && df_adjusted > 0 && eval->df_residual > 0)
                     ? 1.0 - eval->mse / (ss_adjusted / df_adjusted)
                     : kNaN;
    rows.push_back(row);
    evals.push_back(std::move(*eval));
  }
  // The orders are nested, so one product with the largest fit's R^-1 gives every order's leverages (checked;
  // otherwise each order is evaluated on its own).
  std::vector<SettingValues> values;
  if (!run_pass) {
    for (FitSummaryRow& row : rows) row.press = row.pred_r2 = kNaN;
    MarkSuggested(&rows);
    return rows;
  }
  bool nested = !evals.empty();
  std::vector<int> ranks;
  for (const ModelEvaluation& e : evals) {
    nested = nested && IsLeadingFit(e.full, evals.back().full) && (ranks.empty() || e.full.rank() >= ranks.back());
    ranks.push_back(e.full.rank());
  }
  if (nested) {
    const bool with_model = model != nullptr && model_values != nullptr && IsLeadingFit(model->full, evals.back().full);
    std::vector<int> all_ranks = ranks;
    if (with_model) all_ranks.push_back(model->full.rank());
    std::vector<int> order(all_ranks.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return all_ranks[a] < all_ranks[b]; });
    std::vector<int> sorted_ranks;
    for (int i : order) sorted_ranks.push_back(all_ranks[i]);
    std::vector<SettingValues> sorted = EvaluateLeadingFitsAtSettings(state, evals.back().full, sorted_ranks);
    values.resize(all_ranks.size());
    for (size_t i = 0; i < order.size(); ++i) values[order[i]] = std::move(sorted[i]);
    if (with_model) {
      *model_values = std::move(values.back());
      values.pop_back();
    }
  } else {
    std::vector<const LeastSquaresFit*> fits;
    for (const ModelEvaluation& e : evals) fits.push_back(&e.full);
    values = EvaluateAtSettings(state, fits);
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].press = Press(state, values[i]);
    const double ss_adjusted = evals[i].base.sse;
    rows[i].pred_r2 = std::isfinite(rows[i].press) && ss_adjusted > 0 ? 1.0 - rows[i].press / ss_adjusted : kNaN;
  }
  MarkSuggested(&rows);
  return rows;
}

}  // namespace fieldtune
