// Analyze(): validates the dataset, builds a FitState and derives the full analysis from it (AnalyzeFitState).
#include "core/analyze.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/analysis.h"
#include "core/anova.h"
#include "core/contribution.h"
#include "core/diagnostics.h"
#include "core/equation.h"
#include "core/fit_state.h"
#include "core/fit_summary.h"
#include "core/quadratic_surface.h"
#include "core/reduction.h"

namespace fieldtune {

StatusOr<std::vector<Term>> ResolveModelTerms(const ModelSpec& spec, int k) {
  if (spec.terms.empty()) return StandardTerms(spec.order, k);
  std::vector<Term> terms;
  Term intercept;
  intercept.powers.assign(k, 0);
  terms.push_back(intercept);
  for (const Term& t : spec.terms) {
    if (static_cast<int>(t.powers.size()) != k) {
      return InvalidArgumentError("term '" + t.Name() + "' does not have one power per factor");
    }
    if (t.IsIntercept()) continue;
    if (std::find(terms.begin(), terms.end(), t) != terms.end()) {
      return InvalidArgumentError("term '" + t.Name() + "' is listed twice");
    }
    terms.push_back(t);
  }
  return terms;
}

std::vector<Term> StateTermsFor(const std::vector<Term>& model_terms, int k, bool fit_summary) {
  if (fit_summary) {
    // A standard model (every order up to the largest the summary compares) leads the summary's list, and the result
    // is that list: no search.
    const std::vector<Term>& summary = FitSummaryTerms(k);
    if (model_terms.size() <= summary.size() && std::equal(model_terms.begin(), model_terms.end(), summary.begin())) {
      return summary;
    }
  }
  std::vector<Term> out = model_terms;
  if (fit_summary) {
    for (const Term& t : FitSummaryTerms(k)) {
      if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
    }
  }
  return out;
}

Status ValidateAnalysisSetup(const std::vector<Factor>& factors, const AnalysisOptions& options) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateFactors(factors));
  if (!(options.confidence > 0 && options.confidence < 1)) {
    return InvalidArgumentError("confidence must be between 0 and 1");
  }
  if (!(options.alpha_out > 0 && options.alpha_out < 1)) {
    return InvalidArgumentError("alpha_out must be between 0 and 1");
  }
  return Status::Ok();
}

Status CheckEnoughRuns(int n, int num_parameters, int num_blocks) {
  if (n >= num_parameters) return Status::Ok();
  return InvalidArgumentError("there are " + std::to_string(n) + " runs but the model has " +
                              std::to_string(num_parameters) + " parameters (terms" +
                              (num_blocks > 1 ? std::string(" and blocks") : std::string()) + ")");
}

namespace {

Status ValidateDataset(const Dataset& data, const AnalysisOptions& options, int num_parameters) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateAnalysisSetup(data.factors, options));
  const size_t k = data.factors.size();
  const int num_blocks = std::max<int>(1, static_cast<int>(data.block_names.size()));
  for (const Observation& o : data.runs) {
    if (o.coded.size() != k) {
      return InvalidArgumentError("run " + std::to_string(o.run) + " has " + std::to_string(o.coded.size()) +
                                  " settings, expected " + std::to_string(k) + " (one per factor)");
    }
    for (size_t j = 0; j < k; ++j) {
      if (!std::isfinite(o.coded[j])) {
        return InvalidArgumentError("run " + std::to_string(o.run) + ": setting of " + data.factors[j].key +
                                    " is not a finite number");
      }
    }
    if (!std::isfinite(o.y)) {
      return InvalidArgumentError("run " + std::to_string(o.run) + ": response is not a finite number");
    }
    if (num_blocks > 1 && (o.block < 0 || o.block >= num_blocks)) {
      return InvalidArgumentError("run " + std::to_string(o.run) + ": block index " + std::to_string(o.block) +
                                  " is not one of the " + std::to_string(num_blocks) + " blocks");
    }
  }
  return CheckEnoughRuns(static_cast<int>(data.runs.size()), num_parameters, num_blocks);
}

// A full quadratic: every pure quadratic and every two-factor interaction present, nothing above degree 2.
bool IsFullQuadratic(const std::vector<Term>& terms, int k) {
  int second_order = 0;
  for (const Term& t : terms) {
    if (t.Degree() > 2) return false;
    if (t.Degree() == 2) ++second_order;
  }
  return second_order == k * (k + 1) / 2;
}

void FillCanonical(const std::vector<Factor>& factors, Analysis* out) {
  out->canonical = CanonicalAnalysis{};
  if (!IsFullQuadratic(out->term_list, static_cast<int>(factors.size()))) return;
  std::vector<double> estimates;
  for (const CoefficientRow& c : out->coefficients) estimates.push_back(c.estimate);
  StatusOr<QuadraticSurface> surface = SurfaceFromCoefficients(out->term_list, estimates);
  if (!surface.ok()) return;
  // Threshold 0: the true stationary point (rsm's default 0.1 would move it along a near-zero eigenvector).
  StatusOr<CanonicalAnalysis> canonical = Canonical(*surface, factors, 0.0);
  if (canonical.ok()) out->canonical = *canonical;
}

}  // namespace

