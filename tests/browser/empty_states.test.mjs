// Browser test of the dashboard's empty states against the real `fieldtune serve`: studies with zero trials, one
// trial, every trial excluded, and enough trials for a model that still cannot be fitted (twelve replicates of the
// centre point: 12 runs for 10 terms, all aliased). Each page (run sheet, results, analysis, optimum) must say what is
// missing, with no uncaught error and no console error. Also: a server problem shown in 中文 (adopting a suggestion
// on an archived study). Screenshots go to FIELDTUNE_ARTIFACTS.
import assert from 'node:assert/strict';
import path from 'node:path';
import { test } from 'node:test';
import { api, page, pageErrors, requiredEnv, server, useDashboard } from './harness.mjs';

const kBinary = requiredEnv('FIELDTUNE_BINARY');
const kWeb = requiredEnv('FIELDTUNE_WEB');
const kArtifacts = requiredEnv('FIELDTUNE_ARTIFACTS');
const kPhone = { width: 390, height: 844 };
const kDesktop = { width: 1280, height: 900 };
const kUiTimeoutMs = 30000;
const kQuadraticTerms = 10; // 1 + 3 linear + 3 two-factor + 3 squares for three factors

const kFactors = [
  { key: 'omega', label: 'ω 主动手指角速度', unit: 'rad/s', low: 2.62, high: 3.39 },
  { key: 'theta', label: 'θ 转动角度', unit: '°', low: 140, high: 170 },
  { key: 'lM', label: 'l_M 磁铁距离', unit: 'mm', low: 40, high: 58 },
];
const kResponses = [{ key: 'success', unit: '%', goal: 'maximize', min_value: 0, max_value: 100 }];

// Also every answer of 400 or more, by URL (Chromium logs those as console errors without it).
const failedAnswers = (p, sink) => p.on('response', (response) => {
  if (response.status() >= 400) sink.push(`HTTP ${response.status()} ${response.request().method()} ${new URL(response.url()).pathname}`);
});
async function setup() {
  await page.waitForSelector('[data-empty="studies.empty"]');
  console.error(`before signing in (not checked): ${JSON.stringify(pageErrors.splice(0))}`);
}

useDashboard({ binary: kBinary, web: kWeb, artifacts: kArtifacts, timeoutMs: kUiTimeoutMs, watch: failedAnswers, setup });

async function createStudy(name, design = { type: 'box_behnken', centre_points: 3 }) {
  return api('POST', '/studies', { name, factors: kFactors, responses: kResponses, design });
}

async function visit(id, pageName) {
  await page.goto(`${server.url}/#/s/${id}/${pageName}`);
  await page.waitForSelector(`main[data-page=${pageName}] > *`);
}

async function noErrorBox(what) {
  assert.equal(await page.locator('main .notice.error').count(), 0, `${what}: no error box`);
}

// Text of the empty state `key` (waits for it).
async function emptyText(key) {
  const el = page.locator(`[data-empty="${key}"]`);
  await el.waitFor();
  return (await el.textContent()).replace(/\s+/g, ' ');
}

async function screenshot(name) {
  await page.screenshot({ path: path.join(kArtifacts, name), fullPage: true });
}

// The optimum page with no model: "No optimum yet" naming the response, and the suggestions section drawn.
async function checkOptimum(what) {
  assert.match(await emptyText('optimum.none'), /No optimum yet\..*cannot be fitted yet \(success\)/, what);
  await page.waitForSelector('[data-section=suggestions] h2');
  await noErrorBox(what);
}

test('zero trials: every page says there are no results yet', async () => {
  await page.setViewportSize(kDesktop);
  const study = await createStudy('Zero trials');
  await visit(study.id, 'run');
  await page.waitForSelector('p.progress[data-done="0"][data-total="15"]');
  await page.waitForSelector('.next-run [name=value-success]'); // the first planned run is ready to be entered
  await noErrorBox('run sheet');
  await visit(study.id, 'results');
  assert.match(await emptyText('results.empty'), /No trials yet\..*run sheet, or import a CSV/);
  await visit(study.id, 'analysis');
  assert.match(await emptyText('analysis.no_trials'), /No results yet.*at least 10 trials/);
  await screenshot('empty-zero-trials-analysis-desktop.png');
  await visit(study.id, 'optimum');
  await checkOptimum('optimum, zero trials');
  // Suggest lists the design's runs to do first.
  await page.waitForSelector('[data-section=suggestions] li[data-reason=planned]');
});

test('one trial: the analysis says how many trials the model has and needs', async () => {
  const study = await createStudy('One trial');
  await api('POST', `/studies/${study.id}/trials`, { run_id: study.runs[0].id, responses: { success: 50 }, client_id: 'one-1' });
  await visit(study.id, 'run');
  await page.waitForSelector('p.progress[data-done="1"]');
  await page.waitForSelector(`.runs-table tr[data-run-id="${study.runs[0].id}"][data-status=done]`);
  await visit(study.id, 'results');
  await page.waitForSelector('tbody tr[data-trial-id]');
  assert.equal(await page.locator('tbody tr[data-trial-id]').count(), 1);
  await visit(study.id, 'analysis');
  assert.match(await emptyText('analysis.not_estimable'), /cannot be fitted yet.*1 trials in the model; the quadratic model has 10 terms/);
  await screenshot('empty-one-trial-analysis-desktop.png');
  await visit(study.id, 'optimum');
  await checkOptimum('optimum, one trial');
});

