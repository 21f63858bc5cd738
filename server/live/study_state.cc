// Study snapshot -> ResponseGoal / StudyState.
#include "server/live/study_state.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "server/codec/study_limits_json.h"
#include "server/live/binomial_surface.h"
#include "core/suggestion_target.h"
#include "core/trial_desirability.h"

namespace fieldtune {

StatusOr<DesirabilitySpec> DesirabilityOf(const ResponseDef& def) {
  StatusOr<Goal> goal = ParseGoal(def.goal);
  if (!goal.ok()) return InvalidArgumentError("response '" + def.key + "': " + goal.status().message());
  DesirabilitySpec spec;
  spec.goal = *goal;
  spec.lower = def.lower;
  spec.upper = def.upper;
  spec.target = def.target;
  spec.weight = def.weight;
  spec.weight_upper = def.weight;
  spec.importance = def.importance;
  return spec;
}

StatusOr<std::vector<ResponseGoal>> OptimumResponses(const ModelSnapshot& snapshot,
                                                        std::vector<std::string>* not_estimable) {
  std::vector<ResponseGoal> out;
  for (const ResponseModel& m : snapshot.responses) {
    if (!m.estimable) {
      not_estimable->push_back(m.key);
      continue;
    }
    auto def = std::find_if(snapshot.study->responses.begin(), snapshot.study->responses.end(),
                            [&](const ResponseDef& r) { return r.key == m.key; });
    if (def == snapshot.study->responses.end()) continue;
    StatusOr<DesirabilitySpec> spec = DesirabilityOf(*def);
    if (!spec.ok()) return spec.status();
    ResponseGoal r;
    r.name = m.key;
    const Analysis& full = *m.Full();
    r.model = full.fitted;
    r.desirability = *spec;
    for (const RunDiagnostic& d : full.diagnostics) {
      r.observed_min = std::isnan(r.observed_min) ? d.actual : std::min(r.observed_min, d.actual);
      r.observed_max = std::isnan(r.observed_max) ? d.actual : std::max(r.observed_max, d.actual);
    }
    out.push_back(std::move(r));
  }
  return out;
}

Region StudyRegion(const Study& study, RegionShape shape) {
  Region region;
  if (shape == RegionShape::kSphere) {
    std::vector<std::vector<double>> coded;
    for (const PlannedRun& r : study.runs) {
      if (r.settings.size() == study.factors.size()) coded.push_back(ToCoded(study.factors, r.settings));
    }
    region = SphereThrough(coded);
  }
  region.constraints = CoreConstraints(study.factors, study.limits.constraints);
  return region;
}

Region StudyRegion(const Study& study) {
  return StudyRegion(study, study.limits.region == "sphere" ? RegionShape::kSphere : RegionShape::kCube);
}

StatusOr<StudySuggestionTarget> SuggestionTargetOf(const Study& study) {
  std::vector<Goal> goals;
  for (const ResponseDef& r : study.responses) {
    StatusOr<Goal> goal = ParseGoal(r.goal);
    if (!goal.ok()) return InvalidArgumentError("response '" + r.key + "': " + goal.status().message());
    goals.push_back(*goal);
  }
  const SuggestionTarget target = ChooseSuggestionTarget(goals);
  StudySuggestionTarget out;
  out.desirability = target.desirability;
  for (int i : target.responses) out.responses.push_back(&study.responses[i]);
  return out;
}

namespace {

// The parts of Suggest's state every response shares: factors, region, engineering limits, steps, the design's runs
// and the pending added runs.
StudyState CommonState(const Study& study, const std::vector<PlannedRun>& runs) {
  StudyState state;
  state.factors = study.factors;
  state.region = StudyRegion(study);
  const StudyLimits& limits = study.limits;
  const std::size_t k = study.factors.size();
  bool any_limit = false;
  for (std::size_t j = 0; j < k; ++j) {
    any_limit = any_limit || (j < limits.engineering_low.size() && limits.engineering_low[j]) ||
                (j < limits.engineering_high.size() && limits.engineering_high[j]);
  }
  if (any_limit) {
    const double half = state.region.shape == RegionShape::kSphere ? state.region.radius : 1.0;
    for (std::size_t j = 0; j < k; ++j) {
      const Factor& f = study.factors[j];
      const bool has_low = j < limits.engineering_low.size() && limits.engineering_low[j];
      const bool has_high = j < limits.engineering_high.size() && limits.engineering_high[j];
      state.engineering_low.push_back(has_low ? f.ToCoded(*limits.engineering_low[j]) : -half);
      state.engineering_high.push_back(has_high ? f.ToCoded(*limits.engineering_high[j]) : half);
    }
  }
  // The factors' resolutions: Suggest rounds its suggestions to them.
  bool any_step = false;
  for (const std::optional<double>& step : limits.step) any_step = any_step || step.has_value();
  if (any_step) {
    for (std::size_t j = 0; j < k; ++j) {
      state.step.push_back(j < limits.step.size() && limits.step[j] ? *limits.step[j] : 0.0);
    }
  }
  // Design runs are the plan (planned suggestions come from its pending ones). Added runs are not: a pending one only
  // keeps suggestions away from it; a done one is just its trials.
  for (const PlannedRun& r : runs) {
    if (r.settings.size() != study.factors.size()) continue;
    if (r.source == "added") {
      if (r.status == "pending") state.pending.push_back(ToCoded(study.factors, r.settings));
      continue;
    }
    state.design.push_back({r.run_order, ToCoded(study.factors, r.settings), r.status != "pending"});
  }
  return state;
}

// The ids of the snapshot's trials for runs added as adopted "confirm" suggestions: confirmation trials (Suggest
// counts the replicates done and reports whether their mean agrees with the model).
std::set<std::int64_t> ConfirmationTrials(const ModelSnapshot& snapshot) {
  std::set<std::int64_t> confirm_runs, out;
  for (const PlannedRun& r : snapshot.study->runs) {
    if (r.source == "added" && r.reason == "confirm") confirm_runs.insert(r.id);
  }
  if (confirm_runs.empty()) return out;
  snapshot.trials.ForEach([&](const Trial& t) {
    if (t.data.run_id && confirm_runs.count(*t.data.run_id)) out.insert(t.id);
  });
  return out;
}

// Suggest's trials for one response from `data` (Observation::run is the trial's id), and the snapshot's complete
// analysis when it was fitted on them.
void FillResponseState(const ModelSnapshot& snapshot, const ResponseDef& response, const Dataset& data,
                       StudyState* state) {
  state->response = response.key;
  state->goal = response.goal == "minimize" ? Goal::kMinimize : Goal::kMaximize;
  state->min_value = response.min_value;
  state->max_value = response.max_value;
  const std::set<std::int64_t> confirmations = ConfirmationTrials(snapshot);
  for (const Observation& o : data.runs) {
    state->trials.push_back({o.coded, o.y, confirmations.count(o.run) > 0, static_cast<int>(o.attempts)});
  }
  const ResponseModel* m = snapshot.Find(response.key);
  if (m && m->estimable && m->n == static_cast<int>(state->trials.size())) state->analysis = *m->Full();
}

// The overall desirability of the trials that have every response of `goals` (the desirability state's trials).
Status FillDesirabilityTrials(const Study& study, const std::vector<const ResponseDef*>& goals,
                              const TrialLog::View& trials, StudyState* state) {
  std::vector<DesirabilitySpec> specs;
  for (const ResponseDef* def : goals) {
    StatusOr<DesirabilitySpec> spec = DesirabilityOf(*def);
    if (!spec.ok()) return spec.status();
    specs.push_back(*spec);
  }
  // The active trials that have every response with a goal, and their values.
  std::vector<std::vector<double>> coded;
  std::vector<std::vector<double>> values(goals.size());
  trials.ForEach([&](const Trial& t) {
    if (t.excluded || t.data.settings.size() != study.factors.size()) return;
    const bool complete = std::all_of(goals.begin(), goals.end(),
                                      [&](const ResponseDef* def) { return t.data.responses.count(def->key) > 0; });
    if (!complete) return;
    coded.push_back(ToCoded(study.factors, t.data.settings));
    for (size_t r = 0; r < goals.size(); ++r) values[r].push_back(t.data.responses.at(goals[r]->key).value);
  });
  StatusOr<std::optional<std::vector<double>>> d = TrialDesirability(specs, values);
  if (!d.ok()) return d.status();
  if (!d->has_value()) return Status::Ok();  // a default limit needs a spread of values: planned runs and augmentation only
  for (size_t i = 0; i < coded.size(); ++i) state->trials.push_back({coded[i], (**d)[i], false});
  return Status::Ok();
}

}  // namespace

std::vector<PlannedRun> RunsWithStatus(const ModelSnapshot& snapshot) {
  std::vector<PlannedRun> runs = snapshot.study->runs;
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < runs.size(); ++i) index[runs[i].id] = i;
  std::vector<std::pair<int, int>> counts(runs.size());  // (active, excluded)
  snapshot.trials.ForEach([&](const Trial& t) {
    if (!t.data.run_id) return;
    auto it = index.find(*t.data.run_id);
    if (it == index.end()) return;
    (t.excluded ? counts[it->second].second : counts[it->second].first) += 1;
    runs[it->second].trial_ids.push_back(t.id);
  });
  for (std::size_t i = 0; i < runs.size(); ++i) {
    runs[i].status = counts[i].first > 0 ? "done" : counts[i].second > 0 ? "excluded" : "pending";
  }
  return runs;
}

