// BuildBinomialDataset and FitStudyBinomial: the snapshot's trials as counts, fitted with the study's terms.
#include "server/live/binomial_surface.h"

#include "server/live/study_state.h"

namespace fieldtune {

StatusOr<BinomialDataset> BuildBinomialDataset(const Study& study, const TrialLog::View& trials,
                                               const std::string& response) {
  BinomialDataset data;
  data.factors = study.factors;
  data.response = response;
  Status status;
  trials.ForEach([&](const Trial& t) {
    if (!status.ok()) return;
    std::optional<Observation> obs = TrialObservation(study, t, response);
    if (!obs) return;
    if (!(obs->attempts > 0)) {
      status = FailedPreconditionError("trial " + std::to_string(t.id) + " gives '" + response +
                                       "' as a number, not successes out of attempts: the binomial surface needs "
                                       "counts for every trial");
      return;
    }
    data.runs.push_back({std::move(obs->coded), obs->successes, obs->attempts, obs->run});
  });
  if (!status.ok()) return status;
  if (data.runs.empty()) return FailedPreconditionError("no trials of '" + response + "' yet");
  return data;
}

bool MaximizesRate(const ResponseDef& def) { return def.goal != "minimize"; }

std::optional<BinomialFamily> DefaultFamily(const ResponseDef& def, const ResponseValueKinds& kinds) {
  // Quasi-binomial rather than binomial: field trials vary from run to run more than binomial sampling alone (rows,
  // shoots, the operator; the seed's Pearson dispersion is about 3, tests/reference_r), and the quasi-binomial
  // dispersion widens the SEs, tests and intervals by exactly that, while its estimates are the binomial ones. Plain
  // binomial intervals would be too narrow by sqrt(dispersion) whenever that happens; family=binomial stays available.
  // The suggestions and the recommendation of a proportion default to this logit surface too (DefaultTargetState),
  // not to the Gaussian surrogate that is given the same trials' binomial variance: the logit surface models the
  // rate (variance from the rate itself, extra variation as the dispersion, trend and residual on the logit scale so
  // a saturating rate is a straight line there and every interval lies inside 0..100 %), while the Gaussian surrogate
  // fits percentages with a constant run-to-run noise and clips its intervals. Measured: field_sim --seeds 100 at 25
  // trials, median / p90 regret in points, this default (field_sim's fieldtune) vs the Gaussian surrogate
  // (fieldtune_gaussian): seed 0.00/0.00 vs 0.00/0.00, quadratic 0.59/3.21 vs 0.81/3.57, peaks 13.16/27.51 vs
  // 12.59/25.92, plateau 0.03/1.11 vs 0.32/2.44, ridge 1.24/4.79 vs 1.32/5.36, cliff 5.64/11.85 vs 4.76/12.89; against
  // issue 10's bars (paper@20, paper_random@25, TPE@25 off peaks) 3 failures (cliff) vs 7 (plateau, cliff). From the
  // 13-run adaptive start (fieldtune_adaptive) this default vs the Gaussian surrogate (at ac2b265, when it was
  // fieldtune_adaptive's): quadratic 0.55/2.23 vs 1.21/3.16,
  // plateau 0.08/1.08 vs 0.47/1.71, ridge 0.83/4.76 vs 0.74/4.99, peaks 12.12/24.59 vs 11.26/24.52, but cliff
  // 5.99/10.71 vs 3.51/7.78 (it then fails against TPE and random there). Worse on the cliff and by under a point of
  // median on peaks, clearly better on the plateau and the quadratic: the model of what the data are stays the default.
  if (def.kind == "proportion") return BinomialFamily::kQuasiBinomial;
  // An undeclared response whose every active trial is a count is a proportion by implication (the rule in the
  // header); one plain number, or no trial yet, leaves it a measured value.
  if (def.kind == "value" && kinds.counts > 0 && kinds.numbers == 0) return BinomialFamily::kQuasiBinomial;
  return std::nullopt;
}

StatusOr<BinomialAnalysis> FitStudyBinomial(const Study& study, const TrialLog::View& trials,
                                            const std::string& response, const ModelSpec& model,
                                            BinomialFamily family) {
  StatusOr<BinomialDataset> data = BuildBinomialDataset(study, trials, response);
  if (!data.ok()) return data.status();
  BinomialGlmOptions options;
  options.model = model;
  options.family = family;
  options.optimize.region = StudyRegion(study);
  for (const ResponseDef& r : study.responses) {
    if (r.key == response) options.maximize = MaximizesRate(r);
  }
  return FitBinomialGlm(*data, options);
}

}  // namespace fieldtune
