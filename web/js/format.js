// Number formatting and plain-language reading of an analysis (significance, warnings). Pure; used by the pages
// and the unit tests. Messages are i18n keys with parameters, translated by the caller.

// Fixed decimals; null/undefined/non-finite -> an em dash.
export function fixed(value, digits) {
  if (value === null || value === undefined || !Number.isFinite(Number(value))) return '—';
  return Number(value).toFixed(digits);
}

// A p-value as Design-Expert prints it: four decimals, "< 0.0001" below that.
export function pValue(p) {
  if (p === null || p === undefined || !Number.isFinite(p)) return '—';
  return p < 0.0001 ? '< 0.0001' : p.toFixed(4);
}

// Short general-purpose number: up to `significant` significant digits, no exponent for everyday values.
export function num(value, significant = 5) {
  if (value === null || value === undefined || !Number.isFinite(Number(value))) return '—';
  const v = Number(value);
  if (v === 0) return '0';
  const magnitude = Math.floor(Math.log10(Math.abs(v)));
  const decimals = Math.min(8, Math.max(0, significant - 1 - magnitude));
  return String(Number(v.toFixed(decimals)));
}

// Decimals for a factor's settings: its resolution `step` when the study has one, else a hundredth of its range
// (omega 2.62..3.39 rad/s -> 3 decimals: 3.236, not 3.23585 on the card and 3.2358 in the table).
export function settingDecimals(factor) {
  const step = Number(factor && factor.step);
  if (step > 0 && Number.isFinite(step)) {
    // The step's own decimal places (0.25 -> 2, 5 -> 0), as the server's rounding (core/setting_step.h) writes them.
    for (let d = 0, scale = 1; d <= 8; d += 1, scale *= 10) {
      if (Math.abs(step * scale - Math.round(step * scale)) <= 1e-6) return d; // as core/setting_step.cc
    }
    return 8;
  }
  const unit = Math.abs(Number(factor.high) - Number(factor.low)) / 100;
  if (!(unit > 0) || !Number.isFinite(unit)) return 4;
  return Math.min(8, Math.max(0, Math.ceil(-Math.log10(unit) - 1e-9)));
}

// One factor setting, the same everywhere in the UI: rounded to the factor's decimals, trailing zeros dropped.
export function settingText(factor, value) {
  if (value === null || value === undefined || !Number.isFinite(Number(value))) return '—';
  const text = String(Number(Number(value).toFixed(settingDecimals(factor))));
  return text === '-0' ? '0' : text;
}

// Significance class of a p-value: 'highly' (< 0.01), 'significant' (< 0.05), 'marginal' (< 0.10), 'not'.
export function significance(p) {
  if (p === null || p === undefined || !Number.isFinite(p)) return null;
  if (p < 0.01) return 'highly';
  if (p < 0.05) return 'significant';
  if (p < 0.1) return 'marginal';
  return 'not';
}

const kAdeqPrecisionMin = 4; // Design-Expert: a signal-to-noise ratio above 4 is desirable
const kPredAdjGap = 0.2; // Design-Expert: predicted and adjusted R² should be within about 0.2

// Plain-language warnings about a fitted analysis: [{key, params}] for i18n.
export function modelWarnings(analysis) {
  const out = [];
  const fit = analysis.fit || {};
  const row = (source) => (analysis.anova || []).find((r) => r.source === source);
  const model = row('model');
  if (model && Number.isFinite(model.p) && model.p >= 0.05) out.push({ key: 'warn.model_not_significant', params: { p: pValue(model.p) } });
  const lof = row('lack_of_fit');
  if (lof && Number.isFinite(lof.p) && lof.p < 0.05) out.push({ key: 'warn.lack_of_fit', params: { p: pValue(lof.p) } });
  if (Number.isFinite(fit.pred_r2) && fit.pred_r2 < 0) {
    out.push({ key: 'warn.pred_r2_negative', params: { value: fixed(fit.pred_r2, 4) } });
  } else if (Number.isFinite(fit.pred_r2) && Number.isFinite(fit.adj_r2) && fit.adj_r2 - fit.pred_r2 > kPredAdjGap) {
    out.push({ key: 'warn.pred_adj_gap', params: { pred: fixed(fit.pred_r2, 4), adj: fixed(fit.adj_r2, 4) } });
  }
  if (fit.press === null && analysis.n > 0) out.push({ key: 'warn.press_undefined', params: {} });
  if (Number.isFinite(fit.adeq_precision) && fit.adeq_precision < kAdeqPrecisionMin) {
    out.push({ key: 'warn.adeq_precision', params: { value: fixed(fit.adeq_precision, 2) } });
  }
  const residual = row('residual');
  if (residual && residual.df === 0) out.push({ key: 'warn.no_residual_df', params: {} });
  if (!row('pure_error')) out.push({ key: 'warn.no_pure_error', params: {} });
  if ((analysis.aliased || []).length) out.push({ key: 'warn.aliased', params: { terms: analysis.aliased.join(', ') } });
  if (analysis.canonical && analysis.canonical.inside_region === false) out.push({ key: 'warn.stationary_outside', params: {} });
  return out;
}

// Number of terms of a full model of `order` over k factors (as core/terms BuildTerms), for "what is missing".
export function termCount(order, k) {
  const pairs = (k * (k - 1)) / 2;
  switch (order) {
    case 'mean':
      return 1;
    case 'linear':
      return 1 + k;
    case '2fi':
      return 1 + k + pairs;
    case 'cubic':
      return 1 + 2 * k + pairs + (k * (k - 1) * (k - 2)) / 6 + k * (k - 1) + k;
    case 'quadratic':
    default:
      return 1 + 2 * k + pairs;
  }
}

// An equation as the server writes it ("+0.100000*theta*lM", "A^2") for reading: squares and cubes as ² and ³,
// coefficients to 5 significant digits without float noise, products with a middle dot.
export function equationText(text) {
  if (!text) return '—';
  return text
    .replace(/\^2/g, '²')
    .replace(/\^3/g, '³')
    .replace(/\d+\.\d+(?:[eE][-+]?\d+)?/g, (m) => num(Number(m), 5))
    .replace(/\s*\*\s*/g, '·');
}
