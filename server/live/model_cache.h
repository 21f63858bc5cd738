// The live model of every study: updated on the store's publisher thread after each commit (before the writers'
// callers return) and published as an immutable, versioned snapshot that readers take without waiting (shared_ptr
// swap). The update before the callers return is O(p^2) per trial plus one model fit that says whether the model is
// estimable (IncrementalAnalysis::Check); the O(p^3) analysis (core/incremental_analysis.h) follows right after the
// callers were acknowledged (Settle), whatever the number of trials; what needs a pass over the trials (PRESS and the other run statistics, the per-run diagnostics, the design
// points the optimum starts from) is computed on the first read that needs it, once per version, from the trials the
// snapshot holds (server/live/trial_log.h), and so are the rendered (and gzip-compressed) /model bodies.
// Thread-safe: Apply/Load/Settle one call at a time, each after the previous one (start-up, then the store's commit and
// acknowledged listeners: its publisher thread, or a lone writer's own, handed over under the store's mutex);
// Get/WaitNewer from any thread; a
// snapshot and its lazily computed parts from any number of threads.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>  // std::once_flag
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/analysis.h"
#include "core/binomial_glm.h"
#include "core/incremental_analysis.h"
#include "server/base/metrics.h"
#include "server/base/mutex.h"
#include "server/base/thread_annotations.h"
#include "server/live/binomial_surface.h"
#include "server/live/trial_log.h"
#include "server/store/store.h"

namespace fieldtune {

struct ResponseModel {
  std::string key;
  bool estimable = false;
  std::string etag;  // quoted strong ETag of Body(false) (the gzip form and the diagnostics form have their own)
  std::int64_t study_id = 0, version = 0;
  int n = 0;
  std::string detail;  // what is missing when not estimable
  // How this version's active trials give the response (counts or plain numbers), and the family its answers use
  // without ?family= (DefaultFamily of the response's definition and these kinds, server/live/binomial_surface.h).
  ResponseValueKinds kinds;
  std::optional<BinomialFamily> default_family;

  // The analysis without the run statistics (IncrementalAnalysis::Current) of this version, computed once: by the
  // model cache as soon as the writers of this version were acknowledged (ModelCache::Settle), or by the first reader
  // that asks before that. Null when not estimable. Full() is the complete one.
  const Analysis* Incremental() const;
  // The complete analysis (Analyze of the trials this version was fitted on: run statistics, diagnostics, design
  // points), computed on first use; Incremental() when that fails. Null when not estimable.
  const Analysis* Full() const;
  // The JSON document served by GET /model (analysis + version), rendered once on first use (off the write path):
  // "diagnostics" is null unless `with_diagnostics`.
  const std::string& Body(bool with_diagnostics = false) const;
  // Body(with_diagnostics) gzip-compressed, once.
  const std::string& GzipBody(bool with_diagnostics = false) const;
  // The ETag of a representation: etag for the plain body, with "+diagnostics" and/or "+gzip" inside the quotes.
  std::string Etag(bool with_diagnostics, bool gzip) const;

  // The binomial (logit) surface of this response for `family` (GET /model?family=, /optimum?family=), fitted on
  // first use from the trials this version was fitted on (server/live/binomial_surface.h); null when the trials are
  // not all successes out of attempts or the fit fails, with the reason in *why (when given).
  const BinomialAnalysis* Binomial(BinomialFamily family, std::string* why = nullptr) const;
  // Its JSON document (BinomialAnalysisToJson + estimable, study_id, version; or response, family, n, detail and
  // estimable false), rendered once; gzip-compressed once.
  const std::string& BinomialBody(BinomialFamily family, bool gzip) const;
  // etag with "+<family>" (and "+gzip") inside the quotes.
  std::string BinomialEtag(BinomialFamily family, bool gzip) const;

 private:
  friend class ModelCache;
  struct Lazy {
    // The live analysis this version was published from, until Incremental() ran (ModelCache::Settle runs it before
    // the live state changes again, so a reader's run never overlaps a change).
    const IncrementalAnalysis* source = nullptr;
    std::once_flag incremental_once;
    std::shared_ptr<const Analysis> incremental;
    const Analysis* Incremental();
    // Inputs of the complete analysis.
    std::shared_ptr<const Study> study;
    TrialLog::View trials;
    AnalysisOptions options;
    std::once_flag full_once;
    std::shared_ptr<const Analysis> full;
    struct Rendered {
      std::once_flag once, gzip_once;
      std::string text, gzip;
    };
    Rendered bodies[2];  // without, with diagnostics
    struct BinomialFit {
      std::once_flag once;
      std::shared_ptr<const BinomialAnalysis> fit;
      std::string detail;
      Rendered body;
    };
    BinomialFit binomial[2];  // by BinomialFamily: binomial, quasi-binomial
  };
  std::shared_ptr<Lazy> lazy_ = std::make_shared<Lazy>();
};

struct ModelSnapshot {
  std::int64_t study_id = 0;
  // Version of the model: the id of the latest trial row the study had when it was built (0: none). Monotonic,
  // and the same after a restart for the same data.
  std::int64_t version = 0;
  int active_trials = 0;
  std::shared_ptr<const Study> study;
  std::vector<ResponseModel> responses;
  // Every trial of the study as this version has them (excluded ones included), in id order: what the models were
  // fitted on, shared with the other snapshots.
  TrialLog::View trials;

