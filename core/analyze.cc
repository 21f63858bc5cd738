// Analyze(): validates the dataset, builds a FitState and derives the full analysis from it.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/analysis.h"
#include "core/anova.h"
#include "core/diagnostics.h"
#include "core/fit_state.h"

namespace fieldtune {
namespace {

StatusOr<std::vector<Term>> ModelTerms(const ModelSpec& spec, int k) {
  if (spec.terms.empty()) return BuildTerms(spec.order, k);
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

Status ValidateDataset(const Dataset& data, const AnalysisOptions& options, int num_parameters) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateFactors(data.factors));
  if (!(options.confidence > 0 && options.confidence < 1)) {
    return InvalidArgumentError("confidence must be between 0 and 1");
  }
  if (!(options.alpha_out > 0 && options.alpha_out < 1)) {
    return InvalidArgumentError("alpha_out must be between 0 and 1");
  }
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
  const int n = static_cast<int>(data.runs.size());
  if (n < num_parameters) {
    return InvalidArgumentError("there are " + std::to_string(n) + " runs but the model has " +
                                std::to_string(num_parameters) + " parameters (terms" +
                                (num_blocks > 1 ? std::string(" and blocks") : std::string()) + ")");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<Analysis> Analyze(const Dataset& data, const AnalysisOptions& options) {
  const int k = static_cast<int>(data.factors.size());
  if (k == 0) return InvalidArgumentError("the dataset has no factors");
  StatusOr<std::vector<Term>> model_terms = ModelTerms(options.model, k);
  if (!model_terms.ok()) return model_terms.status();
  const int num_blocks = data.block_names.size() > 1 ? static_cast<int>(data.block_names.size()) : 1;
  const int num_parameters = static_cast<int>(model_terms->size()) + num_blocks - 1;
  FIELDTUNE_RETURN_IF_ERROR(ValidateDataset(data, options, num_parameters));

  StatusOr<FitState> state = FitState::Create(k, *model_terms, num_blocks);
  if (!state.ok()) return state.status();
  FIELDTUNE_RETURN_IF_ERROR(state->AddTrials(data.runs));

  std::vector<int> term_indices(model_terms->size());
  for (size_t i = 0; i < term_indices.size(); ++i) term_indices[i] = static_cast<int>(i);
  StatusOr<ModelEvaluation> eval = EvaluateModel(*state, term_indices);
  if (!eval.ok()) return eval.status();
  if (eval->full.rank() <= eval->base.rank() && model_terms->size() > 1) {
    return FailedPreconditionError("no model term is estimable from these runs (singular design)");
  }

  Analysis out;
  out.response = data.response;
  out.model = options.model.terms.empty() ? ModelOrderName(options.model.order) : "custom";
  FillModelResults(*state, *eval, options.confidence, &out);
  FillRunStatistics(*state, *eval, options.diagnostics, &out);
  out.fitted.factors = data.factors;
  return out;
}

}  // namespace fieldtune