namespace {

// The indices in state.terms() of the model's terms. InvalidArgument when one is not kept by the state.
StatusOr<std::vector<int>> ModelTermIndices(const FitState& state, const AnalysisOptions& options) {
  std::vector<int> term_indices;
  if (options.model.terms.empty()) {
    // A standard list (not copied): when it leads the state's terms, as StateTermsFor builds them, its indices are
    // 0, 1, ...
    const std::vector<Term>& standard = StandardTerms(options.model.order, state.k());
    if (standard.size() <= state.terms().size() &&
        std::equal(standard.begin(), standard.end(), state.terms().begin())) {
      term_indices.resize(standard.size());
      for (size_t i = 0; i < standard.size(); ++i) term_indices[i] = static_cast<int>(i);
      return term_indices;
    }
  }
  StatusOr<std::vector<Term>> model_terms = ResolveModelTerms(options.model, state.k());
  if (!model_terms.ok()) return model_terms.status();
  for (const Term& t : *model_terms) {
    auto it = std::find(state.terms().begin(), state.terms().end(), t);
    if (it == state.terms().end()) {
      return InvalidArgumentError("term " + t.Name() + " is not kept by this fit state");
    }
    term_indices.push_back(static_cast<int>(it - state.terms().begin()));
  }
  return term_indices;
}

Status CheckSomeTermEstimable(const ModelEvaluation& eval, const std::vector<int>& term_indices) {
  if (eval.estimable_terms.size() == 1 && term_indices.size() > 1) {
    return FailedPreconditionError("no model term is estimable from these runs (singular design)");
  }
  return Status::Ok();
}

}  // namespace

Status CheckAnalyzable(const FitState& state, const AnalysisOptions& options) {
  StatusOr<std::vector<int>> term_indices = ModelTermIndices(state, options);
  if (!term_indices.ok()) return term_indices.status();
  // The steps of AnalyzeFitState that can fail, in its order.
  if (options.reduce) {
    StatusOr<Reduction> reduction = BackwardReduce(state, *term_indices, options.alpha_out);
    if (!reduction.ok()) return reduction.status();
    *term_indices = reduction->kept;
  }
  StatusOr<ModelEvaluation> eval = EvaluateModel(state, *term_indices);
  if (!eval.ok()) return eval.status();
  return CheckSomeTermEstimable(*eval, *term_indices);
}

StatusOr<Analysis> AnalyzeFitState(const FitState& state, const std::vector<Factor>& factors,
                                   const std::string& response, const AnalysisOptions& options) {
  const int k = state.k();
  if (static_cast<int>(factors.size()) != k) return InvalidArgumentError("one factor per state dimension expected");
  StatusOr<std::vector<int>> model_term_indices = ModelTermIndices(state, options);
  if (!model_term_indices.ok()) return model_term_indices.status();
  std::vector<int> term_indices = std::move(model_term_indices).value();

  Analysis out;
  out.response = response;
  out.model = options.model.terms.empty() ? ModelOrderName(options.model.order) : "custom";
  if (options.reduce) {
    StatusOr<Reduction> reduction = BackwardReduce(state, term_indices, options.alpha_out);
    if (!reduction.ok()) return reduction.status();
    term_indices = reduction->kept;
    for (int t : reduction->removed) out.removed.push_back(state.terms()[t].Name());
    if (!out.removed.empty()) out.model = "reduced " + out.model;
  }
  StatusOr<ModelEvaluation> eval = EvaluateModel(state, term_indices);
  if (!eval.ok()) return eval.status();
  FIELDTUNE_RETURN_IF_ERROR(CheckSomeTermEstimable(*eval, term_indices));

  FillModelResults(state, *eval, options.confidence, &out);
  // The fit summary's pass over the settings also evaluates the model when it is one of the nested orders.
  SettingValues model_values;
  if (options.fit_summary) {
    out.fit_summary = FitSummary(state, &*eval, &model_values, options.run_statistics);
  }
  if (options.run_statistics) FillRunStatistics(state, *eval, options.diagnostics, &out, &model_values);
  out.fitted.factors = factors;
  std::vector<double> estimates;
  for (const CoefficientRow& c : out.coefficients) estimates.push_back(c.estimate);
  out.equation = BuildEquation(response, factors, out.term_list, estimates);
  out.contribution = ContributionRates(factors, out.term_list, out.anova);
  FillCanonical(factors, &out);
  return out;
}

StatusOr<Analysis> Analyze(const Dataset& data, const AnalysisOptions& options) {
  const int k = static_cast<int>(data.factors.size());
  if (k == 0) return InvalidArgumentError("the dataset has no factors");
  // A standard model's list is looked up, not copied.
  StatusOr<std::vector<Term>> custom_terms = std::vector<Term>{};
  if (!options.model.terms.empty()) custom_terms = ResolveModelTerms(options.model, k);
  if (!custom_terms.ok()) return custom_terms.status();
  const std::vector<Term>& model_terms =
      options.model.terms.empty() ? StandardTerms(options.model.order, k) : *custom_terms;
  const int num_blocks = data.block_names.size() > 1 ? static_cast<int>(data.block_names.size()) : 1;
  const int num_parameters = static_cast<int>(model_terms.size()) + num_blocks - 1;
  FIELDTUNE_RETURN_IF_ERROR(ValidateDataset(data, options, num_parameters));

  // One state holds the model's terms and those the fit summary compares; every fit is a column subset of it.
  StatusOr<FitState> state = FitState::Create(k, StateTermsFor(model_terms, k, options.fit_summary), num_blocks);
  if (!state.ok()) return state.status();
  FIELDTUNE_RETURN_IF_ERROR(state->AddTrials(data.runs));
  return AnalyzeFitState(*state, data.factors, data.response, options);
}

}  // namespace fieldtune
