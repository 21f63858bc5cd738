// Browser tests of the dashboard against the real `fieldtune serve`: create the seed study in the UI, enter its 17
// results through the run-sheet form on a phone-sized page, read the paper's ANOVA and R² on the analysis page,
// see a new result arrive live, enter a result offline and find it stored exactly once, switch to 中文, and open
// every page in the empty states. Screenshots go to FIELDTUNE_ARTIFACTS.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { api, browser, page, readCsv, requiredEnv, server, useDashboard } from './harness.mjs';

const kBinary = requiredEnv('FIELDTUNE_BINARY');
const kWeb = requiredEnv('FIELDTUNE_WEB');
const kArtifacts = requiredEnv('FIELDTUNE_ARTIFACTS');
const kData = requiredEnv('FIELDTUNE_TEST_DATA');
const kPhone = { width: 390, height: 844 };
const kDesktop = { width: 1280, height: 900 };
const kUiTimeoutMs = 30000; // generous: CI shares two cores with the C++ build and other tests

// Seed paper (JIA et al. 2022, Trans. CSAM 53(5) 86-92), Table 3 as restated in the seed notes: printed F and p.
const kPaperAnova = {
  model: { ss: '2698.45', df: '9', f: '5.87', p: '0.0146' },
  A: { f: '6.87', p: '0.0343' },
  B: { f: '1.53', p: '0.2561' },
  C: { f: '6.12', p: '0.0426' },
  AB: { f: '6.70', p: '0.0360' },
  AC: { f: '2.82', p: '0.1370' },
  BC: { f: '14.27', p: '0.0069' },
  'A^2': { f: '5.24', p: '0.0558' },
  'B^2': { f: '3.46', p: '0.1054' },
  'C^2': { f: '4.30', p: '0.0767' },
  residual: { ss: '357.55', df: '7' },
  lack_of_fit: { ss: '216.75', df: '3', f: '2.05', p: '0.2492' },
  pure_error: { ss: '140.80', df: '4' },
  total: { ss: '3056.00', df: '16' },
};
const kPaperR2 = 0.883; // printed to 3 decimals

// |shown - printed| within half a unit of the printed figure's last digit.
function assertPrinted(shown, printed, what) {
  const decimals = (printed.split('.')[1] || '').length;
  const tolerance = 0.5 * 10 ** -decimals + 1e-9;
  const value = Number(String(shown).trim());
  assert.ok(Math.abs(value - Number(printed)) <= tolerance, `${what}: paper ${printed}, dashboard shows '${shown}' (tolerance ${tolerance})`);
}

const kFactors = [
  { key: 'omega', label: 'ω 主动手指角速度', unit: 'rad/s', low: '2.62', high: '3.39', step: '0.005' },
  { key: 'theta', label: 'θ 转动角度', unit: '°', low: '140', high: '170', step: '' },
  { key: 'lM', label: 'l_M 磁铁距离', unit: 'mm', low: '40', high: '58', step: '' },
];
const coded = (f, x) => (x - (Number(f.low) + Number(f.high)) / 2) / ((Number(f.high) - Number(f.low)) / 2);
const settingKey = (values) => values.map((v, i) => Math.round(coded(kFactors[i], v))).join(',');

// FIELDTUNE_BROWSER_DEBUG=1: the page's console on stderr.
const debugConsole = (p) => {
  if (process.env.FIELDTUNE_BROWSER_DEBUG) p.on('console', (m) => console.error(`console ${m.type()}: ${m.text()}`));
};
useDashboard({ binary: kBinary, web: kWeb, artifacts: kArtifacts, timeoutMs: kUiTimeoutMs, watch: debugConsole });
let studyId;

test('the dashboard and its pinned Plotly build are served by fieldtune serve', async () => {
  const plotly = await fetch(`${server.url}/node_modules/plotly.js-dist-min/plotly.min.js`);
  assert.equal(plotly.status, 200, 'plotly.min.js is reachable (npm ci in web/)');
  await page.waitForSelector('[data-empty="studies.empty"]');
  assert.equal(await page.evaluate(() => typeof window.Plotly), 'undefined', 'Plotly is loaded by the analysis page only');
});

