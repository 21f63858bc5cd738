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
