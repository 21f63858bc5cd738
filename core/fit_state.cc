// FitState: distinct-setting statistics and a Givens-updated triangular factor of the model matrix.
#include "core/fit_state.h"

#include <cmath>
#include <cstring>
#include <algorithm>
#include <string>

#include <Eigen/Dense>

#include "core/analysis.h"

namespace fieldtune {
namespace {

// Rows per Householder chunk when the factor is rebuilt from many settings.
constexpr int kRebuildChunkRows = 1024;

// Hash of a setting (coded values bit for bit, -0.0 as 0.0, and the block): splitmix-style mixing.
uint64_t SettingHash(const std::vector<double>& coded, int block) {
  uint64_t h = 0x9E3779B97F4A7C15ULL ^ static_cast<uint64_t>(block);
  for (double c : coded) {
    double v = c + 0.0;
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h ^= bits + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ULL;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBULL;
    h ^= h >> 31;
  }
  return h;
}

bool SameSetting(const std::vector<double>& a, const std::vector<double>& b) {
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) return false;  // -0.0 == 0.0, as in the hash
  }
  return true;
}

}  // namespace

StatusOr<FitState> FitState::Create(int k, std::vector<Term> terms, int num_blocks) {
  if (k < 1) return InvalidArgumentError("a model needs at least one factor");
  if (terms.empty() || !terms[0].IsIntercept()) return InvalidArgumentError("the term list must start with the intercept");
  for (size_t i = 0; i < terms.size(); ++i) {
    if (static_cast<int>(terms[i].powers.size()) != k) {
      return InvalidArgumentError("term " + std::to_string(i) + " has the wrong number of factors");
    }
    if (i > 0 && terms[i].IsIntercept()) return InvalidArgumentError("the intercept is listed twice");
  }
  FitState s;
  s.k_ = k;
  s.num_blocks_ = num_blocks < 1 ? 1 : num_blocks;
  s.terms_ = std::move(terms);
  s.term_factor_start_.reserve(s.terms_.size() + 1);
  for (const Term& t : s.terms_) {
    s.term_factor_start_.push_back(static_cast<int>(s.term_factors_.size()));
    for (int f = 0; f < k; ++f)
      for (int e = 0; e < t.powers[f]; ++e) s.term_factors_.push_back(f);
  }
  s.term_factor_start_.push_back(static_cast<int>(s.term_factors_.size()));
  s.p_ = 1 + s.num_block_columns() + static_cast<int>(s.terms_.size()) - 1;
  s.factor_.assign(static_cast<size_t>(s.p_ + 1) * (s.p_ + 1), 0.0);
  return s;
}

std::vector<double> FitState::Row(const std::vector<double>& coded, int block) const {
  std::vector<double> row(p_);
  RowInto(coded, block, row.data());
  return row;
}

void FitState::RowInto(const std::vector<double>& coded, int block, double* row) const {
  row[0] = 1.0;
  const int nbc = num_block_columns();
  for (int j = 0; j < nbc; ++j) row[1 + j] = block == j ? 1.0 : (block == num_blocks_ - 1 ? -1.0 : 0.0);
  for (size_t t = 1; t < terms_.size(); ++t) {
    double v = 1.0;
    for (int i = term_factor_start_[t]; i < term_factor_start_[t + 1]; ++i) v *= coded[term_factors_[i]];
    row[nbc + t] = v;
  }
}

std::vector<std::vector<double>> FitState::DistinctPoints() const {
  std::vector<std::vector<double>> out;
  if (num_blocks_ <= 1) {
    for (const SettingStats& st : settings_)
      if (st.count > 0) out.push_back(st.coded);
    return out;
  }
  // The same setting in several blocks: keep the first (a small quadratic scan per hash bucket would do too;
  // blocked designs are small, so compare against the points kept so far with the same block-free hash).
  std::vector<uint64_t> kept_hash;
  for (const SettingStats& st : settings_) {
    if (st.count == 0) continue;
    const uint64_t h = SettingHash(st.coded, 0);
    bool seen = false;
    for (size_t i = 0; i < out.size() && !seen; ++i) seen = kept_hash[i] == h && SameSetting(out[i], st.coded);
    if (seen) continue;
    out.push_back(st.coded);
    kept_hash.push_back(h);
  }
  return out;
}

