// The live model of every study: refitted on the store's publisher thread after each commit (before the writers' callers
// return) and published as an immutable, versioned snapshot that readers take without waiting (shared_ptr swap).
// Thread-safe: Apply/Load from one thread (the store's publisher, or start-up); Get/WaitNewer from any thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/fit_state.h"
#include "server/base/metrics.h"
#include "server/store/store.h"

namespace fieldtune {

struct ResponseModel {
  std::string key;
  bool estimable = false;
  std::string etag;  // quoted strong ETag of Body()
  std::shared_ptr<const Analysis> analysis;  // null when not estimable
  std::int64_t study_id = 0, version = 0;
  int n = 0;
  std::string detail;  // what is missing when not estimable

  // The JSON document served by GET /model (analysis + version), rendered once on first use (off the write path).
  const std::string& Body() const;

 private:
  struct Rendered {
    std::once_flag once;
    std::string text;
  };
  std::shared_ptr<Rendered> rendered_ = std::make_shared<Rendered>();
};

struct ModelSnapshot {
  std::int64_t study_id = 0;
  // Version of the model: the id of the latest trial row the study had when it was built (0: none). Monotonic,
  // and the same after a restart for the same data.
  std::int64_t version = 0;
  int active_trials = 0;
  std::shared_ptr<const Study> study;
  std::vector<ResponseModel> responses;

  const ResponseModel* Find(const std::string& key) const;
};

class ModelCache {
 public:
  explicit ModelCache(Metrics* metrics) : metrics_(metrics) {}

  // Start-up: the study and all its trials.
  void Load(const Study& study, const std::vector<Trial>& trials);
  // Store commit listener: applies the changes and republishes every study they touch.
  void Apply(const std::vector<Change>& changes);

  // The current snapshot, or null for an unknown study. Never blocks on a refit.
  std::shared_ptr<const ModelSnapshot> Get(std::int64_t study_id) const;
  // Waits up to `timeout` for a snapshot newer than `version`; returns it, or null on timeout / Stop().
  std::shared_ptr<const ModelSnapshot> WaitNewer(std::int64_t study_id, std::int64_t version,
                                                 std::chrono::milliseconds timeout) const;
  void Stop();
  bool stopped() const;

 private:
  struct Live {
    Study study;
    std::shared_ptr<const Study> shared_study;  // the same, shared by the snapshots until the study changes
    std::map<std::int64_t, Trial> trials;
    std::int64_t version = 0;
    int active_trials = 0;
    // Per response key, the dataset of the active trials, kept up to date by appending new trials (O(1) each);
    // rebuilt (O(n)) only after a correction, exclusion or inclusion, or a study change.
    std::map<std::string, Dataset> datasets;
    bool datasets_stale = true;
    // Per response key, the incremental fit state over the first `consumed` runs of its dataset: a new trial costs
    // O(p^2) (core/fit_state.h) instead of refitting every run. Rebuilt with the datasets.
    struct LiveFit {
      std::unique_ptr<FitState> state;
      size_t consumed = 0;
    };
    std::map<std::string, LiveFit> fits;
  };
  // Applies one trial's new state to `live`, appending it to the datasets when it is a new active trial.
  static void ApplyTrial(Live& live, const Trial& trial);
  void Publish(Live& live);  // refit and swap in a new snapshot
  // The analysis of one response from its live fit state, brought up to date with the dataset first.
  static StatusOr<Analysis> Refit(Live& live, const std::string& key, const AnalysisOptions& options);

  Metrics* metrics_;
  std::map<std::int64_t, Live> live_;  // touched only by the loading/writer thread

  mutable std::mutex mu_;
  mutable std::condition_variable changed_;
  std::map<std::int64_t, std::shared_ptr<const ModelSnapshot>> snapshots_;
  bool stopped_ = false;
};

// The dataset of one response from a study's active (not excluded) trials that have that response.
Dataset BuildDataset(const Study& study, const std::map<std::int64_t, Trial>& trials, const std::string& response);

}  // namespace fieldtune
