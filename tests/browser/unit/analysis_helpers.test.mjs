// Pure helpers of the analysis page (the design preview is the server's: tests/api/designs_surface_test.py): the normal
// quantile against R's qnorm, plain-language warnings on the seed fit, term counts, SSE parsing.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { parseSse } from '../../../web/js/events.js';
import { fixed, modelWarnings, pValue, significance, termCount } from '../../../web/js/format.js';
import { normalPlot, predictedVsActual, responseSurface } from '../../../web/js/plots.js';
import { normalPlotPoints, normalQuantile } from '../../../web/js/stats.js';

const kData = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../data');
const kQuantileTolerance = 1e-8; // Acklam's approximation: relative error < 1.15e-9
const kTolerance = 1e-12;

function readCsv(name) {
  const lines = fs.readFileSync(path.join(kData, name), 'utf8').split('\n').filter((l) => l && !l.startsWith('#'));
  const header = lines[0].split(',');
  return lines.slice(1).map((l) => Object.fromEntries(l.split(',').map((v, i) => [header[i], Number(v)])));
}

test('normal quantile matches R qnorm', () => {
  const cases = [
    [0.5, 0],
    [0.975, 1.959963984540054],
    [0.025, -1.959963984540054],
    [0.9, 1.281551565544601],
    [0.001, -3.090232306167813],
    [0.99999, 4.264890793922602],
  ];
  for (const [p, q] of cases) assert.ok(Math.abs(normalQuantile(p) - q) < kQuantileTolerance * Math.max(1, Math.abs(q)), `qnorm(${p}): expected ${q}, actual ${normalQuantile(p)}`);
  const points = normalPlotPoints([3, -1, 2, null, 0]);
  assert.deepEqual(points.map((x) => x.value), [-1, 0, 2, 3]);
  assert.ok(Math.abs(points[0].p - 0.625 / 4.25) < kTolerance, "Blom's position (1 - 3/8) / (n + 1/4)");
  assert.ok(Math.abs(points[1].z + points[2].z) < kTolerance, 'symmetric positions');
});

test('the seed fit gets the negative predicted R² warning and no lack-of-fit warning', () => {
  // Seed notes: model p 0.0146, lack of fit p 0.2492, adjusted R² ≈ 0.733, predicted R² ≈ −0.21.
  const analysis = {
    n: 17,
    anova: [
      { source: 'model', df: 9, p: 0.0146 },
      { source: 'residual', df: 7, p: null },
      { source: 'lack_of_fit', df: 3, p: 0.2492 },
      { source: 'pure_error', df: 4, p: null },
    ],
    fit: { adj_r2: 0.733, pred_r2: -0.21, press: 3700, adeq_precision: 8.1 },
    aliased: [],
    canonical: { inside_region: true },
  };
  assert.deepEqual(modelWarnings(analysis).map((w) => w.key), ['warn.pred_r2_negative']);
  const worse = { ...analysis, anova: [{ source: 'model', df: 9, p: 0.2 }, { source: 'lack_of_fit', df: 3, p: 0.01 }, { source: 'residual', df: 0 }], fit: { adj_r2: 0.9, pred_r2: 0.5, press: null, adeq_precision: 3 } };
  assert.deepEqual(modelWarnings(worse).map((w) => w.key), ['warn.model_not_significant', 'warn.lack_of_fit', 'warn.pred_adj_gap', 'warn.press_undefined', 'warn.adeq_precision', 'warn.no_residual_df', 'warn.no_pure_error']);
});

test('number formats and significance classes as Design-Expert prints them', () => {
  assert.equal(pValue(0.0146), '0.0146');
  assert.equal(pValue(0.00001), '< 0.0001');
  assert.equal(pValue(null), '—');
  assert.equal(fixed(5.8698, 2), '5.87');
  assert.deepEqual([0.0069, 0.0343, 0.0767, 0.2561].map(significance), ['highly', 'significant', 'marginal', 'not']);
});

test('term counts of full models (as core BuildTerms)', () => {
  assert.deepEqual(['mean', 'linear', '2fi', 'quadratic', 'cubic'].map((o) => termCount(o, 3)), [1, 4, 7, 10, 20]);
  assert.equal(termCount('quadratic', 8), 45); // the benchmark's 8-factor quadratic has 45 terms
});

test('server-sent events parse into id, event and data; comments and partial blocks are kept back', () => {
  const { events, rest } = parseSse('id: 3\nevent: model\ndata: {"version":3}\n\n: keep-alive\n\ndata: a\ndata: b\n\nid: 4\nevent: mo');
  assert.deepEqual(events, [
    { event: 'model', data: '{"version":3}', id: '3' },
    { event: 'message', data: 'a\nb', id: '' },
  ]);
  assert.equal(rest, 'id: 4\nevent: mo');
});