Status FitState::Validate(const std::vector<double>& coded, int block, double y) const {
  if (static_cast<int>(coded.size()) != k_) {
    return InvalidArgumentError("a run has " + std::to_string(coded.size()) + " settings, the model has " +
                                std::to_string(k_) + " factors");
  }
  for (double c : coded) {
    if (!std::isfinite(c)) return InvalidArgumentError("a run has a non-finite setting");
  }
  if (!std::isfinite(y)) return InvalidArgumentError("a run has a non-finite response");
  if (block < 0 || block >= num_blocks_) {
    return InvalidArgumentError("block index " + std::to_string(block) + " is outside 0.." +
                                std::to_string(num_blocks_ - 1));
  }
  return Status::Ok();
}

void FitState::InsertSlot(int setting) {
  const size_t mask = slots_.size() - 1;
  size_t i = setting_hash_[setting] & mask;
  while (slots_[i] >= 0) i = (i + 1) & mask;
  slots_[i] = setting;
}

int FitState::FindOrAddSetting(const std::vector<double>& coded, int block) {
  const uint64_t h = SettingHash(coded, block);
  if (!slots_.empty()) {
    const size_t mask = slots_.size() - 1;
    for (size_t i = h & mask; slots_[i] >= 0; i = (i + 1) & mask) {
      const int idx = slots_[i];
      if (setting_hash_[idx] == h && settings_[idx].block == block && SameSetting(settings_[idx].coded, coded)) {
        return idx;
      }
    }
  }
  const int idx = static_cast<int>(settings_.size());
  SettingStats st;
  st.coded = coded;
  for (double& c : st.coded) c += 0.0;
  st.block = block;
  settings_.push_back(std::move(st));
  setting_hash_.push_back(h);
  if (2 * settings_.size() > slots_.size()) {
    size_t size = 64;  // a power of two, so that `& (size - 1)` wraps
    while (size < 4 * settings_.size()) size *= 2;
    slots_.assign(size, -1);
    for (int i = 0; i < static_cast<int>(settings_.size()); ++i) InsertSlot(i);
  } else {
    InsertSlot(idx);
  }
  return idx;
}

void FitState::AddRowToFactor(const std::vector<double>& row, double y, double weight) {
  // Givens rotations of the new row [w*x, w*y] into the augmented factor, one column at a time.
  const int q = p_ + 1;
  std::vector<double> v(q);
  for (int j = 0; j < p_; ++j) v[j] = weight * row[j];
  v[p_] = weight * y;
  double* f = factor_.data();
  for (int j = 0; j < q; ++j) {
    if (v[j] == 0.0) continue;
    double& rjj = f[j * q + j];
    const double r = std::hypot(rjj, v[j]);
    const double c = rjj / r, s = v[j] / r;
    rjj = r;
    v[j] = 0.0;
    for (int l = j + 1; l < q; ++l) {
      const double a = f[j * q + l], b = v[l];
      f[j * q + l] = c * a + s * b;
      v[l] = -s * a + c * b;
    }
  }
}

