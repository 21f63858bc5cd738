// The binomial (logit) surface of one response from a snapshot's trials (issue 15): the dataset of its successes out
// of attempts and the fit GET /model?family= and GET /optimum?family= serve. Pure functions; thread-safe.
#pragma once

#include <string>

#include "core/analysis.h"
#include "core/binomial_glm.h"
#include "core/status.h"
#include "server/live/trial_log.h"
#include "server/store/types.h"

namespace fieldtune {

// The active (not excluded) trials of `trials` that have `response`, as successes out of attempts (run = trial id).
// FailedPrecondition naming the first trial whose value is a number (the surface needs counts) or when there is no
// such trial yet.
StatusOr<BinomialDataset> BuildBinomialDataset(const Study& study, const TrialLog::View& trials,
                                               const std::string& response);

// FitBinomialGlm of that dataset with the study's model terms (`model`, as the least-squares analysis), `family`,
// LR tests, and the optimum of the rate over the study's region (the maximum unless the response's goal is
// minimize). The status of BuildBinomialDataset or of the fit on error.
StatusOr<BinomialAnalysis> FitStudyBinomial(const Study& study, const TrialLog::View& trials,
                                            const std::string& response, const ModelSpec& model,
                                            BinomialFamily family);

// Whether the rate's optimum of `def` is its maximum (every goal but minimize).
bool MaximizesRate(const ResponseDef& def);

}  // namespace fieldtune