test('all trials excluded: results, analysis and run sheet say so', async () => {
  const study = await createStudy('All excluded');
  for (const [i, run] of study.runs.slice(0, 2).entries()) {
    const trial = await api('POST', `/studies/${study.id}/trials`, { run_id: run.id, responses: { success: 40 + i }, client_id: `ex-${i}` });
    await api('POST', `/studies/${study.id}/trials/${trial.id}:exclude`, { reason: 'wet shoots' });
  }
  await visit(study.id, 'results');
  await page.waitForSelector('text=Every trial is excluded');
  await visit(study.id, 'analysis');
  assert.match(await emptyText('analysis.all_excluded'), /All 2 trials are excluded\..*Include trials again on Results \(it needs at least 10\)/);
  await visit(study.id, 'optimum');
  await checkOptimum('optimum, all excluded');
  await page.setViewportSize(kPhone);
  await visit(study.id, 'run');
  await page.waitForSelector('.runs-table tr[data-status=excluded]');
  assert.equal(await page.locator('.runs-table tr[data-status=excluded]').count(), 2);
  assert.match(await page.locator('[data-excluded-runs="2"]').textContent(), /2 runs have only excluded results/);
  await page.waitForSelector('.next-run [name=value-success]');
  await noErrorBox('run sheet, all excluded');
  await screenshot('empty-all-excluded-run-sheet-phone.png');
  await page.setViewportSize(kDesktop);
});

test('enough trials but a model that cannot be fitted (12 centre replicates): each page says what is missing', async () => {
  const study = await createStudy('Centre only');
  const centre = study.runs.find((r) => Object.values(r.coded).every((c) => Math.abs(c) < 1e-9));
  const n = kQuadraticTerms + 2;
  for (let i = 0; i < n; i += 1) {
    await api('POST', `/studies/${study.id}/trials`, { run_id: centre.id, responses: { success: 40 + (i % 5) }, client_id: `c-${i}` });
  }
  const model = await api('GET', `/studies/${study.id}/model`);
  assert.equal(model.estimable, false, 'the server cannot fit a quadratic from one setting');
  assert.equal(model.n, n);
  await visit(study.id, 'analysis');
  const text = await emptyText('analysis.not_estimable');
  assert.match(text, new RegExp(`The model cannot be fitted yet\\..*${n} trials in the model; the quadratic model has 10 terms`));
  assert.ok(text.includes(model.detail), `the server's reason is shown: '${model.detail}'`);
  await screenshot('empty-not-estimable-analysis-desktop.png');
  await visit(study.id, 'results');
  await page.waitForSelector('tbody tr[data-trial-id]');
  assert.equal(await page.locator('tbody tr[data-trial-id]').count(), n);
  await visit(study.id, 'optimum');
  await checkOptimum('optimum, not estimable');
  await screenshot('empty-not-estimable-optimum-desktop.png');
  await visit(study.id, 'run');
  await page.waitForSelector(`.runs-table tr[data-run-id="${centre.id}"][data-status=done]`);
  await noErrorBox('run sheet, not estimable');
  // 中文: the same state in Chinese.
  await visit(study.id, 'analysis');
  await page.selectOption('#lang', 'zh');
  assert.match(await emptyText('analysis.not_estimable'), /模型暂时无法拟合。.*当前 12 条记录参与建模；二次模型有 10 项/);
  await page.selectOption('#lang', 'en');
  await page.waitForSelector('#nav a[data-nav=run]:has-text("Run sheet")');
});

test('a server problem in 中文: adopting a suggestion on an archived study shows the conflict in Chinese', async () => {
  // One design run, done: the model cannot be estimated, so Suggest offers augmentation points (not planned runs).
  const study = await createStudy('Archived', { type: 'custom', runs: [{ omega: 3.0, theta: 155, lM: 49 }] });
  await api('POST', `/studies/${study.id}/trials`, { run_id: study.runs[0].id, responses: { success: 50 }, client_id: 'arch-1' });
  await visit(study.id, 'optimum');
  const suggestion = page.locator('[data-section=suggestions] li[data-reason=augment]').first();
  await suggestion.waitFor();
  await api('PATCH', `/studies/${study.id}`, { archived: true });
  await page.selectOption('#lang', 'zh');
  await page.locator('[data-section=suggestions] li[data-reason=augment] button[name=use-suggestion]').first().click();
  const box = page.locator('[data-section=suggestions] .notice.error[data-problem="urn:fieldtune:problem:conflict"]');
  await box.waitFor();
  const text = await box.textContent();
  assert.match(text, /当前状态下无法完成（方案可能已归档）。/);
  assert.match(text, /is archived/, "the server's English detail stays beside it");
  const explained = await page.locator('[data-section=suggestions] li[data-reason=augment] p.muted').first();
  assert.match(await explained.textContent(), /D-最优/, 'the suggestion is explained in Chinese');
  assert.match(await explained.getAttribute('title'), /D-optimal point/, "the server's sentence is its tooltip");
  await screenshot('problem-zh-archived-optimum-desktop.png');
  assert.equal((await api('GET', `/studies/${study.id}/runs`)).runs.length, 1, 'nothing was added');
  assert.equal(JSON.parse(await page.evaluate(() => localStorage.getItem('fieldtune.queue.v1') || '[]')).length, 0, 'not left in the queue');
  await page.selectOption('#lang', 'en');
  // The 409 is the answer this test provokes; nothing else may fail.
  assert.deepEqual(pageErrors.splice(0), [`HTTP 409 POST /api/v1/studies/${study.id}/runs`]);
});
