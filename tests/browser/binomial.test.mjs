// The Analysis page of a proportion response (issue 15), in Debian's Chromium against the real `fieldtune serve`: the
// seed study posted as successes out of 300 attempts per run (JIA et al., Trans. CSAM 2022, Table 2; successes =
// rate x 3) shows the quasi-binomial analysis of deviance beside the ANOVA with one sentence on which to read, in
// English and 中文, at phone and desktop size, without sideways scroll and with zero critical or serious axe-core
// violations. The LR chi-squared column is checked against R's glm (tests/data/binomial_glm_reference.csv,
// tests/reference_r/binomial_glm.R) at the two decimals it shows.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { api, axeProblems, page, pageWidths, readCsv, requiredEnv, server, setLang, useDashboard } from './harness.mjs';

const kBinary = requiredEnv('FIELDTUNE_BINARY');
const kWeb = requiredEnv('FIELDTUNE_WEB');
const kArtifacts = requiredEnv('FIELDTUNE_ARTIFACTS');
const kData = requiredEnv('FIELDTUNE_TEST_DATA');
const kSizes = { phone: { width: 390, height: 844 }, desktop: { width: 1440, height: 900 } };
const kUiTimeoutMs = 30000; // generous: CI shares two cores with the C++ build and other tests
const kAttempts = 300; // 3 x 100 picks per run (seed README)
const kShownTolerance = 0.005 + 1e-9; // half a unit of the second decimal the table shows
const kFactors = [
  { key: 'omega', unit: 'rad/s', low: 2.62, high: 3.39 },
  { key: 'theta', unit: 'deg', low: 140, high: 170 },
  { key: 'lM', unit: 'mm', low: 40, high: 58 },
];

let studyId;

// R's quasi-binomial drop1 LR chi-squared per term.
function referenceLr() {
  const lines = fs.readFileSync(path.join(kData, 'binomial_glm_reference.csv'), 'utf8').split('\n');
  const out = {};
  for (const line of lines) {
    const [dataset, family, kind, name, value] = line.split(',');
    if (dataset === 'seed' && family === 'quasibinomial' && kind === 'drop_lr_chisq') out[name] = Number(value);
  }
  return out;
}

async function setup() {
  const study = await api('POST', '/studies', {
    name: 'Tea shoot picker, success as counts',
    factors: kFactors,
    responses: [{ key: 'success', unit: '%', goal: 'maximize', kind: 'proportion' }],
    design: { type: 'box_behnken', centre_points: 5 },
  });
  studyId = study.id;
  const rows = readCsv(path.join(kData, 'tea_bbd_midpoint.csv'));
  const used = new Set();
  for (const run of study.runs) {
    const i = rows.findIndex((r, j) => !used.has(j) && kFactors.every((f) => Math.abs(r[f.key] - run.settings[f.key]) < 1e-9));
    used.add(i);
    const successes = Math.round((rows[i].success * kAttempts) / 100);
    await api('POST', `/studies/${studyId}/trials`, { run_id: run.id, responses: { success: { successes, attempts: kAttempts } } });
  }
}

useDashboard({ binary: kBinary, web: kWeb, artifacts: kArtifacts, timeoutMs: kUiTimeoutMs, setup });

test('the analysis of deviance beside the ANOVA, its LR chi-squared as R, one sentence on which to read', async () => {
  await page.setViewportSize(kSizes.desktop);
  await page.goto(`${server.url}/#/s/${studyId}/analysis`);
  await page.waitForSelector('[data-section=deviance] tr[data-source=A]');
  // Beside: both cards in one row at desktop width.
  const [anova, deviance] = await Promise.all(['anova', 'deviance'].map((s) => page.locator(`[data-section=${s}]`).boundingBox()));
  assert.ok(Math.abs(anova.y - deviance.y) < 1 && deviance.x > anova.x + anova.width / 2, `side by side: ${JSON.stringify({ anova, deviance })}`);
  for (const [term, lr] of Object.entries(referenceLr())) {
    const shown = Number(await page.locator(`[data-section=deviance] tr[data-source="${term}"] td[data-col=lr_chisq]`).textContent());
    assert.ok(Math.abs(shown - lr) <= kShownTolerance, `${term}: R ${lr}, shown ${shown}`);
  }
  assert.match(await page.locator('[data-read-which]').textContent(), /^For a success rate read this table/);
  const optimum = await page.locator('[data-section=deviance] [data-stat=optimum] dd').textContent();
  const [rate, low, high] = optimum.match(/[\d.]+/g).map(Number);
  assert.ok(low >= 0 && low <= rate && rate <= high && high <= 100, `rate optimum inside 0..100 %: ${optimum}`);
  await page.screenshot({ path: path.join(kArtifacts, 'analysis-deviance-desktop.png'), fullPage: true });
});

test('phone and desktop, English and 中文: no sideways scroll, axe zero critical/serious', async () => {
  const failures = [];
  for (const [size, viewport] of Object.entries(kSizes)) {
    await page.setViewportSize(viewport);
    for (const lang of ['en', 'zh']) {
      await setLang(page, lang);
      await page.goto(`${server.url}/#/s/${studyId}/analysis`);
      // A fresh load at this size, as a phone opens it: going to the same page only changes the hash, so the page
      // drawn at the previous size (586 px wide at 390 in a clean-clone run) was measured before it redrew.
      await page.reload();
      await page.waitForSelector('[data-section=deviance] tr[data-source=A]');
      await page.waitForSelector('#plot-contour .main-svg');  // the plots are drawn last (as in phone.test.mjs)
      if (lang === 'zh') assert.match(await page.locator('[data-read-which]').textContent(), /成功率请以此表为准/);
      const w = await pageWidths(page);
      if (w.scroll > w.inner) failures.push(`${size} ${lang}: scrollWidth ${w.scroll} > innerWidth ${w.inner}`);
      for (const problem of await axeProblems(page)) failures.push(`${size} ${lang}: axe ${problem}`);
      await page.locator('[data-section=deviance]').screenshot({ path: path.join(kArtifacts, `analysis-deviance-${size}-${lang}.png`) });
    }
  }
  assert.deepEqual(failures, []);
});
