// Refit, render and publish per-study model snapshots.
#include "server/live/model_cache.h"

#include <nlohmann/json.hpp>

#include "core/analyze.h"
#include "core/terms.h"
#include "server/codec/analysis_json.h"

namespace fieldtune {

const ResponseModel* ModelSnapshot::Find(const std::string& key) const {
  for (const ResponseModel& r : responses) {
    if (r.key == key) return &r;
  }
  return nullptr;
}

const std::string& ResponseModel::Body() const {
  std::call_once(rendered_->once, [this] {
    nlohmann::json body;
    if (estimable) {
      body = AnalysisToJson(*analysis);
    } else {
      body = {{"response", key}, {"n", n}, {"detail", detail}};
    }
    body["estimable"] = estimable;
    body["study_id"] = study_id;
    body["version"] = version;
    rendered_->text = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  });
  return rendered_->text;
}

Dataset BuildDataset(const Study& study, const std::map<std::int64_t, Trial>& trials, const std::string& response) {
  Dataset data;
  data.factors = study.factors;
  data.response = response;
  for (const auto& [id, t] : trials) {
    if (t.excluded) continue;
    auto it = t.data.responses.find(response);
    if (it == t.data.responses.end() || t.data.settings.size() != study.factors.size()) continue;
    Observation obs;
    obs.coded = ToCoded(study.factors, t.data.settings);
    obs.y = it->second.value;
    obs.run = static_cast<int>(id);
    data.runs.push_back(std::move(obs));
  }
  return data;
}

void ModelCache::ApplyTrial(Live& live, const Trial& t) {
  auto old = live.trials.find(t.id);
  if (old != live.trials.end()) live.active_trials -= old->second.excluded ? 0 : 1;
  live.active_trials += t.excluded ? 0 : 1;
  auto [it, inserted] = live.trials.insert_or_assign(t.id, t);
  live.version = std::max(live.version, t.cursor);
  if (!inserted || t.version != 1 || live.datasets_stale) {
    live.datasets_stale = true;
    return;
  }
  if (t.excluded || t.data.settings.size() != live.study.factors.size()) return;
  for (const auto& [key, value] : t.data.responses) {
    auto d = live.datasets.find(key);
    if (d == live.datasets.end()) continue;
    Observation obs;
    obs.coded = ToCoded(live.study.factors, t.data.settings);
    obs.y = value.value;
    obs.run = static_cast<int>(t.id);
    d->second.runs.push_back(std::move(obs));
  }
}

void ModelCache::Load(const Study& study, const std::vector<Trial>& trials) {
  Live& live = live_[study.id];
  live.study = study;
  live.shared_study = std::make_shared<const Study>(study);
  live.datasets_stale = true;
  for (const Trial& t : trials) ApplyTrial(live, t);
  Publish(live);
}

void ModelCache::Apply(const std::vector<Change>& changes) {
  std::map<std::int64_t, bool> touched;
  for (const Change& c : changes) {
    Live& live = live_[c.study_id];
    if (c.study) {
      live.study = *c.study;
      live.shared_study = std::make_shared<const Study>(*c.study);
      live.datasets_stale = true;
    }
    for (const Trial& t : c.trials) ApplyTrial(live, t);
    touched[c.study_id] = true;
  }
  for (const auto& [id, unused] : touched) Publish(live_[id]);
}

void ModelCache::Publish(Live& live) {
  auto start = std::chrono::steady_clock::now();
  auto snapshot = std::make_shared<ModelSnapshot>();
  snapshot->study_id = live.study.id;
  snapshot->version = live.version;
  snapshot->study = live.shared_study;
  if (live.datasets_stale) {
    live.datasets.clear();
    for (const ResponseDef& r : live.study.responses) live.datasets[r.key] = BuildDataset(live.study, live.trials, r.key);
    live.datasets_stale = false;
    live.fits.clear();
  }
  snapshot->active_trials = live.active_trials;
  AnalysisOptions options;
  StatusOr<ModelOrder> order = ParseModelOrder(live.study.model_order);
  if (order.ok()) options.model.order = *order;
  for (const ResponseDef& r : live.study.responses) {
    ResponseModel m;
    m.key = r.key;
    const Dataset& data = live.datasets[r.key];
    StatusOr<Analysis> analysis = data.runs.empty() ? StatusOr<Analysis>(FailedPreconditionError("no trials yet"))
                                                    : Refit(live, r.key, options);
    m.study_id = live.study.id;
    m.version = live.version;
    m.n = static_cast<int>(data.runs.size());
    if (analysis.ok()) {
      m.estimable = true;
      m.analysis = std::make_shared<const Analysis>(std::move(analysis).value());
    } else {
      m.detail = "the model cannot be fitted yet: " + analysis.status().message();
    }
    m.etag = "\"m" + std::to_string(live.study.id) + "-" + std::to_string(live.version) + "-" + r.key + "\"";
    snapshot->responses.push_back(std::move(m));
  }
  if (metrics_) {
    metrics_->RecordRefit(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    snapshots_[live.study.id] = std::move(snapshot);
  }
  changed_.notify_all();
}

StatusOr<Analysis> ModelCache::Refit(Live& live, const std::string& key, const AnalysisOptions& options) {
  const Dataset& data = live.datasets[key];
  const int k = static_cast<int>(live.study.factors.size());
  Live::LiveFit& fit = live.fits[key];
  if (fit.state == nullptr || fit.consumed > data.runs.size()) {
    StatusOr<std::vector<Term>> terms = ResolveModelTerms(options.model, k);
    if (!terms.ok()) return terms.status();
    StatusOr<FitState> state = FitState::Create(k, StateTermsFor(*terms, k, options.fit_summary), 1);
    if (!state.ok()) return state.status();
    fit.state = std::make_unique<FitState>(std::move(state).value());
    fit.consumed = 0;
  }
  for (; fit.consumed < data.runs.size(); ++fit.consumed) {
    const Observation& obs = data.runs[fit.consumed];
    Status added = fit.state->AddTrial(obs.coded, obs.block, obs.y, obs.run);
    if (!added.ok()) {
      fit.state.reset();  // rebuilt on the next refit; Analyze reports the problem with its own message
      return Analyze(data, options);
    }
  }
  StatusOr<Analysis> analysis = AnalyzeFitState(*fit.state, live.study.factors, key, options);
  // Too few runs or nothing estimable yet: Analyze validates the dataset and names the problem the same way the
  // CLI does (cheap at that size).
  if (!analysis.ok()) return Analyze(data, options);
  return analysis;
}

std::shared_ptr<const ModelSnapshot> ModelCache::Get(std::int64_t study_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = snapshots_.find(study_id);
  return it == snapshots_.end() ? nullptr : it->second;
}

std::shared_ptr<const ModelSnapshot> ModelCache::WaitNewer(std::int64_t study_id, std::int64_t version,
                                                           std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  std::shared_ptr<const ModelSnapshot> found;
  changed_.wait_for(lock, timeout, [&] {
    if (stopped_) return true;
    auto it = snapshots_.find(study_id);
    if (it != snapshots_.end() && it->second->version > version) found = it->second;
    return found != nullptr;
  });
  return stopped_ ? nullptr : found;
}

void ModelCache::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopped_ = true;
  }
  changed_.notify_all();
}

bool ModelCache::stopped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stopped_;
}

}  // namespace fieldtune
