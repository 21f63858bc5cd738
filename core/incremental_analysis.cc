// IncrementalAnalysis: a FitState fed trial by trial and AnalyzeFitState without the pass over the runs.
#include "core/incremental_analysis.h"

#include <algorithm>
#include <string>

#include "core/analyze.h"
#include "core/fit_state.h"

namespace fieldtune {

StatusOr<IncrementalAnalysis> IncrementalAnalysis::Create(std::vector<Factor> factors, std::string response,
                                                          const AnalysisOptions& options, int num_blocks) {
  const int k = static_cast<int>(factors.size());
  if (k == 0) return InvalidArgumentError("the dataset has no factors");
  FIELDTUNE_RETURN_IF_ERROR(ValidateAnalysisSetup(factors, options));
  StatusOr<std::vector<Term>> model_terms = ResolveModelTerms(options.model, k);
  if (!model_terms.ok()) return model_terms.status();
  IncrementalAnalysis out;
  out.num_blocks_ = num_blocks > 1 ? num_blocks : 1;
  StatusOr<FitState> state = FitState::Create(k, StateTermsFor(*model_terms, k, options.fit_summary), out.num_blocks_);
  if (!state.ok()) return state.status();
  out.state_ = std::make_unique<FitState>(std::move(state).value());
  out.factors_ = std::move(factors);
  out.response_ = std::move(response);
  out.options_ = options;
  out.options_.run_statistics = false;
  out.num_parameters_ = static_cast<int>(model_terms->size()) + out.num_blocks_ - 1;
  return out;
}

IncrementalAnalysis::IncrementalAnalysis(IncrementalAnalysis&&) noexcept = default;
IncrementalAnalysis& IncrementalAnalysis::operator=(IncrementalAnalysis&&) noexcept = default;
IncrementalAnalysis::~IncrementalAnalysis() = default;

Status IncrementalAnalysis::Add(const Observation& obs) { return state_->AddTrial(obs.coded, obs.block, obs.y, obs.run); }

Status IncrementalAnalysis::Remove(int run) { return state_->RemoveTrial(run); }

Status IncrementalAnalysis::Replace(const Observation& obs) {
  // The new state first (a bad one changes nothing), then the old: RemoveTrial takes the earliest with that number.
  const bool present = std::any_of(state_->trials().begin(), state_->trials().end(),
                                   [&](const TrialRecord& t) { return t.run == obs.run; });
  if (!present) return NotFoundError("no trial with run number " + std::to_string(obs.run));
  FIELDTUNE_RETURN_IF_ERROR(state_->AddTrial(obs.coded, obs.block, obs.y, obs.run));
  return state_->RemoveTrial(obs.run);
}

int IncrementalAnalysis::n() const { return state_->n(); }

Status IncrementalAnalysis::Check() const {
  FIELDTUNE_RETURN_IF_ERROR(CheckEnoughRuns(state_->n(), num_parameters_, num_blocks_));
  return CheckAnalyzable(*state_, options_);
}

StatusOr<Analysis> IncrementalAnalysis::Current() const {
  FIELDTUNE_RETURN_IF_ERROR(CheckEnoughRuns(state_->n(), num_parameters_, num_blocks_));
  return AnalyzeFitState(*state_, factors_, response_, options_);
}

}  // namespace fieldtune