StudyState SuggestState(const ModelSnapshot& snapshot, const ResponseDef& response) {
  const Study& study = *snapshot.study;
  StudyState state = CommonState(study, RunsWithStatus(snapshot));
  FillResponseState(snapshot, response, BuildDataset(study, snapshot.trials, response.key), &state);
  return state;
}

StatusOr<StudyState> DesirabilitySuggestState(const ModelSnapshot& snapshot,
                                              const std::vector<const ResponseDef*>& goals) {
  StudyState state = CommonState(*snapshot.study, RunsWithStatus(snapshot));
  state.response = "desirability";
  state.goal = Goal::kMaximize;
  state.min_value = 0.0;  // an overall desirability lies in [0, 1]
  state.max_value = 1.0;
  FIELDTUNE_RETURN_IF_ERROR(FillDesirabilityTrials(*snapshot.study, goals, snapshot.trials, &state));
  return state;
}

StatusOr<StudyState> TargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target) {
  if (target.responses.empty()) return InvalidArgumentError("this study has no response");
  if (target.desirability) return DesirabilitySuggestState(snapshot, target.responses);
  return SuggestState(snapshot, *target.responses.front());
}

StatusOr<StudyState> TargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target,
                                 BinomialFamily family) {
  if (target.responses.empty()) return InvalidArgumentError("this study has no response");
  if (target.desirability) {
    return InvalidArgumentError("the suggestions work on the overall desirability of several responses, which has no " +
                                std::string(BinomialFamilyName(family)) + " surface: use family=gaussian");
  }
  const ResponseDef& def = *target.responses.front();
  const ResponseModel* m = snapshot.Find(def.key);
  std::string why = "no model of '" + def.key + "'";
  const BinomialAnalysis* fit = m ? m->Binomial(family, &why) : nullptr;
  if (!fit) {
    // why: "the binomial surface cannot be fitted: <reason>" (ResponseModel::Binomial), or what is missing.
    const std::string prefix = "the binomial surface cannot be fitted: ";
    if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
    return FailedPreconditionError("the " + std::string(BinomialFamilyName(family)) + " surface of '" + def.key +
                                   "' cannot be fitted: " + why);
  }
  if (!std::isfinite(fit->model.dispersion)) {
    return FailedPreconditionError("the " + std::string(BinomialFamilyName(family)) + " surface of '" + def.key +
                                   "' has no residual degrees of freedom for its dispersion yet");
  }
  StudyState state = SuggestState(snapshot, def);
  if (static_cast<int>(state.trials.size()) != fit->n) {
    return InternalError("the binomial surface of '" + def.key + "' was fitted on other trials than the suggestions'");
  }
  state.binomial = fit->model;
  return state;
}

std::optional<BinomialFamily> DefaultResponseFamily(const ModelSnapshot& snapshot, const std::string& key) {
  const ResponseModel* m = snapshot.Find(key);
  return m ? m->default_family : std::nullopt;
}

std::optional<BinomialFamily> DefaultTargetFamily(const ModelSnapshot& snapshot, const StudySuggestionTarget& target) {
  if (target.desirability || target.responses.empty()) return std::nullopt;
  return DefaultResponseFamily(snapshot, target.responses.front()->key);
}

StatusOr<StudyState> DefaultTargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target,
                                        std::optional<BinomialFamily>* family, std::string* fallback_detail) {
  *family = DefaultTargetFamily(snapshot, target);
  if (fallback_detail != nullptr) fallback_detail->clear();
  if (!*family) return TargetState(snapshot, target);
  StatusOr<StudyState> state = TargetState(snapshot, target, **family);
  if (state.ok() || state.status().code() != StatusCode::kFailedPrecondition) return state;
  if (fallback_detail != nullptr) *fallback_detail = state.status().message();
  family->reset();
  return TargetState(snapshot, target);
}

}  // namespace fieldtune
