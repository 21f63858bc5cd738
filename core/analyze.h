// The full analysis built from an existing FitState (the live, incrementally updated state), so a service can
// refit cheaply after every trial (RefitModel in core/anova.h) and build diagnostics, fit summary, equation,
// contribution and canonical analysis on demand. Pure functions; thread-safe for concurrent reads of the state.
#pragma once

#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/fit_state.h"

namespace fieldtune {

// The factors and the options' confidence and alpha_out, as Analyze checks them (InvalidArgument naming the field).
Status ValidateAnalysisSetup(const std::vector<Factor>& factors, const AnalysisOptions& options);

// InvalidArgument "there are n runs but the model has p parameters ..." when n < num_parameters (terms plus
// num_blocks - 1 block effects), as Analyze reports it.
Status CheckEnoughRuns(int n, int num_parameters, int num_blocks);

// The model's terms (intercept first) for `spec` over k factors: the standard list for spec.order, or spec.terms
// with the intercept put first. InvalidArgument on a term of the wrong size or listed twice.
StatusOr<std::vector<Term>> ResolveModelTerms(const ModelSpec& spec, int k);

// The terms a FitState needs to serve `model_terms` and, when `fit_summary`, every order of the fit summary:
// model_terms first, in their order, then the others.
std::vector<Term> StateTermsFor(const std::vector<Term>& model_terms, int k, bool fit_summary);

// OK exactly when AnalyzeFitState(state, factors, response, options) succeeds for the factors and options the state
// was built for (ResolveModelTerms/StateTermsFor of options.model), with the error it would return otherwise:
// one model fit (O(p^3)), not the analysis.
Status CheckAnalyzable(const FitState& state, const AnalysisOptions& options);

// The full analysis of the model options.model on `state` (its terms must be among state.terms(); build the state
// with StateTermsFor). `factors` give the natural units. Errors as Analyze's after validation.
StatusOr<Analysis> AnalyzeFitState(const FitState& state, const std::vector<Factor>& factors,
                                   const std::string& response, const AnalysisOptions& options);

}  // namespace fieldtune
