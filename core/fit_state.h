// Incremental sufficient statistics for least squares on one response: per distinct setting (coded settings + block)
// the count, mean and within-setting sum of squares (Welford), and the triangular factor of the model matrix,
// updated by Givens rotations, so adding a trial costs O(p^2) whatever the number of earlier trials.
// Thread-compatible: const methods may run concurrently; mutation needs external synchronisation.
#pragma once

#include <cstdint>
#include <vector>

#include "core/status.h"
#include "core/terms.h"

namespace fieldtune {

struct Observation;

// The runs that share one setting. Blocks count as part of the setting (pure error is computed within blocks).
struct SettingStats {
  std::vector<double> coded;
  int block = 0;
  int count = 0;
  double mean = 0;  // mean response
  double m2 = 0;    // sum of squared deviations from the mean (Welford)
};

struct TrialRecord {
  int run = 0;      // caller's run number
  int setting = 0;  // index into settings()
  double y = 0;
};

// Columns of the model matrix: 0 = intercept, 1 .. num_block_columns() = block effects (sum-to-zero coding:
// block b < B-1 is +1 in column b, the last block is -1 in every block column), then terms()[1..].
class FitState {
 public:
  // `terms` must start with the intercept; `num_blocks` <= 1 means no block term. Fails on a bad term list.
  static StatusOr<FitState> Create(int k, std::vector<Term> terms, int num_blocks);

  // Adds one trial in O(p^2). Fails (state unchanged) on a wrong number of settings, a bad block or non-finite input.
  Status AddTrial(const std::vector<double>& coded, int block, double y, int run = 0);
  // Adds many trials at once, then rebuilds the factor from the distinct settings (O(d p^2)).
  Status AddTrials(const std::vector<Observation>& runs);
  // Removes the trial with caller's run number `run` (exclusion); rebuilds the factor. NotFound when absent.
  Status RemoveTrial(int run);

  int k() const { return k_; }
  int n() const { return static_cast<int>(trials_.size()); }
  int num_blocks() const { return num_blocks_; }
  int num_block_columns() const { return num_blocks_ > 1 ? num_blocks_ - 1 : 0; }
  int num_columns() const { return p_; }
  const std::vector<Term>& terms() const { return terms_; }
  // Column of terms()[i] in the model matrix.
  int TermColumn(int term_index) const { return term_index == 0 ? 0 : num_block_columns() + term_index; }
  // Model-matrix row (all columns) for coded settings and a block.
  std::vector<double> Row(const std::vector<double>& coded, int block) const;
  // The same row written to out[0 .. num_columns()).
  void RowInto(const std::vector<double>& coded, int block, double* out) const;
  // The distinct coded settings that have runs (settings in different blocks count once), in first-seen order.
  std::vector<std::vector<double>> DistinctPoints() const;

  const std::vector<SettingStats>& settings() const { return settings_; }
  const std::vector<TrialRecord>& trials() const { return trials_; }
  double sum_y() const { return sum_y_; }
  // Pure error: sum over settings of the within-setting SS, and its df (n - number of occupied settings).
  double PureErrorSs() const { return pure_error_ss_; }
  int PureErrorDf() const { return n() - occupied_; }

  // The augmented upper-triangular factor [R z; 0 s] of [X y], (p+1) x (p+1), row-major: R'R = X'X, R'z = X'y,
  // s^2 = y'y - |z|^2 (the residual of the full column set).
  const std::vector<double>& factor() const { return factor_; }

 private:
  FitState() = default;
  Status Validate(const std::vector<double>& coded, int block, double y) const;
  int FindOrAddSetting(const std::vector<double>& coded, int block);
  void InsertSlot(int setting);
  void AddRowToFactor(const std::vector<double>& row, double y, double weight);
  void RebuildFactor();
  void AddToSetting(int idx, double y);

  int k_ = 0;
  int num_blocks_ = 0;
  int p_ = 0;
  std::vector<Term> terms_;
  // Per term t, each factor index repeated by its power (A^2B: 0, 0, 1), in
  // term_factors_[term_factor_start_[t] .. term_factor_start_[t + 1]).
  std::vector<int> term_factors_;
  std::vector<int> term_factor_start_;
  std::vector<SettingStats> settings_;
  std::vector<TrialRecord> trials_;
  std::vector<double> factor_;
  double sum_y_ = 0;
  double pure_error_ss_ = 0;  // running sum of the settings' m2
  int occupied_ = 0;          // settings with count > 0
  // Open-addressing hash index of settings_: slots hold a setting index or -1; load factor <= 1/2.
  std::vector<int> slots_;
  std::vector<uint64_t> setting_hash_;  // hash of each setting's coded values and block
};

}  // namespace fieldtune
