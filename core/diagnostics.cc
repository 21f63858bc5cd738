// Per-run diagnostics, PRESS, predicted R² and adequate precision from the distinct settings of a FitState.
#include "core/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

namespace fieldtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A leverage within this of 1 makes the deleted residual undefined.
constexpr double kUnitLeverageTolerance = 1e-9;
// Design-Expert's thresholds for the model-quality warnings.
constexpr double kMinAdequatePrecision = 4.0;
constexpr double kMaxPredAdjGap = 0.2;

}  // namespace

namespace {

// Rows evaluated per block, so that the block of the model matrix stays in cache.
constexpr int kRowsPerBlock = 1024;

// Fitted values and leverages of each of `fits` for rows 0..count-1 written by fill_row(i, out).
template <typename FillRow>
std::vector<SettingValues> EvaluateRows(int count, int num_columns, const std::vector<const LeastSquaresFit*>& fits,
                                        FillRow fill_row) {
  std::vector<SettingValues> out(fits.size());
  for (SettingValues& v : out) {
    v.predicted.resize(count);
    v.leverage.resize(count);
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(std::min(kRowsPerBlock, count),
                                                                              num_columns);
  for (int start = 0; start < count; start += kRowsPerBlock) {
    const int rows = std::min(kRowsPerBlock, count - start);
    for (int i = 0; i < rows; ++i) fill_row(start + i, block.row(i).data());
    for (size_t f = 0; f < fits.size(); ++f) {
      const LeastSquaresFit& fit = *fits[f];
      const int r = fit.rank();
      const Eigen::MatrixXd xs = block.topRows(rows)(Eigen::all, fit.columns);
      Eigen::Map<const Eigen::VectorXd> beta(fit.beta.data(), r);
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> rinv(
          fit.r_inverse.data(), r, r);
      Eigen::Map<Eigen::VectorXd>(out[f].predicted.data() + start, rows) = xs * beta;
      // h = |R^-T x|^2: the squared row norms of X R^-1.
      const Eigen::MatrixXd u = xs * rinv.triangularView<Eigen::Upper>();
      Eigen::Map<Eigen::VectorXd>(out[f].leverage.data() + start, rows) = u.rowwise().squaredNorm();
    }
  }
  return out;
}

}  // namespace

std::vector<SettingValues> EvaluateLeadingFitsAtSettings(const FitState& state, const LeastSquaresFit& top,
                                                         const std::vector<int>& ranks) {
  const std::vector<SettingStats>& settings = state.settings();
  const int count = static_cast<int>(settings.size());
  std::vector<SettingValues> out(ranks.size());
  for (SettingValues& v : out) {
    v.predicted.assign(count, 0.0);
    v.leverage.assign(count, 0.0);
  }
  const int r = top.rank();
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> rinv(top.r_inverse.data(),
                                                                                              r, r);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(std::min(kRowsPerBlock, count),
                                                                              state.num_columns());
  for (int start = 0; start < count; start += kRowsPerBlock) {
    const int rows = std::min(kRowsPerBlock, count - start);
    for (int i = 0; i < rows; ++i) state.RowInto(settings[start + i].coded, settings[start + i].block, block.row(i).data());
    const Eigen::MatrixXd xs = block.topRows(rows)(Eigen::all, top.columns);
    const Eigen::MatrixXd u = xs * rinv.triangularView<Eigen::Upper>();
    for (int i = 0; i < rows; ++i) {
      if (settings[start + i].count == 0) continue;
      // Running sums over the leading columns give every nested fit at once.
      double h = 0, yhat = 0;
      int j = 0;
      for (size_t f = 0; f < ranks.size(); ++f) {
        for (; j < ranks[f]; ++j) {
          h += u(i, j) * u(i, j);
          yhat += u(i, j) * top.qty[j];
        }
        out[f].leverage[start + i] = h;
        out[f].predicted[start + i] = yhat;
      }
    }
  }
  return out;
}

std::vector<SettingValues> EvaluateAtSettings(const FitState& state, const std::vector<const LeastSquaresFit*>& fits) {
  const std::vector<SettingStats>& settings = state.settings();
  std::vector<SettingValues> out =
      EvaluateRows(static_cast<int>(settings.size()), state.num_columns(), fits,
                   [&](int i, double* row) { state.RowInto(settings[i].coded, settings[i].block, row); });
  for (SettingValues& v : out) {
    for (size_t i = 0; i < settings.size(); ++i) {
      if (settings[i].count == 0) v.predicted[i] = v.leverage[i] = 0.0;
    }
  }
  return out;
}

double Press(const FitState& state, const SettingValues& values) {
  double press = 0;
  for (size_t i = 0; i < values.predicted.size(); ++i) {
    const SettingStats& st = state.settings()[i];
    if (st.count == 0) continue;
    const double one_minus_h = 1.0 - values.leverage[i];
    if (one_minus_h < kUnitLeverageTolerance) return kNaN;
    // Sum over the setting's runs of (y - yhat)^2 = m2 + count * (mean - yhat)^2.
    const double e = st.mean - values.predicted[i];
    press += (st.m2 + st.count * e * e) / (one_minus_h * one_minus_h);
  }
  return press;
}

void FillRunStatistics(const FitState& state, const ModelEvaluation& eval, bool per_run, Analysis* out,
                       const SettingValues* values) {
  const SettingValues sv =
      values != nullptr && !values->leverage.empty() ? *values : EvaluateAtSettings(state, {&eval.full}).front();
  const int n = state.n();
  const int p = eval.full.rank();
  const double mse = eval.mse;

  FitStatistics& fit = out->fit;
  fit.press = Press(state, sv);
  const double ss_adjusted = eval.base.sse;  // corrected total minus the block SS
  fit.pred_r2 = std::isfinite(fit.press) && ss_adjusted > 0 ? 1.0 - fit.press / ss_adjusted : kNaN;
  if (!std::isfinite(fit.press)) {
    out->warnings.push_back("PRESS and predicted R² are undefined: some run has leverage 1 (the model passes "
                            "exactly through it).");
  } else {
    if (fit.pred_r2 < 0) {
      out->warnings.push_back("Predicted R² is negative: the overall mean predicts new runs better than this model.");
    }
    if (std::isfinite(fit.adj_r2) && std::fabs(fit.pred_r2 - fit.adj_r2) > kMaxPredAdjGap) {
      out->warnings.push_back("Predicted R² and adjusted R² differ by more than 0.2: the model may be over-fitted "
                              "or some runs are influential.");
    }
  }

  // Adequate precision: range of the fitted values over the runs against their average prediction SE,
  // sqrt(p MSE / n) with p the number of model parameters, block effects not counted (Design-Expert: this
  // reproduces ChemReact's 78.559478; counting the block column gives 72.73). The fitted values include blocks.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < sv.predicted.size(); ++i) {
    if (state.settings()[i].count == 0) continue;
    lo = std::min(lo, sv.predicted[i]);
    hi = std::max(hi, sv.predicted[i]);
  }
  const int p_model = p - (eval.base.rank - 1);
  fit.adeq_precision = mse > 0 ? (hi - lo) / std::sqrt(p_model * mse / n) : kNaN;
  if (std::isfinite(fit.adeq_precision) && fit.adeq_precision < kMinAdequatePrecision) {
    out->warnings.push_back("Adequate precision is below 4: the signal is too weak against the noise to navigate "
                            "the design space.");
  }

