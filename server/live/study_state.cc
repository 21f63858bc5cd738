// Study snapshot -> ResponseGoal / StudyState.
#include "server/live/study_state.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "server/codec/study_limits_json.h"
#include "server/codec/trial_desirability.h"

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
    r.model = m.analysis->fitted;
    r.desirability = *spec;
    for (const RunDiagnostic& d : m.analysis->diagnostics) {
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

const ResponseDef* SuggestResponse(const Study& study) {
  for (const ResponseDef& r : study.responses) {
    if (r.goal == "maximize" || r.goal == "minimize") return &r;
  }
  return study.responses.empty() ? nullptr : &study.responses.front();
}

namespace {

// The parts of Suggest's state every response shares: factors, region, engineering limits, the design's runs and the
// pending added runs.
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

// The trials the snapshot was built from (ids up to its version), by id.
std::map<std::int64_t, Trial> ActiveTrials(const ModelSnapshot& snapshot, const std::vector<Trial>& trials) {
  std::map<std::int64_t, Trial> active;
  for (const Trial& t : trials) {
    if (t.id <= snapshot.version) active.emplace(t.id, t);
  }
  return active;
}

}  // namespace

StudyState SuggestState(const ModelSnapshot& snapshot, const ResponseDef& response,
                        const std::vector<PlannedRun>& runs, const std::vector<Trial>& trials) {
  const Study& study = *snapshot.study;
  StudyState state = CommonState(study, runs);
  state.response = response.key;
  state.goal = response.goal == "minimize" ? Goal::kMinimize : Goal::kMaximize;
  const Dataset data = BuildDataset(study, ActiveTrials(snapshot, trials), response.key);
  for (const Observation& o : data.runs) state.trials.push_back({o.coded, o.y, false});
  const ResponseModel* m = snapshot.Find(response.key);
  if (m && m->estimable && m->n == static_cast<int>(state.trials.size())) state.analysis = *m->analysis;
  return state;
}

std::vector<const ResponseDef*> GoalResponses(const Study& study) {
  std::vector<const ResponseDef*> out;
  for (const ResponseDef& r : study.responses) {
    if (r.goal != "none") out.push_back(&r);
  }
  return out;
}

StatusOr<StudyState> DesirabilitySuggestState(const ModelSnapshot& snapshot, const std::vector<const ResponseDef*>& goals,
                                              const std::vector<PlannedRun>& runs, const std::vector<Trial>& trials) {
  const Study& study = *snapshot.study;
  StudyState state = CommonState(study, runs);
  state.response = "desirability";
  state.goal = Goal::kMaximize;
  std::vector<DesirabilitySpec> specs;
  for (const ResponseDef* def : goals) {
    StatusOr<DesirabilitySpec> spec = DesirabilityOf(*def);
    if (!spec.ok()) return spec.status();
    specs.push_back(*spec);
  }
  // The active trials that have every response with a goal, and their values.
  std::vector<std::vector<double>> coded;
  std::vector<std::vector<double>> values(goals.size());
  for (const auto& [id, t] : ActiveTrials(snapshot, trials)) {
    if (t.excluded || t.data.settings.size() != study.factors.size()) continue;
    const bool complete = std::all_of(goals.begin(), goals.end(),
                                      [&](const ResponseDef* def) { return t.data.responses.count(def->key) > 0; });
    if (!complete) continue;
    coded.push_back(ToCoded(study.factors, t.data.settings));
    for (size_t r = 0; r < goals.size(); ++r) values[r].push_back(t.data.responses.at(goals[r]->key).value);
  }
  StatusOr<std::optional<std::vector<double>>> d = TrialDesirability(specs, values);
  if (!d.ok()) return d.status();
  if (!d->has_value()) return state;  // a default limit needs a spread of values: planned runs and augmentation only
  for (size_t i = 0; i < coded.size(); ++i) state.trials.push_back({coded[i], (**d)[i], false});
  return state;
}

}  // namespace fieldtune
