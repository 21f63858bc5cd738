// Design-Expert's fit summary: for mean, linear, 2FI, quadratic and cubic, the sequential (Type I) SS the order adds
// after blocks and lower orders, its lack of fit, R²/adjusted/predicted R², PRESS, aliasing, and a suggested order.
// Pure functions; thread-safe for concurrent reads of the state.
#pragma once

#include <vector>

#include "core/analysis.h"
#include "core/anova.h"
#include "core/diagnostics.h"
#include "core/fit_state.h"
#include "core/least_squares.h"

namespace fieldtune {

// The cubic row is left out when the full cubic would have more terms than this (k >= 7), to keep the analysis cheap.
inline constexpr int kMaxCubicSummaryTerms = 84;

// Every term the fit summary needs for k factors, intercept first, in Design-Expert order (StandardTerms of the
// largest order it compares: built once per k). Thread-safe.
const std::vector<Term>& FitSummaryTerms(int k);

// One row per order whose terms are all in state.terms() (use a state built with FitSummaryTerms).
// suggested: the highest order that is not aliased and whose sequential p-value is below 0.05 (mean when none is).
// When `model` (an evaluation on the same state) is given, its base and mean fits are reused, and when its fit is a
// leading (nested) fit of the largest order, its fitted values and leverages at the settings come out of the same
// pass into *model_values (left empty otherwise).
// Without `run_pass` the pass over the settings (O(d p^2)) is skipped: press and pred_r2 are NaN, the rest is the same
// and costs O(p^3) per order whatever the number of runs.
std::vector<FitSummaryRow> FitSummary(const FitState& state, const ModelEvaluation* model = nullptr,
                                      SettingValues* model_values = nullptr, bool run_pass = true);

}  // namespace fieldtune
