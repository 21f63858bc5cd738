// Hierarchical backward elimination on a FitState.
#include "core/reduction.h"

#include <algorithm>
#include <cmath>

#include "core/anova.h"
#include "core/distributions.h"

namespace fieldtune {

StatusOr<Reduction> BackwardReduce(const FitState& state, const std::vector<int>& term_indices, double alpha_out) {
  Reduction out;
  out.kept = term_indices;
  const std::vector<Term>& terms = state.terms();
  while (true) {
    StatusOr<ModelEvaluation> eval = EvaluateModel(state, out.kept);
    if (!eval.ok()) return eval.status();
    if (!(eval->mse > 0)) break;
    int worst = -1;
    double worst_p = alpha_out;
    for (size_t i = 1; i < eval->estimable_terms.size(); ++i) {
      const int t = eval->estimable_terms[i];
      bool contained = false;
      for (int other : eval->estimable_terms) {
        if (other != t && terms[other].Contains(terms[t])) contained = true;
      }
      if (contained) continue;
      const int pos = eval->Position(state.TermColumn(t));
      const double b = eval->full.beta[pos];
      const double f = b * b / eval->full.Cov(pos, pos) / eval->mse;
      const double p = FUpperTail(f, 1, eval->df_residual);
      if (p > worst_p) {
        worst_p = p;
        worst = t;
      }
    }
    if (worst < 0) break;
    out.kept.erase(std::find(out.kept.begin(), out.kept.end(), worst));
    out.removed.push_back(worst);
  }
  return out;
}

}  // namespace fieldtune
