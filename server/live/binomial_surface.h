// The binomial (logit) surface of one response from a snapshot's trials (issue 15): the dataset of its successes out
// of attempts and the fit GET /model?family= and GET /optimum?family= serve. Pure functions; thread-safe.
#pragma once

#include <optional>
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

// How the active trials of one response give it in a published version: successes out of attempts, or a plain number
// (ResponseModel::kinds, kept by the model cache as trials arrive, are excluded or corrected).
struct ResponseValueKinds {
  int counts = 0;   // active trials with successes out of attempts (attempts > 0)
  int numbers = 0;  // active trials with a plain number
};

// The family GET /model, /optimum and /suggestions (and the claim queue's suggestions) use for a response without
// ?family=: the quasi-binomial logit surface when the response is a proportion, least squares (nullopt) otherwise.
// A response is a proportion when it is declared `kind: "proportion"`, or when it is a plain "value" whose trials say
// so: at least one active trial and every active trial of it successes out of attempts (`kinds`, of the version
// served). The data say what the response is: a study created without `kind` whose results are posted as
// {successes, attempts} (issue 10's new user, issue 15's "implied" clause) is a success rate and gets the model of
// one. The implied default changes only when a trial arrives as a plain number, which is exactly when the logit
// surface can no longer be fitted (BuildBinomialDataset needs counts for every trial), so it never promises a surface
// that the same version cannot serve; and it is decided from the version's trials, so every answer of one version
// agrees on it. ?family=gaussian keeps the least-squares (Design-Expert) analysis reachable in either case.
std::optional<BinomialFamily> DefaultFamily(const ResponseDef& def, const ResponseValueKinds& kinds);

}  // namespace fieldtune
