// Update, publish and (lazily) complete and render per-study model snapshots.
#include "server/live/model_cache.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/analyze.h"
#include "core/terms.h"
#include "server/codec/analysis_json.h"
#include "server/codec/binomial_json.h"
#include "server/codec/gzip.h"
#include "server/codec/json_numbers.h"
#include "server/live/binomial_surface.h"

namespace fieldtune {

const ResponseModel* ModelSnapshot::Find(const std::string& key) const {
  for (const ResponseModel& r : responses) {
    if (r.key == key) return &r;
  }
  return nullptr;
}

std::shared_ptr<const std::string> ModelSnapshot::Answer(const std::string& key) const {
  MutexLock lock(&answers_->mu);
  auto it = answers_->by_key.find(key);
  return it == answers_->by_key.end() ? nullptr : it->second;
}

void ModelSnapshot::RememberAnswer(const std::string& key, std::string body) const {
  MutexLock lock(&answers_->mu);
  if (answers_->by_key.size() >= kMaxAnswers) return;
  answers_->by_key.emplace(key, std::make_shared<const std::string>(std::move(body)));
}

const Analysis* ResponseModel::Lazy::Incremental() {
  std::call_once(incremental_once, [&] {
    if (source == nullptr) return;
    StatusOr<Analysis> current = source->Current();
    if (current.ok()) incremental = std::make_shared<const Analysis>(std::move(current).value());
    source = nullptr;  // the live state moves on
  });
  return incremental.get();
}

const Analysis* ResponseModel::Incremental() const { return estimable ? lazy_->Incremental() : nullptr; }

const Analysis* ResponseModel::Full() const {
  if (!estimable) return nullptr;
  Lazy& lazy = *lazy_;
  std::call_once(lazy.full_once, [&] {
    StatusOr<Analysis> full = Analyze(BuildDataset(*lazy.study, lazy.trials, key), lazy.options);
    if (full.ok()) {
      lazy.full = std::make_shared<const Analysis>(std::move(full).value());
    } else if (const Analysis* incremental = lazy.Incremental()) {
      lazy.full = std::make_shared<const Analysis>(*incremental);
    }
  });
  return lazy.full.get();
}

const std::string& ResponseModel::Body(bool with_diagnostics) const {
  Lazy::Rendered& r = lazy_->bodies[with_diagnostics ? 1 : 0];
  std::call_once(r.once, [&] {
    nlohmann::json body;
    if (estimable) {
      body = AnalysisToJson(*Full(), with_diagnostics);
    } else {
      body = {{"response", key}, {"n", n}, {"detail", detail}};
    }
    body["estimable"] = estimable;
    body["study_id"] = study_id;
    body["version"] = version;
    r.text = CanonicalJsonText(body);
  });
  return r.text;
}

namespace {

// Successes out of attempts stay data down to core's observation.
void SetCounts(const ResponseValue& value, Observation* obs) {
  if (!value.successes || !value.attempts) return;
  obs->successes = static_cast<double>(*value.successes);
  obs->attempts = static_cast<double>(*value.attempts);
}

// One active observation more (`delta` +1) or less (-1) in `kinds`: a count when it gives successes out of attempts
// (attempts > 0, as BuildBinomialDataset needs), else a plain number.
void CountValueKind(const Observation& obs, int delta, ResponseValueKinds* kinds) {
  (obs.attempts > 0 ? kinds->counts : kinds->numbers) += delta;
}

}  // namespace

const std::string& ResponseModel::GzipBody(bool with_diagnostics) const {
  Lazy::Rendered& r = lazy_->bodies[with_diagnostics ? 1 : 0];
  const std::string& text = Body(with_diagnostics);
  std::call_once(r.gzip_once, [&] { r.gzip = GzipCompress(text); });
  return r.gzip;
}

std::string ResponseModel::Etag(bool with_diagnostics, bool gzip) const {
  if (!with_diagnostics && !gzip) return etag;
  std::string tag = etag.substr(0, etag.size() - 1);
  if (with_diagnostics) tag += "+diagnostics";
  if (gzip) tag += "+gzip";
  return tag + "\"";
}

const BinomialAnalysis* ResponseModel::Binomial(BinomialFamily family, std::string* why) const {
  Lazy::BinomialFit& b = lazy_->binomial[family == BinomialFamily::kBinomial ? 0 : 1];
  std::call_once(b.once, [&] {
    if (!lazy_->study) {
      b.detail = "the model cannot be fitted yet";
      return;
    }
    StatusOr<BinomialAnalysis> fit = FitStudyBinomial(*lazy_->study, lazy_->trials, key, lazy_->options.model, family);
    if (fit.ok()) {
      b.fit = std::make_shared<const BinomialAnalysis>(std::move(fit).value());
    } else {
      b.detail = "the binomial surface cannot be fitted: " + fit.status().message();
    }
  });
  if (why) *why = b.detail;
  return b.fit.get();
}

const std::string& ResponseModel::BinomialBody(BinomialFamily family, bool gzip) const {
  Lazy::BinomialFit& b = lazy_->binomial[family == BinomialFamily::kBinomial ? 0 : 1];
  std::string why;
  const BinomialAnalysis* fit = Binomial(family, &why);
  std::call_once(b.body.once, [&] {
    nlohmann::json body;
    if (fit) {
      body = BinomialAnalysisToJson(*fit);
    } else {
      body = {{"response", key}, {"family", BinomialFamilyName(family)}, {"n", n}, {"detail", why}};
    }
    body["estimable"] = fit != nullptr;
    body["study_id"] = study_id;
    body["version"] = version;
    b.body.text = CanonicalJsonText(body);
  });
  if (!gzip) return b.body.text;
  std::call_once(b.body.gzip_once, [&] { b.body.gzip = GzipCompress(b.body.text); });
  return b.body.gzip;
}

std::string ResponseModel::BinomialEtag(BinomialFamily family, bool gzip) const {
  return etag.substr(0, etag.size() - 1) + "+" + BinomialFamilyName(family) + (gzip ? "+gzip" : "") + "\"";
}

std::optional<Observation> TrialObservation(const Study& study, const Trial& t, const std::string& response) {
  if (t.excluded || t.data.settings.size() != study.factors.size()) return std::nullopt;
  auto it = t.data.responses.find(response);
  if (it == t.data.responses.end()) return std::nullopt;
  Observation obs;
  obs.coded = ToCoded(study.factors, t.data.settings);
  obs.y = it->second.value;
  obs.run = static_cast<int>(t.id);
  SetCounts(it->second, &obs);
  return obs;
}

Dataset BuildDataset(const Study& study, const TrialLog::View& trials, const std::string& response) {
  Dataset data;
  data.factors = study.factors;
  data.response = response;
  trials.ForEach([&](const Trial& t) {
    if (std::optional<Observation> obs = TrialObservation(study, t, response)) data.runs.push_back(std::move(*obs));
  });
  return data;
}

void ModelCache::ApplyTrial(Live& live, const Trial& t) {
  auto found = live.position.find(t.id);
  const Trial* old = found == live.position.end() ? nullptr : &live.trials[found->second];
  if (old) live.active_trials -= old->excluded ? 0 : 1;
  live.active_trials += t.excluded ? 0 : 1;
  live.version = std::max(live.version, t.cursor);
  if (!live.fits_stale) {
    for (auto& [key, fit] : live.fits) {
      std::optional<Observation> was = old ? TrialObservation(live.study, *old, key) : std::nullopt;
      std::optional<Observation> now = TrialObservation(live.study, t, key);
      ResponseValueKinds& kinds = live.kinds[key];
      if (was) CountValueKind(*was, -1, &kinds);
      if (now) CountValueKind(*now, +1, &kinds);
      if (!fit.analysis) continue;
      Status s;
      if (was && now) {
        s = fit.analysis->Replace(*now);  // a correction
      } else if (was) {
        s = fit.analysis->Remove(was->run);  // an exclusion
      } else if (now) {
        s = fit.analysis->Add(*now);  // a new trial, or an inclusion
      }
      if (!s.ok()) live.fits_stale = true;  // rebuilt from the trials at publication, naming the problem
    }
  }
  if (old) {
    live.trials.Set(found->second, t);  // `old` is gone from here on
  } else {
    live.position.emplace(t.id, live.trials.Append(t));
  }
}

void ModelCache::SetStudy(Live& live, const Study& study) {
  const bool same_model = live.shared_study && live.study.factors.size() == study.factors.size() &&
                          std::equal(live.study.factors.begin(), live.study.factors.end(), study.factors.begin(),
                                     [](const Factor& a, const Factor& b) {
                                       return a.key == b.key && a.low == b.low && a.high == b.high;
                                     }) &&
                          live.study.responses.size() == study.responses.size() &&
                          std::equal(live.study.responses.begin(), live.study.responses.end(),
                                     study.responses.begin(),
                                     [](const ResponseDef& a, const ResponseDef& b) { return a.key == b.key; }) &&
                          live.study.model_order == study.model_order;
  live.study = study;
  live.shared_study = std::make_shared<const Study>(study);
  if (same_model) return;
  live.fits_stale = true;
  live.options = AnalysisOptions{};
  StatusOr<ModelOrder> order = ParseModelOrder(study.model_order);
  if (order.ok()) live.options.model.order = *order;
}

void ModelCache::RebuildFits(Live& live) {
  live.fits.clear();
  live.kinds.clear();
  for (const ResponseDef& r : live.study.responses) {
    ResponseValueKinds& kinds = live.kinds[r.key];
    Live::Fit& fit = live.fits[r.key];
    StatusOr<IncrementalAnalysis> created = IncrementalAnalysis::Create(live.study.factors, r.key, live.options);
    if (created.ok()) {
      fit.analysis.emplace(std::move(created).value());
    } else {
      fit.error = created.status();
    }
    // One walk over the trials: every observation counts towards the kinds, and goes into the analysis while there is
    // one (an observation it refuses ends it, with the reason).
    for (std::size_t i = 0; i < live.trials.size(); ++i) {
      std::optional<Observation> obs = TrialObservation(live.study, live.trials[i], r.key);
      if (!obs) continue;
      CountValueKind(*obs, +1, &kinds);
      if (!fit.analysis) continue;
      Status added = fit.analysis->Add(*obs);
      if (!added.ok()) {
        fit.error = InvalidArgumentError("run " + std::to_string(obs->run) + ": " + added.message());
        fit.analysis.reset();
      }
    }
  }
  live.fits_stale = false;
}

void ModelCache::Load(const Study& study, const std::vector<Trial>& trials) {
  Settle();
  Live& live = live_[study.id];
  SetStudy(live, study);
  live.fits_stale = true;
  for (const Trial& t : trials) ApplyTrial(live, t);
  Publish(live);
}

void ModelCache::Apply(const std::vector<Change>& changes) {
  Settle();  // the snapshots published so far read the live analyses until then
  std::map<std::int64_t, bool> touched;
  for (const Change& c : changes) {
    Live& live = live_[c.study_id];
    if (c.study) SetStudy(live, *c.study);
    for (const Trial& t : c.trials) ApplyTrial(live, t);
    touched[c.study_id] = true;
  }
  for (const auto& [id, unused] : touched) Publish(live_[id]);
}

void ModelCache::Publish(Live& live) {
  auto start = std::chrono::steady_clock::now();
  if (live.fits_stale) RebuildFits(live);
  auto snapshot = std::make_shared<ModelSnapshot>();
  snapshot->study_id = live.study.id;
  snapshot->version = live.version;
  snapshot->study = live.shared_study;
  snapshot->active_trials = live.active_trials;
  snapshot->trials = live.trials.view();
  Unsettled unsettled;
  for (const ResponseDef& r : live.study.responses) {
    ResponseModel m;
    m.key = r.key;
    m.study_id = live.study.id;
    m.version = live.version;
    const Live::Fit& fit = live.fits[r.key];
    m.n = fit.analysis ? fit.analysis->n() : 0;
    m.kinds = live.kinds[r.key];
    m.default_family = DefaultFamily(r, m.kinds);
    // Whether the model can be fitted (one fit); the analysis itself waits for Settle.
    const Status estimable = !fit.analysis ? fit.error
                             : m.n == 0    ? FailedPreconditionError("no trials yet")
                                           : fit.analysis->Check();
    m.lazy_->study = live.shared_study;  // the binomial surface reads them too, estimable or not
    m.lazy_->trials = snapshot->trials;
    m.lazy_->options = live.options;
    if (estimable.ok()) {
      m.estimable = true;
      m.lazy_->source = &*fit.analysis;
      unsettled.models.push_back(m.lazy_);
    } else {
      m.detail = "the model cannot be fitted yet: " + estimable.message();
    }
    m.etag = "\"m" + std::to_string(live.study.id) + "-" + std::to_string(live.version) + "-" + r.key + "\"";
    snapshot->responses.push_back(std::move(m));
  }
  unsettled.publish_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  unsettled_.push_back(std::move(unsettled));
  {
    MutexLock lock(&mu_);
    snapshots_[live.study.id] = std::move(snapshot);
  }
  changed_.SignalAll();
}

void ModelCache::Settle() {
  for (Unsettled& u : unsettled_) {
    auto start = std::chrono::steady_clock::now();
    for (const std::shared_ptr<ResponseModel::Lazy>& lazy : u.models) lazy->Incremental();
    if (metrics_) {
      metrics_->RecordRefit(u.publish_seconds +
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  }
  unsettled_.clear();
}

std::shared_ptr<const ModelSnapshot> ModelCache::Get(std::int64_t study_id) const {
  MutexLock lock(&mu_);
  auto it = snapshots_.find(study_id);
  return it == snapshots_.end() ? nullptr : it->second;
}

std::shared_ptr<const ModelSnapshot> ModelCache::WaitNewer(std::int64_t study_id, std::int64_t version,
                                                           std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  MutexLock lock(&mu_);
  for (;;) {
    if (stopped_) return nullptr;
    auto it = snapshots_.find(study_id);
    if (it != snapshots_.end() && it->second->version > version) return it->second;
    auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return nullptr;
    changed_.WaitFor(&mu_, deadline - now);
  }
}

void ModelCache::Stop() {
  {
    MutexLock lock(&mu_);
    stopped_ = true;
  }
  changed_.SignalAll();
}

bool ModelCache::stopped() const {
  MutexLock lock(&mu_);
  return stopped_;
}

}  // namespace fieldtune