void FitState::RebuildFactor() {
  // Householder QR of the stacked [factor; chunk of settings], chunk by chunk. Each setting contributes the row
  // sqrt(count) * [x, mean]; the within-setting sums of squares are added to the last diagonal entry.
  const int q = p_ + 1;
  using Mat = Eigen::MatrixXd;  // column-major: Householder works on columns
  Mat top = Mat::Zero(q, q);
  double within = 0;
  int occupied_settings = 0;
  for (const SettingStats& st : settings_) occupied_settings += st.count > 0 ? 1 : 0;
  Mat stack(q + std::min(kRebuildChunkRows, occupied_settings), q);  // the rows a chunk can hold, at most

  std::vector<double> row(p_);
  size_t next = 0;
  while (next < settings_.size()) {
    int rows = 0;
    stack.topRows(q) = top;
    while (rows < kRebuildChunkRows && next < settings_.size()) {
      const SettingStats& st = settings_[next++];
      if (st.count == 0) continue;
      const double w = std::sqrt(static_cast<double>(st.count));
      RowInto(st.coded, st.block, row.data());
      for (int j = 0; j < p_; ++j) stack(q + rows, j) = w * row[j];
      stack(q + rows, p_) = w * st.mean;
      within += st.m2;
      ++rows;
    }
    if (rows == 0) break;
    Eigen::HouseholderQR<Mat> qr(stack.topRows(q + rows));
    top = qr.matrixQR().topRows(q).triangularView<Eigen::Upper>();
  }
  // Make the diagonal non-negative (rows of a triangular factor may change sign freely).
  for (int i = 0; i < q; ++i) {
    if (top(i, i) < 0) top.row(i) *= -1.0;
  }
  top(p_, p_) = std::sqrt(top(p_, p_) * top(p_, p_) + within);
  factor_.resize(static_cast<size_t>(q) * q);
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(factor_.data(), q, q) = top;
}

Status FitState::AddTrial(const std::vector<double>& coded, int block, double y, int run) {
  if (num_blocks_ <= 1) block = 0;
  FIELDTUNE_RETURN_IF_ERROR(Validate(coded, block, y));
  const int idx = FindOrAddSetting(coded, block);
  AddToSetting(idx, y);
  trials_.push_back({run, idx, y});
  const SettingStats& st = settings_[idx];
  AddRowToFactor(Row(st.coded, st.block), y, 1.0);
  return Status::Ok();
}

Status FitState::AddTrials(const std::vector<Observation>& runs) {
  for (size_t i = 0; i < runs.size(); ++i) {
    const Observation& o = runs[i];
    const int block = num_blocks_ <= 1 ? 0 : o.block;
    Status s = Validate(o.coded, block, o.y);
    if (!s.ok()) return InvalidArgumentError("run " + std::to_string(o.run) + ": " + s.message());
  }
  trials_.reserve(trials_.size() + runs.size());
  for (const Observation& o : runs) {
    const int block = num_blocks_ <= 1 ? 0 : o.block;
    const int idx = FindOrAddSetting(o.coded, block);
    AddToSetting(idx, o.y);
    trials_.push_back({o.run, idx, o.y});
  }
  RebuildFactor();
  return Status::Ok();
}

Status FitState::RemoveTrial(int run) {
  for (size_t i = 0; i < trials_.size(); ++i) {
    if (trials_[i].run != run) continue;
    const TrialRecord t = trials_[i];
    SettingStats& st = settings_[t.setting];
    // Reverse Welford step.
    if (st.count == 1) {
      st.count = 0;
      st.mean = 0;
      st.m2 = 0;
    } else {
      const double old_mean = (st.count * st.mean - t.y) / (st.count - 1);
      st.m2 -= (t.y - old_mean) * (t.y - st.mean);
      if (st.m2 < 0) st.m2 = 0;
      st.mean = old_mean;
      st.count -= 1;
    }
    sum_y_ -= t.y;
    if (st.count == 0) --occupied_;
    pure_error_ss_ = 0;
    for (const SettingStats& other : settings_) pure_error_ss_ += other.m2;
    trials_.erase(trials_.begin() + static_cast<std::ptrdiff_t>(i));
    RebuildFactor();
    return Status::Ok();
  }
  return NotFoundError("no trial with run number " + std::to_string(run));
}

void FitState::AddToSetting(int idx, double y) {
  // Welford update of the setting's mean and within-setting SS.
  SettingStats& st = settings_[idx];
  if (st.count == 0) ++occupied_;
  st.count += 1;
  const double delta = y - st.mean;
  st.mean += delta / st.count;
  const double increment = delta * (y - st.mean);
  st.m2 += increment;
  pure_error_ss_ += increment;
  sum_y_ += y;
}

}  // namespace fieldtune