  const ResponseModel* Find(const std::string& key) const;

  // Answers computed from this snapshot (GET /optimum, /suggestions), by a key naming the request and its options;
  // kept while the snapshot is alive, at most kMaxAnswers (later ones are computed each time). Thread-safe.
  static constexpr std::size_t kMaxAnswers = 32;
  std::shared_ptr<const std::string> Answer(const std::string& key) const;
  void RememberAnswer(const std::string& key, std::string body) const;

 private:
  struct Answers {
    Mutex mu;
    std::map<std::string, std::shared_ptr<const std::string>> by_key GUARDED_BY(mu);
  };
  std::shared_ptr<Answers> answers_ = std::make_shared<Answers>();
};

class ModelCache {
 public:
  explicit ModelCache(Metrics* metrics) : metrics_(metrics) {}
  ~ModelCache() { Settle(); }  // snapshots may outlive the cache: none may still read its live state
  ModelCache(const ModelCache&) = delete;
  ModelCache& operator=(const ModelCache&) = delete;

  // Start-up: the study and all its trials.
  void Load(const Study& study, const std::vector<Trial>& trials);
  // Store commit listener: applies the changes and republishes every study they touch (Settle first).
  void Apply(const std::vector<Change>& changes);
  // Computes the incremental analyses of the snapshots published since the last call, recording each refit's time
  // (its publication and this). Apply and Load call it before they change anything; the store's acknowledged
  // listener calls it so that the analysis runs after the writers were answered. Same thread as Apply.
  void Settle();

  // The current snapshot, or null for an unknown study. Never blocks on a refit.
  std::shared_ptr<const ModelSnapshot> Get(std::int64_t study_id) const EXCLUDES(mu_);
  // Waits up to `timeout` for a snapshot newer than `version`; returns it, or null on timeout / Stop().
  std::shared_ptr<const ModelSnapshot> WaitNewer(std::int64_t study_id, std::int64_t version,
                                                 std::chrono::milliseconds timeout) const EXCLUDES(mu_);
  void Stop() EXCLUDES(mu_);
  bool stopped() const EXCLUDES(mu_);

 private:
  struct Live {
    Study study;
    std::shared_ptr<const Study> shared_study;  // the same, shared by the snapshots until the study changes
    TrialLog trials;                             // every trial, in id order
    std::unordered_map<std::int64_t, std::size_t> position;  // trial id -> index in `trials`
    std::int64_t version = 0;
    int active_trials = 0;
    AnalysisOptions options;
    // Per response key, the incremental analysis of its active trials (O(p^2) per change); rebuilt from `trials`
    // (O(n)) only when the factors, responses or model order change, or an update failed.
    struct Fit {
      std::optional<IncrementalAnalysis> analysis;
      Status error;  // why `analysis` is missing
    };
    std::map<std::string, Fit> fits;
    // Per response key, how its active trials give it (counts or numbers), kept with `fits` (rebuilt with them).
    std::map<std::string, ResponseValueKinds> kinds;
    bool fits_stale = true;
  };
  // Applies one trial's new state to `live` and its incremental analyses.
  static void ApplyTrial(Live& live, const Trial& trial);
  static void SetStudy(Live& live, const Study& study);
  static void RebuildFits(Live& live);
  void Publish(Live& live) EXCLUDES(mu_);  // refit and swap in a new snapshot

  Metrics* metrics_;
  // Touched only by Load/Apply/Settle, which never overlap and are ordered by the store's hand-over (start-up, then
  // the store's listeners): confined to one thread at a time, so no lock (and nothing for the analysis to check).
  std::map<std::int64_t, Live> live_;
  // Publications whose incremental analyses Settle has not run yet, with the time the publication took.
  struct Unsettled {
    std::vector<std::shared_ptr<ResponseModel::Lazy>> models;
    double publish_seconds = 0;
  };
  std::vector<Unsettled> unsettled_;

  mutable Mutex mu_;
  mutable CondVar changed_;  // with mu_: a snapshot was published, or Stop()
  std::map<std::int64_t, std::shared_ptr<const ModelSnapshot>> snapshots_ GUARDED_BY(mu_);
  bool stopped_ GUARDED_BY(mu_) = false;
};

// The observation of `trial` for `response` (coded settings, value, run = trial id), or nullopt when the trial is
// excluded, lacks the response or has the wrong number of settings.
std::optional<Observation> TrialObservation(const Study& study, const Trial& trial, const std::string& response);

// The dataset of one response from the active (not excluded) trials of `trials` that have that response.
Dataset BuildDataset(const Study& study, const TrialLog::View& trials, const std::string& response);

}  // namespace fieldtune
