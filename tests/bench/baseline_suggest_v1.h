// BASELINE ONLY (benchmarks): the Suggest of main fd50ed4 (before the surrogate of issue 10), frozen, so the
// suggestion benchmark reports a ratio to it in the same run. Same contract as that version; thread-safe.
#pragma once

#include "core/suggest.h"

namespace fieldtune::baseline_v1 {

// The options of that version (trust region and residual-evidence switch included).
struct BaselineOptions {
  int confirm_replicates = 3;
  double lof_alpha = 0.10;
  double min_distance = 0.15;
  double confirm_ei_fraction = 0.05;
  double trust_radius = 0.6;
  double residual_evidence = 1.0;
  int halton_candidates = 256;
  double confidence = 0.95;
};

StatusOr<SuggestResult> BaselineSuggest(const StudyState& state, int count, const BaselineOptions& options = {});

const char* BaselineSuggestionReasonName(SuggestionReason reason);
const char* BaselineSuggestModelName(SuggestModel model);
double BaselineExpectedImprovement(double mu, double sigma, double f_star);
std::vector<std::vector<double>> BaselineAugmentDOptimal(const std::vector<Term>& terms,
                                                         const std::vector<std::vector<double>>& existing,
                                                         const std::vector<std::vector<double>>& candidates,
                                                         int count);
std::vector<std::vector<double>> BaselineCandidateSet(const Region& region, const std::vector<Factor>& factors,
                                                      int halton);

}  // namespace fieldtune::baseline_v1
