// Study snapshot -> OptimumResponse / StudyState.
#include "server/study_state.h"

#include <algorithm>
#include <cmath>
#include <map>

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

StatusOr<std::vector<OptimumResponse>> OptimumResponses(const ModelSnapshot& snapshot,
                                                        std::vector<std::string>* not_estimable) {
  std::vector<OptimumResponse> out;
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
    OptimumResponse r;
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

const ResponseDef* SuggestResponse(const Study& study) {
  for (const ResponseDef& r : study.responses) {
    if (r.goal == "maximize" || r.goal == "minimize") return &r;
  }
  return study.responses.empty() ? nullptr : &study.responses.front();
}

StudyState SuggestState(const ModelSnapshot& snapshot, const ResponseDef& response,
                        const std::vector<PlannedRun>& runs, const std::vector<Trial>& trials) {
  const Study& study = *snapshot.study;
  StudyState state;
  state.factors = study.factors;
  state.response = response.key;
  state.goal = response.goal == "minimize" ? Goal::kMinimize : Goal::kMaximize;
  for (const PlannedRun& r : runs) {
    if (r.settings.size() != study.factors.size()) continue;
    state.design.push_back({r.run_order, ToCoded(study.factors, r.settings), r.status != "pending"});
  }
  std::map<std::int64_t, Trial> active;
  for (const Trial& t : trials) {
    if (t.id <= snapshot.version) active.emplace(t.id, t);
  }
  const Dataset data = BuildDataset(study, active, response.key);
  for (const Observation& o : data.runs) state.trials.push_back({o.coded, o.y, false});
  const ResponseModel* m = snapshot.Find(response.key);
  if (m && m->estimable && m->n == static_cast<int>(state.trials.size())) state.analysis = *m->analysis;
  return state;
}

}  // namespace fieldtune
