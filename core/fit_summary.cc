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
  return order != ModelOrder::kCubic || static_cast<int>(StandardTerms(ModelOrder::kCubic, k).size()) <= kMaxCubicSummaryTerms;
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

const std::vector<Term>& FitSummaryTerms(int k) {
  // Each order's list leads the next one's, so the largest order's list holds them all.
  return StandardTerms(IncludeOrder(ModelOrder::kCubic, k) ? ModelOrder::kCubic : ModelOrder::kQuadratic, k);
}

std::vector<FitSummaryRow> FitSummary(const FitState& state, const ModelEvaluation* model,
                                      SettingValues* model_values, bool run_pass) {
  std::vector<FitSummaryRow> rows;
  if (state.n() == 0) return rows;
  const std::vector<Term>& terms = state.terms();
  const int nbc = state.num_block_columns();
  // Each order's terms are a leading part of the next order's (Design-Expert's order), so the columns of the largest
  // complete order, blocks first, hold every order as a leading part, and one pass of FitColumns over them gives each
  // order's rank and SSE exactly as its own fit would (and the mean and block-only fits: the first 1 and nbc + 1).
  std::vector<int> columns;
  for (int c = 0; c <= nbc; ++c) columns.push_back(c);
  std::vector<ModelOrder> orders;
  std::vector<int> sizes = {1, nbc + 1};
  size_t listed = 1;  // terms of the standard lists already in `columns` (the intercept is column 0)
  for (ModelOrder order : kOrders) {
    if (!IncludeOrder(order, state.k())) continue;
    const std::vector<Term>& order_terms = StandardTerms(order, state.k());
    std::vector<int> added;
    for (size_t i = listed; i < order_terms.size(); ++i) {
      // A state built with FitSummaryTerms keeps them in the same places: looked at there first.
      if (i < terms.size() && terms[i] == order_terms[i]) {
        added.push_back(state.TermColumn(static_cast<int>(i)));
        continue;
      }
      auto it = std::find(terms.begin(), terms.end(), order_terms[i]);
      if (it == terms.end()) break;
      added.push_back(state.TermColumn(static_cast<int>(it - terms.begin())));
    }
    if (listed + added.size() != order_terms.size()) break;  // an order the state does not keep, and every later one
    columns.insert(columns.end(), added.begin(), added.end());
    listed = order_terms.size();
    orders.push_back(order);
    sizes.push_back(static_cast<int>(columns.size()));
  }
  if (orders.empty()) return rows;
  std::vector<LeadingFit> leading;
  const LeastSquaresFit top = FitColumns(state, columns, sizes, &leading, FitOutputs::kFactorOnly);
  if (top.columns.empty() || top.columns[0] != 0) return rows;  // the intercept is not estimable
  const LeadingFit& mean = leading[0];
  const LeadingFit& base = leading[1];
  // An order is aliased when one of its terms (the intercept or a column after the blocks) is not estimable.
  std::vector<bool> aliased_term(state.num_columns(), false);
  for (int c : top.aliased_columns) aliased_term[c] = c == 0 || c > nbc;
  const int n = state.n();
  rows.reserve(orders.size());
  for (size_t i = 0; i < orders.size(); ++i) {
    const LeadingFit& fit = leading[i + 2];
    const int df_residual = n - fit.rank;
    const double mse = df_residual > 0 ? fit.sse / df_residual : kNaN;
    FitSummaryRow row;
    row.model = ModelOrderName(orders[i]);
    row.aliased = std::any_of(columns.begin(), columns.begin() + fit.size, [&](int c) { return aliased_term[c]; });
    if (i == 0) {
      // "Mean vs Total": the uncorrected SS of the mean.
      const int q = state.num_columns() + 1;
      double yy = 0;
      for (int r = 0; r < q; ++r) {
        const double zi = state.factor()[static_cast<size_t>(r) * q + q - 1];
        yy += zi * zi;
      }
      row.seq_ss = yy - mean.sse;
      row.seq_df = 1;
      row.seq_f = row.seq_p = kNaN;
    } else {
      const LeadingFit& prev = leading[i + 1];
      row.seq_ss = prev.sse - fit.sse;
      row.seq_df = fit.rank - prev.rank;
      row.seq_f = (row.seq_df > 0 && mse > 0) ? (row.seq_ss / row.seq_df) / mse : kNaN;
      row.seq_p = std::isfinite(row.seq_f) ? FUpperTail(row.seq_f, row.seq_df, df_residual) : kNaN;
    }
    const LackOfFit lof = ComputeLackOfFit(state, fit.sse, df_residual);
    row.lof_ss = lof.available ? lof.ss : kNaN;
    row.lof_df = lof.df;
    row.lof_f = lof.available ? lof.f : kNaN;
    row.lof_p = lof.available ? lof.p : kNaN;
    const int df_adjusted = n - base.rank;
    row.r2 = base.sse > 0 ? 1.0 - fit.sse / base.sse : kNaN;
    row.adj_r2 = (base.sse > 0 && df_adjusted > 0 && df_residual > 0) ? 1.0 - mse / (base.sse / df_adjusted) : kNaN;
    rows.push_back(row);
  }
  if (!run_pass) {
    for (FitSummaryRow& row : rows) row.press = row.pred_r2 = kNaN;
    MarkSuggested(&rows);
    return rows;
  }
  // The orders are nested fits of `top` (their estimable columns lead its own), so one product with its R^-1 gives
  // every order's leverages, and the model's too when it is a leading fit of `top`.
  std::vector<int> all_ranks;
  for (size_t i = 0; i < orders.size(); ++i) all_ranks.push_back(leading[i + 2].rank);
  const bool with_model = model != nullptr && model_values != nullptr && IsLeadingFit(model->full, top);
  if (with_model) all_ranks.push_back(model->full.rank());
  std::vector<int> order(all_ranks.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return all_ranks[a] < all_ranks[b]; });
  std::vector<int> sorted_ranks;
  for (int i : order) sorted_ranks.push_back(all_ranks[i]);
  std::vector<SettingValues> sorted = EvaluateLeadingFitsAtSettings(state, top, sorted_ranks);
  std::vector<SettingValues> values(all_ranks.size());
  for (size_t i = 0; i < order.size(); ++i) values[order[i]] = std::move(sorted[i]);
  if (with_model) {
    *model_values = std::move(values.back());
    values.pop_back();
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].press = Press(state, values[i]);
    rows[i].pred_r2 = std::isfinite(rows[i].press) && base.sse > 0 ? 1.0 - rows[i].press / base.sse : kNaN;
  }
  MarkSuggested(&rows);
  return rows;
}

}  // namespace fieldtune