test('create the seed study in the UI: 3 factors, success maximised, Box-Behnken with 5 centre points', async () => {
  const form = page.locator('form[name=create-study]');
  await form.locator('input[name=name]').fill('Tea picker BBD');
  await form.locator('button[name=add-factor]').click();
  await form.locator('button[name=add-factor]').click();
  const rows = form.locator('[data-row=factor]');
  for (let i = 0; i < kFactors.length; i += 1) {
    for (const name of ['key', 'label', 'unit', 'low', 'high', 'step']) await rows.nth(i).locator(`[name=${name}]`).fill(kFactors[i][name]);
  }
  const response = form.locator('[data-row=response]').first();
  await response.locator('[name=key]').fill('success');
  await response.locator('[name=label]').fill('success rate');
  await response.locator('[name=unit]').fill('%');
  await response.locator('[name=goal]').selectOption('maximize');
  await response.locator('[name=min_value]').fill('0');
  await response.locator('[name=max_value]').fill('100');
  // The space-filling start: its points field and the sentence on when to pick it show only for it, and its preview
  // is the server's 12 Latin runs and the centre.
  await form.locator('[name=design-type]').selectOption('maximin_latin_hypercube');
  await form.locator('[data-hint=latin]').waitFor();
  assert.equal(await form.locator('[name=points]').inputValue(), '12');
  await form.locator('[name=centre-points]').fill('1');
  await form.locator('button[name=preview]').click();
  await form.locator('.preview tbody tr').nth(12).waitFor();
  const latinFactors = kFactors.map(({ step, ...f }) => ({ ...f, low: Number(f.low), high: Number(f.high), ...(step ? { step: Number(step) } : {}) }));
  const latin = await api('POST', '/designs:preview', { factors: latinFactors, design: { type: 'maximin_latin_hypercube', points: 12, centre_points: 1 } });
  assert.equal(latin.n, 13);
  assert.equal(await form.locator('.preview tbody tr').count(), latin.n, 'preview: 12 Latin runs + 1 centre point');
  await form.locator('[name=design-type]').selectOption('box_behnken');
  assert.equal(await form.locator('[data-hint=latin]').isVisible(), false, 'the Latin hint only for the Latin design');
  await form.locator('[name=centre-points]').fill('5');
  await form.locator('button[name=preview]').click();
  await form.locator('.preview tbody tr').nth(16).waitFor();
  assert.equal(await form.locator('.preview tbody tr').count(), 17, 'preview: 12 edge runs + 5 centre points');
  // The preview is the server's (POST /designs:preview), cell for cell as the page formats settings: omega with its
  // step's 3 decimals (3.005), the others with a hundredth of their range (0 decimals: 155, 49).
  const factors = kFactors.map(({ step, ...f }) => ({ ...f, low: Number(f.low), high: Number(f.high), ...(step ? { step: Number(step) } : {}) }));
  const expected = await api('POST', '/designs:preview', { factors, design: { type: 'box_behnken', centre_points: 5 } });
  const shown = await form.locator('.preview tbody tr').evaluateAll((rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const kDecimals = { omega: 3, theta: 0, lM: 0 };
  assert.deepEqual(shown, expected.runs.map((r) => [String(r.std_order), String(r.run_order), ...kFactors.map((f) => String(Number(r.settings[f.key].toFixed(kDecimals[f.key]))))]));
  assert.ok(shown.some((cells) => cells[2] === '3.005'), 'the centre at 3.005 rad/s, a multiple of the 0.005 step');
  // Offline the preview says it is unavailable instead of guessing.
  await browser.context.setOffline(true);
  await form.locator('[name=centre-points]').fill('4');
  await form.locator('[data-preview=offline]').waitFor();
  await browser.context.setOffline(false);
  await form.locator('[name=centre-points]').fill('5');
  await form.locator('[data-preview=runs] tbody tr').nth(16).waitFor();
  await page.screenshot({ path: path.join(kArtifacts, 'studies-create-desktop.png'), fullPage: true });
  await form.locator('button[name=create]').click();
  await page.waitForURL(/#\/s\/\d+\/run$/);
  studyId = Number(/#\/s\/(\d+)\//.exec(page.url())[1]);
  const study = await api('GET', `/studies/${studyId}`);
  assert.deepEqual(study.factors.map((f) => [f.key, f.label, f.unit, f.low, f.high, f.step]), kFactors.map((f) => [f.key, f.label, f.unit, Number(f.low), Number(f.high), f.step ? Number(f.step) : null]));
  assert.equal(study.design.type, 'box_behnken');
  assert.equal(study.design.centre_points, 5);
  const runs = (await api('GET', `/studies/${studyId}/runs`)).runs;
  assert.equal(runs.length, 17);
});

test('enter the 17 results through the run-sheet form on a phone-sized page', async () => {
  await page.setViewportSize(kPhone);
  const rows = readCsv(path.join(kData, 'tea_bbd_midpoint.csv'));
  const byKey = new Map();
  for (const row of rows) {
    const key = settingKey([row.omega, row.theta, row.lM]);
    if (!byKey.has(key)) byKey.set(key, []);
    byKey.get(key).push(row.success);
  }
  const plotlyRequests = [];
  const onRequest = (request) => {
    if (request.url().includes('plotly')) plotlyRequests.push(request.url());
  };
  page.on('request', onRequest);
  for (let i = 0; i < 17; i += 1) {
    await page.waitForSelector(`p.progress[data-done="${i}"]`);
    const card = page.locator('.next-run');
    const values = [];
    for (const f of kFactors) values.push(Number(await card.locator(`[data-factor="${f.key}"]`).getAttribute('data-value')));
    const queue = byKey.get(settingKey(values));
    assert.ok(queue && queue.length, `run ${i + 1}: settings ${values} are a design point of Table 2`);
    const value = queue.shift();
    if (i === 16) {
      await page.evaluate(() => window.scrollTo(0, 0));
      await page.screenshot({ path: path.join(kArtifacts, 'run-sheet-phone.png') });
    }
    await card.locator('[name=value-success]').fill(String(value));
    await card.locator('[name=operator]').fill('Li Hua');
    await card.locator('button[name=submit-result]').click();
    // A paper value outside the partial model's prediction interval is asked about first (issue 12): save it.
    await page.waitForSelector(`p.progress[data-done="${i + 1}"], [data-state=unusual]`).catch(() => null);
    if (await page.locator('[data-state=unusual]').count()) await page.locator('[data-state=unusual] button[name=save-anyway]').click();
    await page.waitForSelector(`p.progress[data-done="${i + 1}"]`).catch(async (error) => {
      throw new Error(`${error.message}\npage shows:\n${await page.locator('main').innerText()}`);
    });
  }
  await page.waitForSelector('[data-empty="run.all_done"]');
  page.off('request', onRequest);
  assert.deepEqual(plotlyRequests, [], 'the phone run sheet does not download the 4.8 MB Plotly build');
  assert.equal(await page.locator('.runs-table tr[data-status=done]').count(), 17);
  const trials = (await api('GET', `/studies/${studyId}/trials`)).trials;
  assert.equal(trials.length, 17);
  assert.ok(trials.every((t) => t.operator === 'Li Hua' && t.client_id), 'operator and client_id stored');
});

test("the analysis page shows the paper's ANOVA (model F 5.87, p 0.0146) and R² 0.883", async () => {
  await page.setViewportSize(kDesktop);
  await page.goto(`${server.url}/#/s/${studyId}/analysis`);
  await page.waitForSelector('[data-section=anova] tr[data-source=model]');
  for (const [source, expected] of Object.entries(kPaperAnova)) {
    const row = page.locator(`[data-section=anova] tr[data-source="${source}"]`);
    for (const [col, printed] of Object.entries(expected)) {
      assertPrinted(await row.locator(`td[data-col=${col}]`).textContent(), printed, `${source} ${col}`);
    }
  }
  assertPrinted(await page.locator('[data-stat=r2] dd').textContent(), String(kPaperR2), 'R²');
  assert.ok(Number(await page.locator('[data-stat=pred_r2] dd').textContent()) < 0, 'predicted R² is negative (seed notes: about -0.21)');
  await page.waitForSelector('[data-warning="warn.pred_r2_negative"]');
  assert.equal(await page.locator('[data-section=canonical] [data-nature]').getAttribute('data-nature'), 'saddle');
  // Contribution rates: paper A 2.41, B 1.94, C 2.39 (printed truncated, so one unit of the last digit), ω > l_M > θ.
  const contribution = page.locator('[data-section=contribution] tbody tr');
  assert.deepEqual(await contribution.evaluateAll((rows) => rows.map((r) => r.dataset.factor)), ['omega', 'lM', 'theta']);
  const kTruncatedPrintTolerance = 0.01 + 1e-9; // one unit of the last printed digit (and float slack)
  for (const [factor, printed] of [['omega', 2.41], ['theta', 1.94], ['lM', 2.39]]) {
    const shown = Number(await page.locator(`[data-section=contribution] tr[data-factor="${factor}"] td.num`).textContent());
    assert.ok(Math.abs(shown - printed) <= kTruncatedPrintTolerance, `contribution ${factor}: paper ${printed}, shown ${shown}`);
  }
  assert.match(await page.locator('[data-section=contribution]').textContent(), /ω 主动手指角速度 > l_M 磁铁距离 > θ 转动角度/);
  // The tables are drawn first (issue 12); Plotly follows for the plots.
  await page.waitForFunction(() => typeof window.Plotly === 'object');
  await page.waitForSelector('#plot-contour .main-svg');
  await page.waitForSelector('#plot-surface .main-svg');
  await page.waitForSelector('#plot-normal .main-svg');
  // The contour and 3D surface draw GET /surface's grid (the server's prediction), number for number.
  const surface = await api('GET', `/studies/${studyId}/surface?response=success&x=omega&y=theta&fixed=lM:0&n=41`);
  const drawn = await page.evaluate(() => ['plot-contour', 'plot-surface'].map((id) => {
    const trace = document.getElementById(id).data[0];
    return { x: Array.from(trace.x), y: Array.from(trace.y), z: trace.z.map((row) => Array.from(row)) };
  }));
  for (const plot of drawn) assert.deepEqual(plot, { x: surface.x.actual, y: surface.y.actual, z: surface.z });
  await page.screenshot({ path: path.join(kArtifacts, 'analysis-desktop.png'), fullPage: true });
});

test('a result posted elsewhere reaches the open analysis page through server-sent events, without reload', async () => {
  const before = Number(await page.locator('[data-model-version]').getAttribute('data-model-version'));
  await page.evaluate(() => {
    window.__sameDocument = true;
  });
  const runs = (await api('GET', `/studies/${studyId}/runs`)).runs;
  const centre = runs.find((r) => Object.values(r.coded).every((c) => Math.abs(c) < 1e-9));
  await api('POST', `/studies/${studyId}/trials`, { run_id: centre.id, responses: { success: 41 }, operator: 'API', client_id: 'live-update-check' });
  await page.waitForFunction((v) => Number(document.querySelector('[data-model-version]').dataset.modelVersion) > v, before);
  assert.equal(await page.evaluate(() => window.__sameDocument), true, 'the page was not reloaded');
  assert.equal(await page.locator('[data-section=anova] tr[data-source=total] td[data-col=df]').textContent(), '17');
});

test('offline: a result entered without network is queued with its client_id and stored exactly once', async () => {
  await page.setViewportSize(kPhone);
  await page.goto(`${server.url}/#/s/${studyId}/run`);
  await page.waitForSelector('[data-empty="run.all_done"]');
  await page.locator('.runs-table tr[data-status=done]').first().click(); // repeat run 1
  await page.waitForSelector('.next-run [name=value-success]');
  await browser.context.setOffline(true);
  await page.waitForSelector('#net-state.offline');
  await page.locator('.next-run [name=mode-success]').selectOption('count'); // successes out of attempts
  await page.locator('.next-run [name=successes-success]').fill('57');
  await page.locator('.next-run [name=attempts-success]').fill('100');
  await page.locator('.next-run button[name=submit-result]').click();
  await page.waitForSelector('[data-state=queued]');
  await page.waitForSelector('[data-section=queue][data-count="1"]');
  const clientId = await page.locator('[data-section=queue] li[data-client-id]').getAttribute('data-client-id');
  assert.match(clientId, /^[0-9a-f-]{36}$/);
  assert.equal(JSON.parse(await page.evaluate(() => localStorage.getItem('fieldtune.queue.v1'))).length, 1, 'kept in localStorage');
  await page.locator('[data-section=queue]').scrollIntoViewIfNeeded();
  await page.screenshot({ path: path.join(kArtifacts, 'run-sheet-offline-phone.png') });
  // Reload without network: the service worker serves the page, the run sheet comes from this phone's copy,
  // and the queued result is still there.
  await page.reload();
  await page.waitForSelector('[data-section=queue][data-count="1"]');
  await page.waitForSelector('[data-cached=true]'); // the last good copy, with its age (issue 12)
  assert.equal(await page.locator(`[data-section=queue] li[data-client-id="${clientId}"]`).count(), 1);
  await browser.context.setOffline(false);
  await page.waitForSelector('[data-section=queue][data-count="0"]');
  await page.waitForSelector('[data-state=saved]');
  const trials = (await api('GET', `/studies/${studyId}/trials`)).trials;
  assert.equal(trials.filter((t) => t.client_id === clientId).length, 1, 'stored exactly once');
  assert.equal(trials.length, 19);
  assert.deepEqual(trials.find((t) => t.client_id === clientId).responses.success, { successes: 57, attempts: 100, value: 57 });
});

test('中文: labels and messages switch, factor labels stay as typed', async () => {
  await page.setViewportSize(kDesktop);
  await page.goto(`${server.url}/#/s/${studyId}/analysis`);
  await page.selectOption('#lang', 'zh');
  await page.waitForSelector('[data-section=anova] tr[data-source=model]');
  assert.equal((await page.locator('#nav a[data-nav=run]').textContent()).trim(), '试验记录表');
  assert.equal((await page.locator('[data-section=anova] h2').textContent()).trim(), '方差分析（III 型偏平方和）');
  assert.equal((await page.locator('[data-section=anova] tr[data-source=model] td').first().textContent()).trim(), '模型');
  assert.equal((await page.locator('[data-section=anova] tr[data-source=lack_of_fit] td').first().textContent()).trim(), '失拟项');
  assert.match(await page.locator('[data-warning="warn.pred_r2_negative"]').textContent(), /预测 R² 为负/);
  assert.match(await page.locator('[data-section=canonical]').textContent(), /鞍点/);
  assert.match(await page.locator('[data-section=canonical]').textContent(), /ω 主动手指角速度 \(rad\/s\)/);
  assert.equal(await page.evaluate(() => document.documentElement.lang), 'zh-CN');
  await page.screenshot({ path: path.join(kArtifacts, 'analysis-desktop-zh.png') });
  await page.selectOption('#lang', 'en');
  await page.waitForSelector('#nav a[data-nav=run]:has-text("Run sheet")');
});

test('results: sort, filter, correct a value (If-Match), CSV export and import', async () => {
  await page.setViewportSize(kDesktop);
  await page.goto(`${server.url}/#/s/${studyId}/results`);
  await page.waitForSelector('tr[data-trial-id]');
  assert.equal(await page.locator('tbody tr[data-trial-id]').count(), 19);
  await page.locator('th[data-sort="r:success"]').click();
  const firstSuccess = () => page.locator('tbody tr[data-trial-id] td[data-col="r:success"]').first().textContent();
  assert.equal(await firstSuccess(), '30', 'ascending: the lowest result (30 %) first');
  await page.locator('th[data-sort="r:success"]').click();
  assert.equal(await firstSuccess(), '74', 'descending: the best result (74 %) first');
  await page.fill('input[name=filter]', 'API');
  assert.equal(await page.locator('tbody tr[data-trial-id]').count(), 1, 'filter by operator');
  await page.fill('input[name=filter]', '');

  const liveTrial = (await api('GET', `/studies/${studyId}/trials`)).trials.find((t) => t.client_id === 'live-update-check');
  const row = page.locator(`tr[data-trial-id="${liveTrial.id}"]`);
  await row.locator('button[name=correct]').click();
  await page.fill('form[name=correct-form] [name=correct-success]', '42');
  await page.fill('form[name=correct-form] [name=reason]', 'typo: 42 not 41');
  await page.locator('form[name=correct-form] button[name=confirm-correct]').click();
  await page.waitForSelector('form[name=correct-form]', { state: 'detached' });
  const corrected = (await api('GET', `/studies/${studyId}/trials`)).trials.find((t) => t.id === liveTrial.id || t.client_id === 'live-update-check');
  assert.equal(corrected.responses.success, 42);
  assert.equal(corrected.version, liveTrial.version + 1);
  assert.equal(corrected.correction_reason, 'typo: 42 not 41');

  const counted = (await api('GET', `/studies/${studyId}/trials`)).trials.find((t) => typeof t.responses.success === 'object');
  await page.locator(`tr[data-trial-id="${counted.id}"] button[name=correct]`).click();
  await page.fill('form[name=correct-form] [name=correct-success-successes]', '58');
  await page.fill('form[name=correct-form] [name=reason]', 'recount');
  await page.locator('form[name=correct-form] button[name=confirm-correct]').click();
  await page.waitForSelector('form[name=correct-form]', { state: 'detached' });
  const recounted = (await api('GET', `/studies/${studyId}/trials`)).trials.find((t) => t.id === counted.id);
  assert.deepEqual(recounted.responses.success, { successes: 58, attempts: 100, value: 58 }, 'a count is corrected as a count');

  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('button[name=export]').click()]);
  // Issue 12: named after the study (Content-Disposition filename*), a BOM, labels and units above the keys.
  assert.equal(download.suggestedFilename(), 'Tea picker BBD.csv');
  const bytes = fs.readFileSync(await download.path());
  assert.deepEqual([...bytes.subarray(0, 3)], [0xef, 0xbb, 0xbf], 'a UTF-8 BOM for Excel');
  const lines = bytes.toString('utf8').replace(/^\uFEFF/, '').trim().split('\r\n');
  assert.match(lines[0], /^# label,.*ω 主动手指角速度/);
  assert.match(lines[1], /^# unit,.*rad\/s/);
  assert.match(lines[2], /^trial_id,.*omega/);
  assert.equal(lines.filter((l) => !l.startsWith('#')).length, 1 + 19, 'header + 19 trials');

  const file = path.join(kArtifacts, 'import-one-row.csv');
  fs.writeFileSync(file, 'omega,theta,lM,success,operator\n3.005,155,49,44,import\n');
  await page.setInputFiles('input[name=import-file]', file);
  await page.locator('button[name=import]').click();
  await page.waitForSelector('[data-imported="1"]');
  assert.equal((await api('GET', `/studies/${studyId}/trials`)).trials.length, 20);
  fs.writeFileSync(file, 'omega,theta,lM,success\n3.005,155,49,not-a-number\n');
  await page.setInputFiles('input[name=import-file]', file);
  await page.locator('button[name=import]').click();
  await page.waitForSelector('table.import-errors tbody tr');
  assert.equal((await api('GET', `/studies/${studyId}/trials`)).trials.length, 20, 'a bad CSV imports nothing');
});

test('optimum and next runs: the recommendation headlined, the model optimum below with CI/PI and flags; one click puts a suggestion on the run sheet', async () => {
  await page.goto(`${server.url}/#/s/${studyId}/optimum`);
  // One headline answer, the first section: GET /optimum's `recommended`, the same object GET /suggestions gives.
  const recommended = page.locator('[data-section=recommended] .optimum.recommended');
  await recommended.waitFor();
  const served = await api('GET', `/studies/${studyId}/optimum`);
  const fromSuggestions = (await api('GET', `/studies/${studyId}/suggestions?count=1`)).recommended;
  assert.deepEqual(served.recommended, fromSuggestions, '/optimum and /suggestions recommend the same setting');
  assert.equal(Number(await recommended.locator('[data-predicted]').getAttribute('data-predicted')), served.recommended.predicted);
  for (const f of kFactors) {
    const shown = await recommended.locator(`tr[data-factor="${f.key}"] td`).textContent();
    assert.ok(Math.abs(Number(shown) - served.recommended.settings.actual[f.key]) < 0.01, `${f.key}: ${shown}`);
  }
  const sections = await page.$$eval('main section.card[data-section]', (els) => els.map((e) => e.dataset.section));
  assert.equal(sections[0], 'recommended', `the recommendation comes first (${sections.join(', ')})`);
  assert.ok(served.recommended.pi[1] <= 100 && served.recommended.pi[0] >= 0, 'its interval stays within 0..100 %');
  const optimum = page.locator('[data-section=optimum] .optimum[data-response=success]');
  await optimum.waitFor();
  const predicted = Number(await optimum.locator('[data-predicted]').getAttribute('data-predicted'));
  const model = served.model_optima[0];
  assert.equal(predicted, model.predicted, 'the page shows what the server computed');
  assert.match(await optimum.textContent(), /95 % PI/);
  for (const [flag, on] of Object.entries(model.flags)) {
    assert.equal(await optimum.locator(`[data-flag="${flag}"]`).count(), on ? 1 : 0, `flag ${flag}`);
  }
  await page.waitForSelector('[data-section=suggestions] li[data-reason]');
  await page.screenshot({ path: path.join(kArtifacts, 'optimum-desktop.png'), fullPage: true });
  const suggestion = page.locator('[data-section=suggestions] li[data-reason]').first();
  const reason = await suggestion.getAttribute('data-reason');
  assert.notEqual(reason, 'planned', 'every design run is done, so the first suggestion is a new point');
  const runsBefore = (await api('GET', `/studies/${studyId}/runs`)).runs;
  await suggestion.locator('button[name=use-suggestion]').click();
  await page.waitForURL(/#\/s\/\d+\/run$/);
  await page.waitForSelector('.next-run [name=value-success]');
  // The click added a run to the plan on the server: the next run order, pending, shown on the sheet.
  const runsAfter = (await api('GET', `/studies/${studyId}/runs`)).runs;
  assert.equal(runsAfter.length, runsBefore.length + 1, 'one run added by POST /runs');
  const added = runsAfter[runsAfter.length - 1];
  assert.equal(added.run_order, Math.max(...runsBefore.map((r) => r.run_order)) + 1);
  assert.equal(added.status, 'pending');
  const card = page.locator('.next-run');
  assert.equal(await card.getAttribute('data-run-id'), String(added.id), 'the added run is the one on the card');
  assert.equal(await card.getAttribute('data-kind'), 'suggested');
  for (const f of kFactors) {
    assert.equal(Number(await card.locator(`[data-factor="${f.key}"]`).getAttribute('data-value')), added.settings[f.key], f.key);
  }
  await page.waitForSelector(`.runs-table tr[data-run-id="${added.id}"][data-status=pending][data-kind=suggested]`);
  await page.screenshot({ path: path.join(kArtifacts, 'run-sheet-adopted-desktop.png'), fullPage: true });
  const before = (await api('GET', `/studies/${studyId}/trials`)).trials.length;
  await page.fill('.next-run [name=value-success]', '70');
  await page.locator('.next-run button[name=submit-result]').click();
  await page.waitForSelector('[data-state=saved]');
  const trials = (await api('GET', `/studies/${studyId}/trials`)).trials;
  assert.equal(trials.length, before + 1);
  assert.equal(trials[trials.length - 1].responses.success, 70);
  assert.equal(trials[trials.length - 1].run_id, added.id, 'the result is recorded against the added run');
  await page.waitForSelector(`.runs-table tr[data-run-id="${added.id}"][data-status=done]`);
});

test('offline: adopting a suggestion without network queues it and adds the run once when the network returns', async () => {
  await page.goto(`${server.url}/#/s/${studyId}/optimum`);
  await page.waitForSelector('[data-section=suggestions] li[data-reason]');
  const suggestion = page.locator('[data-section=suggestions] li[data-reason]').first();
  const runsBefore = (await api('GET', `/studies/${studyId}/runs`)).runs.length;
  await browser.context.setOffline(true);
  await page.waitForSelector('#net-state.offline');
  await suggestion.locator('button[name=use-suggestion]').click();
  await page.waitForURL(/#\/s\/\d+\/run$/);
  await page.waitForSelector('[data-section=queue][data-count="1"]');
  await page.waitForSelector('.runs-table tr[data-client-id][data-status=queued][data-kind=suggested]');
  const clientId = await page.locator('.runs-table tr[data-client-id]').getAttribute('data-client-id');
  await browser.context.setOffline(false);
  await page.waitForSelector('[data-section=queue][data-count="0"]');
  await page.waitForSelector('[data-state=run-added]');
  const runs = (await api('GET', `/studies/${studyId}/runs`)).runs;
  assert.equal(runs.length, runsBefore + 1, 'added exactly once');
  const added = runs[runs.length - 1];
  await page.waitForSelector(`.runs-table tr[data-run-id="${added.id}"][data-status=pending][data-kind=suggested]`);
  // A retry of the same client_id (the queue sends again after a lost answer) adds nothing.
  const replay = await api('POST', `/studies/${studyId}/runs`, { settings: added.settings, client_id: clientId });
  assert.equal(replay.id, added.id);
  assert.equal((await api('GET', `/studies/${studyId}/runs`)).runs.length, runsBefore + 1);
});

test('an adopted run nobody ran is removed from the sheet; one with a result has no remove button; a claimed one is refused in 中文', async () => {
  await page.goto(`${server.url}/#/s/${studyId}/run`);
  const runs = (await api('GET', `/studies/${studyId}/runs`)).runs;
  const pending = runs.filter((r) => r.source === 'added' && r.status === 'pending');
  assert.equal(pending.length, 1, 'the suggestion adopted offline above, not run yet');
  const card = page.locator(`.next-run[data-run-id="${pending[0].id}"]`);
  await card.waitFor();
  // A run with a result keeps its place: no remove control on its card.
  const done = runs.find((r) => r.source === 'added' && r.status === 'done');
  await page.locator(`.runs-table tr[data-run-id="${done.id}"] button[name=pick-run]`).click();
  await page.locator(`.next-run[data-run-id="${done.id}"]`).waitFor();
  assert.equal(await page.locator('.next-run [data-section=remove-run]').count(), 0, 'a run with a trial cannot be removed');
  // Claimed by a rig after the sheet was drawn: the server refuses (409 conflict, state claimed) and the sheet says
  // why in 中文.
  await page.selectOption('#lang', 'zh');
  await page.locator(`.runs-table tr[data-run-id="${pending[0].id}"] button[name=pick-run]`).click();
  await card.locator('button[name=remove-run]').waitFor();
  await api('POST', `/studies/${studyId}/runs:claim`, { client: 'rig-9', lease_seconds: 60 });
  await card.locator('button[name=remove-run]').click();
  await card.locator('button[name=remove-run-yes]').click();
  const refused = card.locator('[data-state=remove-refused][data-problem=claimed]');
  await refused.waitFor();
  assert.match(await refused.textContent(), /已被其他人或设备领取，归还后才能删除/);
  await page.screenshot({ path: path.join(kArtifacts, 'run-sheet-remove-refused-zh-desktop.png'), fullPage: true });
  assert.equal((await api('GET', `/studies/${studyId}/runs`)).runs.length, runs.length, 'nothing removed');
  // Drawn afresh (the language switch reloads the page), a claimed run offers no removal at all.
  await page.selectOption('#lang', 'en');
  await page.locator(`.runs-table tr[data-run-id="${pending[0].id}"] .holder`).waitFor();
  await page.locator(`.runs-table tr[data-run-id="${pending[0].id}"] button[name=pick-run]`).click();
  await page.locator('.next-run p.notice.held').waitFor();
  assert.equal(await card.locator('[data-section=remove-run]').count(), 0, 'a claimed run cannot be removed');
  await api('POST', `/studies/${studyId}/runs/${pending[0].id}:release`, { client: 'rig-9' });
  // Released: removed after the question, with a toast; the sheet is one run shorter and the row is gone.
  await page.goto(`${server.url}/#/s/${studyId}/results`);
  await page.goto(`${server.url}/#/s/${studyId}/run`);
  await page.locator(`.runs-table tr[data-run-id="${pending[0].id}"] button[name=pick-run]`).click();
  await card.locator('button[name=remove-run]').click();
  assert.match(await card.locator('[data-section=remove-run] p').textContent(), new RegExp(`Remove run ${pending[0].run_order}\\?`));
  await card.locator('button[name=remove-run-yes]').click();
  await page.waitForSelector(`#toast[data-state=run-removed][data-run-id="${pending[0].id}"]`);
  await page.waitForSelector(`.runs-table tr[data-run-id="${pending[0].id}"]`, { state: 'detached' });
  const after = (await api('GET', `/studies/${studyId}/runs`)).runs;
  assert.equal(after.length, runs.length - 1);
  assert.ok(!after.some((r) => r.id === pending[0].id));
  await page.screenshot({ path: path.join(kArtifacts, 'run-sheet-removed-desktop.png'), fullPage: true });
});

test('empty states: zero trials, one trial, all trials excluded — every page says what is missing', async () => {
  const created = await api('POST', '/studies', {
    name: 'Empty states',
    factors: kFactors.map((f) => ({ key: f.key, label: f.label, unit: f.unit, low: Number(f.low), high: Number(f.high) })),
    responses: [{ key: 'success', goal: 'maximize', min_value: 0, max_value: 100 }],
    design: { type: 'box_behnken', centre_points: 3 },
  });
  const id = created.id;
  const visit = async (pageName) => {
    await page.goto(`${server.url}/#/s/${id}/${pageName}`);
    await page.waitForSelector('main > *');
  };
  const noErrorBox = async (what) => assert.equal(await page.locator('main .notice.error').count(), 0, `${what}: no error box`);

  await visit('analysis');
  await page.waitForSelector('[data-empty="analysis.no_trials"]');
  assert.match(await page.locator('[data-empty="analysis.no_trials"]').textContent(), /at least 10 trials/);
  await visit('results');
  await page.waitForSelector('[data-empty="results.empty"]');
  await visit('optimum');
  await page.waitForSelector('[data-empty="optimum.none"]');
  await noErrorBox('optimum, zero trials');
  await visit('run');
  await page.waitForSelector('p.progress[data-done="0"]');

  const runs = created.runs;
  const first = await api('POST', `/studies/${id}/trials`, { run_id: runs[0].id, responses: { success: 50 }, client_id: 'empty-1' });
  await visit('analysis');
  await page.waitForSelector('[data-empty="analysis.not_estimable"]');
  assert.match(await page.locator('[data-empty="analysis.not_estimable"]').textContent(), /1 trials in the model; the quadratic model has 10 terms/);
  await visit('optimum');
  await page.waitForSelector('[data-empty="optimum.none"]');
  await noErrorBox('optimum, one trial');
  await visit('results');
  await page.waitForSelector(`tr[data-trial-id="${first.id}"]`);

  // Exclude the only trial through the Results page.
  await page.locator(`tr[data-trial-id="${first.id}"] button[name=exclude]`).click();
  await page.locator('form[name=exclude-form] [name=reason]').fill('shoots were wet');
  await page.locator('form[name=exclude-form] button[name=confirm-exclude]').click();
  await page.waitForSelector(`tr[data-trial-id="${first.id}"][data-excluded=true]`);
  await page.waitForSelector('text=Every trial is excluded');
  await visit('analysis');
  await page.waitForSelector('[data-empty="analysis.all_excluded"]');
  await visit('run');
  await page.waitForSelector(`.runs-table tr[data-status=excluded]`);
  await noErrorBox('run sheet, all excluded');

  // Archive it from the Studies page: it leaves the list, and "show archived" brings it back.
  await page.goto(`${server.url}/#/studies`);
  await page.locator(`tr[data-study-id="${id}"] button[name=archive]`).click();
  await page.waitForSelector(`tr[data-study-id="${id}"]`, { state: 'detached' });
  await page.check('input[name=show-archived]');
  await page.waitForSelector(`tr[data-study-id="${id}"] button[name=restore]`);
  assert.equal((await api('GET', `/studies/${id}`)).archived, true);
});

test('work queue: the run sheet shows who holds each run, and "Take the next run" claims one for this crew', async () => {
  const created = await api('POST', '/studies', {
    name: 'Work queue',
    factors: kFactors.map((f) => ({ key: f.key, label: f.label, unit: f.unit, low: Number(f.low), high: Number(f.high) })),
    responses: [{ key: 'success', goal: 'maximize', min_value: 0, max_value: 100 }],
    design: { type: 'box_behnken', centre_points: 3 },
  });
  const id = created.id;
  // A rig's controller holds the first run (POST /runs:claim, as fieldtune tune does).
  const rig = await api('POST', `/studies/${id}/runs:claim`, { client: 'rig-7', lease_seconds: 600 });
  await page.goto(`${server.url}/#/s/${id}/run`);
  const held = page.locator(`.runs-table tr[data-run-id="${rig.id}"] td.held`);
  await held.waitFor();
  assert.equal((await held.textContent()).trim(), 'rig-7');
  assert.equal(await page.locator('.runs-table td.held .holder').count(), 1, 'only the claimed run shows a holder');
  // The crew takes the next run: the first free one in run order, held under the operator's name.
  await page.evaluate(() => localStorage.setItem('fieldtune.operator', 'crew-Li'));
  await page.locator('button[name=take-run]').click();
  await page.waitForSelector('[data-state=claimed]');
  const claimedId = Number(await page.locator('[data-state=claimed]').getAttribute('data-run-id'));
  const runs = (await api('GET', `/studies/${id}/runs`)).runs;
  const byOrder = [...runs].sort((a, b) => a.run_order - b.run_order);
  assert.equal(claimedId, byOrder[1].id, 'the next free run after the rig\'s');
  assert.equal(runs.find((r) => r.id === claimedId).claimed_by, 'crew-Li');
  assert.equal(await page.locator('.next-run').getAttribute('data-run-id'), String(claimedId), 'the taken run is on the card');
  await page.waitForSelector(`.runs-table tr[data-run-id="${claimedId}"] td.held .holder:text("crew-Li")`);
  await page.screenshot({ path: path.join(kArtifacts, 'run-sheet-held-desktop.png'), fullPage: true });
});