  // Design points and their largest leverage under the block-averaged model (block columns 0, as Predict does);
  // without blocks that is the runs' own leverage.
  out->fitted.design_points = state.DistinctPoints();
  double max_leverage = 0;
  if (state.num_block_columns() == 0) {
    for (size_t i = 0; i < sv.leverage.size(); ++i) max_leverage = std::max(max_leverage, sv.leverage[i]);
  } else {
    const std::vector<std::vector<double>>& points = out->fitted.design_points;
    const int nbc = state.num_block_columns();
    const SettingValues at_points =
        EvaluateRows(static_cast<int>(points.size()), state.num_columns(), {&eval.full}, [&](int i, double* row) {
          state.RowInto(points[i], 0, row);
          for (int j = 1; j <= nbc; ++j) row[j] = 0.0;
        }).front();
    for (double h : at_points.leverage) max_leverage = std::max(max_leverage, h);
  }
  out->fitted.max_design_leverage = max_leverage;

  out->diagnostics.clear();
  if (!per_run) return;
  out->diagnostics.reserve(n);
  const int df_res = eval.df_residual;
  for (const TrialRecord& t : state.trials()) {
    const double h = sv.leverage[t.setting];
    RunDiagnostic d;
    d.run = t.run;
    d.actual = t.y;
    d.predicted = sv.predicted[t.setting];
    d.residual = t.y - d.predicted;
    d.leverage = h;
    const double one_minus_h = 1.0 - h;
    if (one_minus_h < kUnitLeverageTolerance || !(mse > 0)) {
      d.student_internal = d.student_external = d.cooks_distance = d.dffits = kNaN;
    } else {
      d.student_internal = d.residual / std::sqrt(mse * one_minus_h);
      // Deleted variance s_(i)^2 = (SSE - e^2 / (1 - h)) / (df - 1).
      const double s2_deleted =
          df_res > 1 ? (eval.full.sse - d.residual * d.residual / one_minus_h) / (df_res - 1) : kNaN;
      d.student_external = s2_deleted > 0 ? d.residual / std::sqrt(s2_deleted * one_minus_h) : kNaN;
      d.cooks_distance = d.student_internal * d.student_internal * h / (p * one_minus_h);
      d.dffits = d.student_external * std::sqrt(h / one_minus_h);
    }
    out->diagnostics.push_back(d);
  }
}

}  // namespace fieldtune