test('surface figures: the design points on the slice and the optimum marked; diagnostics traces', () => {
  const factors = [
    { key: 'omega', label: 'ω', unit: 'rad/s', low: 2.62, high: 3.39 },
    { key: 'theta', label: 'θ', unit: '°', low: 140, high: 170 },
    { key: 'lM', label: 'l_M', unit: 'mm', low: 40, high: 58 },
  ];
  const rows = readCsv('tea_bbd_midpoint.csv');
  const points = rows.map((r) => ({ settings: [r.omega, r.theta, r.lM], value: r.success }));
  const grid = { x: [2.62, 3.005, 3.39], y: [140, 155, 170], z: [[1, 2, 3], [4, 40.8, 6], [7, 8, 9]] }; // as GET /surface gives
  const labels = { response: 'success', designPoints: 'design points', optimum: 'optimum', title: 't' };
  const optimum = { settings: [3.39, 140, 40], predicted: 88.7 };
  const common = { grid, factors, i: 0, j: 1, heldCoded: [0, 0, 0], points, optimum, labels };
  const surface = responseSurface({ ...common, kind: 'surface' });
  // Box-Behnken: on the l_M = 49 slice lie the 4 runs of the (ω, θ) pair and the 5 centre points.
  assert.equal(surface.slice.length, 9);
  // The optimum (l_M = 40, coded -1) is not on the l_M = 49 slice: no marker floating there.
  assert.deepEqual(surface.data.map((d) => d.type), ['surface', 'scatter3d']);
  const surfaceLow = responseSurface({ ...common, kind: 'surface', heldCoded: [0, 0, -1] });
  assert.deepEqual(surfaceLow.data.map((d) => d.type), ['surface', 'scatter3d', 'scatter3d']);
  assert.deepEqual(surfaceLow.data[2].z, [88.7], 'on its own slice the optimum is marked');
  const contour = responseSurface({ ...common, kind: 'contour', heldCoded: [0, 0, -1] });
  assert.equal(contour.slice.length, 4, 'l_M = 40: the 4 runs of the pairs with l_M at its low level');
  assert.deepEqual(contour.data.map((d) => d.type), ['contour', 'scatter', 'scatter']);
  assert.equal(contour.data[1].x.length, 4, 'only the design points on the slice are drawn on the contour');
  const centre = responseSurface({ ...common, kind: 'contour' });
  assert.deepEqual(centre.data.map((d) => d.type), ['contour', 'scatter'], 'no optimum marker off its slice');
  assert.equal(centre.data[1].x.length, 9);
  const phone = responseSurface({ ...common, kind: 'contour', compact: true });
  assert.equal(phone.data[0].colorbar.orientation, 'h', 'a phone: the colour bar lies under the contour');
  assert.deepEqual([contour.data[0].x, contour.data[0].y, contour.data[0].z], [grid.x, grid.y, grid.z], 'the grid is drawn as the server gave it');
  assert.deepEqual(surface.data[0].z, grid.z);
  const diagnostics = rows.map((r, n) => ({ run: n + 1, actual: r.success, predicted: r.success - 1, residual: 1, student_external: (n - 8) / 4 }));
  assert.equal(predictedVsActual(diagnostics, {}).data[0].x.length, 17);
  assert.deepEqual(normalPlot(diagnostics, {}).data[0].x, diagnostics.map((d) => d.student_external).sort((a, b) => a - b));
});

test('factor settings: one rounding everywhere, from the step or a hundredth of the range (issue 12)', async () => {
  const { settingDecimals, settingText } = await import('../../../web/js/format.js');
  const omega = { key: 'omega', low: 2.62, high: 3.39 }; // range 0.77: a hundredth is 0.0077 -> 3 decimals
  assert.equal(settingDecimals(omega), 3);
  assert.equal(settingText(omega, 3.23585), '3.236', 'the issue: 3.236, not 3.23585 on the card and 3.2358 below');
  assert.equal(settingText(omega, 3.005), '3.005');
  assert.equal(settingText({ low: 140, high: 170 }, 155.0000001), '155');
  assert.equal(settingText({ low: 40, high: 58 }, 48.99), '49');
  assert.equal(settingText({ low: 2.62, high: 3.39, step: 0.01 }, 3.23585), '3.24', 'a step of 0.01 rad/s');
  // A step's decimals are its own (0.25 has two, though a tenth of it is below 0.1), as the server writes them.
  assert.equal(settingDecimals({ low: 0, high: 10, step: 0.25 }), 2);
  assert.equal(settingText({ low: 0, high: 10, step: 0.25 }, 7.75), '7.75');
  assert.equal(settingDecimals({ low: 140, high: 170, step: 5 }), 0);
  assert.equal(settingText({ low: 140, high: 170, step: 5 }, 152.994), '153');
  assert.equal(settingDecimals({ low: 0, high: 1, step: 0.001 }), 3);
  assert.equal(settingText({ low: -1, high: 1 }, -0.0001), '0');
  assert.equal(settingText(omega, null), '—');
});

test('equations read as the analysis page shows them: no A^2 beside A², no six-decimal noise (issue 12)', async () => {
  const { equationText } = await import('../../../web/js/format.js');
  assert.equal(equationText('y = 40.800000 +6.625000*A -3.125000*B +7.975000*A^2'), 'y = 40.8 +6.625·A -3.125·B +7.975·A²');
  assert.equal(equationText('+0.100000*theta*lM'), '+0.1·theta·lM');
  assert.equal(equationText('+0.0003358999999*omega^2'), '+0.0003359·omega²');
  assert.equal(equationText(''), '—');
});
