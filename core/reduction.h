// Backward elimination of model terms by Type III p-value, keeping hierarchy. Pure; thread-safe for concurrent
// reads of the state.
#pragma once

#include <vector>

#include "core/fit_state.h"
#include "core/status.h"

namespace fieldtune {

struct Reduction {
  std::vector<int> kept;     // term indices (into state.terms()) still in the model, intercept first
  std::vector<int> removed;  // in removal order
};

// Repeatedly removes the term with the largest p-value above `alpha_out` among those no other remaining term
// contains (so the model stays hierarchical); the intercept is never removed. Stops when every removable term has
// p <= alpha_out or there is no residual df to test with.
StatusOr<Reduction> BackwardReduce(const FitState& state, const std::vector<int>& term_indices, double alpha_out);

}  // namespace fieldtune
