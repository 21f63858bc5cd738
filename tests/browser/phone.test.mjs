// The dashboard's second pass (issue 12), in Debian's Chromium against the real `fieldtune serve --demo` (the seed
// study and its 17 results): every page at 390x844 and 1440x900 in English and 中文 without sideways page scroll and
// with zero critical or serious axe-core violations; run-sheet tap targets of 44 px or more; save -> a toast with the
// value -> undo excludes the trial; a refused value keeps the form; a value outside the model's prediction interval
// asks first; a field token sees no admin controls; the server-down banner comes and goes with the server; no
// console errors. Screenshots of every page at both sizes go to FIELDTUNE_ARTIFACTS.
import assert from 'node:assert/strict';
import path from 'node:path';
import { test } from 'node:test';
import {
  api, axeProblems, browser, collectPageErrors, launchPlainBrowser, page, pageErrors, pageWidths, requiredEnv, server, setLang, useDashboard,
} from './harness.mjs';

const kBinary = requiredEnv('FIELDTUNE_BINARY');
const kWeb = requiredEnv('FIELDTUNE_WEB');
const kArtifacts = requiredEnv('FIELDTUNE_ARTIFACTS');
const kData = requiredEnv('FIELDTUNE_TEST_DATA');
const kSizes = { phone: { width: 390, height: 844 }, desktop: { width: 1440, height: 900 } };
const kNarrowest = { width: 360, height: 740 }; // the range is 360-430 px
const kUiTimeoutMs = 30000; // generous: CI shares two cores with the C++ build and other tests
const kMinTapPx = 44; // WCAG 2.5.5 (AAA) target size, the bar for the run sheet
const kBannerWaitMs = 15000;
const kFirstLoadMaxBytes = 1.6e6; // the budget for the Analysis page's first load (1.6 MB, decimal)
const kReloadMaxBytes = 50e3; // and for its reload (50 KB) // the banner must follow the server within this (health is polled every 2 s when down)
// Each page and the element that says it has drawn (its data, not a spinner).
const kPages = {
  studies: { hash: () => '#/studies', ready: '.study-list [data-study-id]' },
  run: { hash: (id) => `#/s/${id}/run`, ready: 'section.runs [data-run-id]' },
  results: { hash: (id) => `#/s/${id}/results`, ready: '.trial-table [data-trial-id]' },
  analysis: { hash: (id) => `#/s/${id}/analysis`, ready: '[data-section=anova] [data-source=model]' },
  optimum: { hash: (id) => `#/s/${id}/optimum`, ready: '[data-section=optimum] .optimum' },
};

const watch = collectPageErrors(pageErrors);  // for the pages a test opens itself
let studyId;

async function setup() {
  studyId = (await api('GET', '/studies')).studies[0].id;
  // Two runs to do on the sheet: the centre point again and one more, added as an engineer adds a manual run.
  for (const [omega, theta, lM] of [[3.005, 155, 49], [2.62, 155, 49]]) {
    await api('POST', `/studies/${studyId}/runs`, { settings: { omega, theta, lM }, reason: 'manual', client_id: `phone-run-${omega}` });
  }
}

useDashboard({
  binary: kBinary, web: kWeb, artifacts: kArtifacts, timeoutMs: kUiTimeoutMs, args: ['--demo', path.join(kData, 'tea_bbd_midpoint.csv')], setup,
});

async function open(p, name) {
  await p.goto(`${server.url}/${kPages[name].hash(studyId)}`);
  await p.waitForSelector(kPages[name].ready);
}

// The survey moves by the hash (as a tap on the nav does): no reload of the modules for each page.
async function go(p, name) {
  const hash = kPages[name].hash(studyId);
  if (!p.url().startsWith(server.url) || new URL(p.url()).hash === hash) return open(p, name);
  await p.evaluate((target) => {
    location.hash = target;
  }, hash);
  await p.waitForSelector(kPages[name].ready);
}

test('every page at 390x844 and 1440x900, English and 中文: no sideways page scroll, axe zero critical/serious', async () => {
  const failures = [];
  for (const [size, viewport] of Object.entries(kSizes)) {
    await page.setViewportSize(viewport);
    for (const lang of ['en', 'zh']) {
      await setLang(page, lang);
      for (const name of Object.keys(kPages)) {
        await go(page, name);
        if (name === 'analysis') await page.waitForSelector('#plot-contour .main-svg');
        const w = await pageWidths(page);
        const started = Date.now();
        if (w.scroll > w.inner) failures.push(`${size} ${lang} ${name}: scrollWidth ${w.scroll} > innerWidth ${w.inner}`);
        for (const problem of await axeProblems(page)) failures.push(`${size} ${lang} ${name}: axe ${problem}`);
        console.log(`${size} ${lang} ${name}: scrollWidth ${w.scroll} innerWidth ${w.inner}, axe ${Date.now() - started} ms`);
        if (lang === 'en' || size === 'phone') await page.screenshot({ path: path.join(kArtifacts, `phone-pass-${name}-${size}-${lang}.png`), fullPage: true });
        if (lang === 'en') await page.screenshot({ path: path.join(kArtifacts, `phone-pass-${name}-${size}-${lang}-top.png`) });
        if (lang === 'en' && name === 'analysis') await page.locator('[data-section=surface]').screenshot({ path: path.join(kArtifacts, `phone-pass-surface-${size}.png`) });
      }
    }
  }
  // The narrow end of the phone range, English (longer words) only.
  await page.setViewportSize(kNarrowest);
  await setLang(page, 'en');
  for (const name of Object.keys(kPages)) {
    await go(page, name);
    const w = await pageWidths(page);
    if (w.scroll > w.inner) failures.push(`360 px ${name}: scrollWidth ${w.scroll} > innerWidth ${w.inner}`);
  }
  assert.deepEqual(failures, []);
});

test('the axe check bites: an image planted without alt text is reported as critical, and is gone with it', async () => {
  await go(page, 'studies');
  await page.evaluate(() => {
    const img = document.createElement('img');
    img.id = 'planted-no-alt';
    img.width = img.height = 20;  // no src: the dashboard's CSP allows no data: images
    document.body.appendChild(img);
  });
  const planted = await axeProblems(page);
  await page.evaluate(() => document.getElementById('planted-no-alt').remove());
  assert.ok(planted.some((p) => p.startsWith('image-alt (critical)')), `planted image without alt: ${JSON.stringify(planted)}`);
  assert.deepEqual(await axeProblems(page), []);
});

test('run sheet on a phone: every tap target is at least 44 x 44 px', async () => {
  await page.setViewportSize(kSizes.phone);
  for (const lang of ['en', 'zh']) {
    await setLang(page, lang);
    await open(page, 'run');
    await page.waitForSelector('form.result');
    const small = await page.evaluate((min) => {
      const out = [];
      const targets = document.querySelectorAll('a[href], button, input:not([type=hidden]), select, textarea, summary, [role=button]');
      for (const el of targets) {
        // A checkbox is tapped through its label.
        const box = (['checkbox', 'radio'].includes(el.type) && el.closest('label') ? el.closest('label') : el).getBoundingClientRect();
        const style = getComputedStyle(el);
        if (!box.width || !box.height || style.visibility === 'hidden') continue; // not shown
        if (box.width < min || box.height < min) out.push(`${el.tagName.toLowerCase()}[name=${el.name || el.getAttribute('data-nav') || ''}] "${(el.textContent || '').trim().slice(0, 20)}" ${Math.round(box.width)}x${Math.round(box.height)}`);
      }
      return { n: targets.length, out };
    }, kMinTapPx);
    console.log(`run sheet ${lang}: ${small.n} tap targets, ${small.out.length} under ${kMinTapPx} px`);
    assert.deepEqual(small.out, [], `${lang}: tap targets under ${kMinTapPx} px`);
  }
  await setLang(page, 'en');
});

// The value of the card's response as the toast prints it: "Run 18 saved: 45 % · Undo".
async function typeResult(value) {
  const form = page.locator('form.result');
  await form.locator('input[name=value-success]').fill(String(value));
  await form.locator('button[name=submit-result]').click();
}

test('a refused value keeps the form and the typed value, says why in plain words, and is never queued', async () => {
  await page.setViewportSize(kSizes.phone);
  await open(page, 'run');
  const input = page.locator('form.result input[name=value-success]');
  assert.equal(await input.getAttribute('min'), '0', 'the input carries the response min');
  assert.equal(await input.getAttribute('max'), '100', 'the input carries the response max');
  const runId = await page.locator('section.next-run').getAttribute('data-run-id');
  await typeResult(150);
  const refused = page.locator('[data-state=refused]');
  await refused.waitFor();
  await refused.screenshot({ path: path.join(kArtifacts, 'phone-pass-refused-phone.png') });
  const text = await refused.textContent();
  assert.match(text, /150/, 'the reason names the typed value');
  assert.match(text, /100/, 'and the limit');
  assert.doesNotMatch(text, /\d\.\d{6}/, 'no six-decimal noise in the reason');
  assert.equal(await input.inputValue(), '150', 'the typed value stays in the form');
  assert.equal(await page.locator('section.next-run').getAttribute('data-run-id'), runId, 'the same run stays on the card');
  assert.equal(await page.locator('section.queue').getAttribute('data-count'), '0', 'nothing waits in the queue');
  const trials = (await api('GET', `/studies/${studyId}/trials`)).trials;
  assert.equal(trials.length, 17, 'nothing stored');
});

test('a value outside the current model\'s prediction interval asks "unusual — save anyway?" before it is saved', async () => {
  await open(page, 'run');
  const runId = Number(await page.locator('section.next-run').getAttribute('data-run-id'));
  const run = (await api('GET', `/studies/${studyId}/runs`)).runs.find((r) => r.id === runId);
  const predicted = (await api('POST', `/studies/${studyId}/predict`, { settings: run.settings })).predictions.find((p) => p.response === 'success');
  const unusual = Math.min(100, Math.ceil(predicted.pi[1]) + 2); // above the 95 % PI's upper end, inside 0..100
  assert.ok(unusual > predicted.pi[1], `the seed model's PI at the centre (${predicted.pi}) leaves room below 100 %`);
  await typeResult(unusual);
  const ask = page.locator('[data-state=unusual]');
  await ask.waitFor();
  await ask.screenshot({ path: path.join(kArtifacts, 'phone-pass-unusual-phone.png') });
  assert.equal((await api('GET', `/studies/${studyId}/trials`)).trials.length, 17, 'not saved before the answer');
  await ask.locator('button[name=change-value]').click();
  await ask.waitFor({ state: 'detached' });
  assert.equal(await page.locator('form.result input[name=value-success]').inputValue(), String(unusual), 'the value stays to be changed');
  assert.equal((await api('GET', `/studies/${studyId}/trials`)).trials.length, 17, '"change" saves nothing');
});

test('save -> a toast at the top with the run and the value -> Undo excludes the trial with a reason', async () => {
  await open(page, 'run');
  const runOrder = Number(await page.locator('section.next-run').getAttribute('data-run-order'));
  const runId = await page.locator('section.next-run').getAttribute('data-run-id');
  await typeResult(45);
  const toast = page.locator('#toast[data-state=saved]');
  await toast.waitFor();
  assert.equal((await toast.textContent()).replace(/\s+/g, ' ').trim(), `Run ${runOrder} saved: 45 % · Undo`);
  const box = await toast.boundingBox();
  assert.ok(box.y >= 0 && box.y + box.height <= kSizes.phone.height / 3, `the toast is at the top of the screen (y ${box.y})`);
  await page.screenshot({ path: path.join(kArtifacts, 'phone-pass-saved-toast-phone.png') });
  const trialId = Number(await toast.getAttribute('data-trial-id'));
  const stored = (await api('GET', `/studies/${studyId}/trials`)).trials.find((tr) => tr.id === trialId);
  assert.equal(stored.responses.success, 45);
  assert.notEqual(await page.locator('section.next-run').getAttribute('data-run-id'), runId, 'the card moved to the next run');
  await toast.locator('button[name=undo]').click();
  await page.locator('#toast[data-state=undone]').waitFor();
  const after = (await api('GET', `/studies/${studyId}/trials`)).trials.find((tr) => tr.id === trialId);
  assert.equal(after.excluded, true, 'undo excluded the trial');
  assert.ok(after.exclusion_reason.length > 0, 'with a reason');
});

test('a field token sees no admin controls and the header says who is signed in', async () => {
  const token = (await api('POST', '/tokens', { name: 'tea-row-phone', role: 'field' })).token;
  const me = await (await fetch(`${server.url}/api/v1/me`, { headers: { Authorization: `Bearer ${token}` } })).json();
  assert.deepEqual(me, { name: 'tea-row-phone', role: 'field' });
  const field = await browser.context.newPage(); // a new tab: sessionStorage empty, so signed out
  watch(field);
  try {
    await field.setViewportSize(kSizes.phone);
    await field.goto(`${server.url}/#/studies`);
    await field.fill('#token', token);
    await field.click('#login-button');
    await field.waitForSelector('.study-list [data-study-id]');
    assert.equal(await field.locator('#whoami').getAttribute('data-role'), 'field');
    assert.match(await field.locator('#whoami').textContent(), /tea-row-phone/);
    assert.equal(await field.locator('form[name=create-study], button[name=archive], button[name=restore]').count(), 0, 'no New study, no Archive');
    assert.equal(await field.locator('#token').isVisible(), false, 'the token box is gone after sign-in');
    await field.goto(`${server.url}/#/s/${studyId}/run`);
    await field.waitForSelector('form.result');
    // The manifest and the icon are served (no 404s).
    for (const href of [await field.locator('link[rel=manifest]').getAttribute('href'), await field.locator('link[rel=icon]').getAttribute('href')]) {
      assert.equal((await fetch(new URL(href, `${server.url}/`))).status, 200, href);
    }
  } finally {
    await field.close();
  }
});

test('an admin\'s sign-in link signs a phone in once: the token leaves the address bar, "remember" keeps it', async () => {
  await page.setViewportSize(kSizes.phone);
  await setLang(page, 'en');
  await open(page, 'studies');
  const form = page.locator('form[name=phone-link]');
  await form.locator('[name=link-name]').fill('crew-2-phone');
  await form.locator('[name=link-role]').selectOption('field');
  const links = {};
  for (const remember of [true, false]) {
    await form.locator('[name=link-remember]').setChecked(remember);
    await form.locator('button[name=create-link]').click();
    await form.locator('[data-state=link-created]').waitFor();
    links[remember] = await form.locator('[name=link-text]').inputValue();
    await form.locator('[data-state=link-created]').evaluate((el) => el.remove()); // the next link's notice
  }
  await page.screenshot({ path: path.join(kArtifacts, 'studies-signin-link-phone.png'), fullPage: true });
  const tokens = (await api('GET', '/tokens')).tokens.filter((t) => t.name === 'crew-2-phone');
  assert.deepEqual(tokens.map((t) => t.role), ['field', 'field'], 'two new field tokens, one per link');
  const phone = await launchPlainBrowser();
  try {
    for (const remember of [true, false]) {
      const link = links[remember];
      const match = /^(.*)#signin=([^&]+)(&remember=1)?$/.exec(link);
      assert.ok(match, link);
      assert.equal(match[1], `${server.url}/`);
      assert.equal(Boolean(match[3]), remember);
      const token = decodeURIComponent(match[2]);
      const me = await (await fetch(`${server.url}/api/v1/me`, { headers: { Authorization: `Bearer ${token}` } })).json();
      assert.deepEqual(me, { name: 'crew-2-phone', role: 'field' }, 'the link carries a working field token');
      const context = await phone.newContext({ viewport: kSizes.phone }); // a fresh phone: nothing stored
      const p = await context.newPage();
      watch(p);
      const sent = [];
      p.on('request', (r) => {
        if (!r.isNavigationRequest()) sent.push(r.url()); // the page's own address: its fragment stays in the browser
      });
      await p.goto(link);
      await p.waitForSelector('.study-list [data-study-id]');
      assert.equal(p.url(), `${server.url}/#/studies`, 'the token is gone from the address bar');
      assert.ok(sent.length > 0 && !sent.some((u) => u.includes(match[2]) || u.includes(token)), 'no request URL carries the token');
      assert.equal(await p.locator('#whoami').getAttribute('data-role'), 'field');
      assert.match(await p.locator('#whoami').textContent(), /crew-2-phone/);
      assert.equal(await p.locator('form[name=create-study], form[name=phone-link]').count(), 0, 'no admin forms');
      const stored = await p.evaluate(() => [localStorage.getItem('fieldtune.token'), sessionStorage.getItem('fieldtune.token')]);
      assert.deepEqual(stored, remember ? [token, null] : [null, token], 'remember: localStorage, else this tab only');
      // A second tab of the same phone is signed in only when the device was remembered.
      const tab = await context.newPage();
      watch(tab);
      await tab.goto(`${server.url}/#/studies`);
      await tab.waitForSelector(remember ? '.study-list [data-study-id]' : '#token');
      assert.equal(await tab.locator('#whoami').getAttribute('data-role'), remember ? 'field' : '');
      await context.close();
    }
  } finally {
    await phone.close();
  }
});

// Bytes on the wire (headers and bodies, as Chromium counts them) for every request a page makes until `ready`.
async function transferred(p, cdp, action, ready) {
  const sizes = new Map();
  const onData = (e) => sizes.set(e.requestId, (sizes.get(e.requestId) || 0) + e.encodedDataLength);
  const onDone = (e) => sizes.set(e.requestId, Math.max(sizes.get(e.requestId) || 0, e.encodedDataLength));
  const onHeaders = (e) => {
    if (e.headersText) sizes.set(`${e.requestId}:h`, e.headersText.length);
  };
  const urls = new Map();
  const onRequest = (e) => urls.set(e.requestId, e.request.url.replace(server.url, ''));
  cdp.on('Network.requestWillBeSent', onRequest);
  cdp.on('Network.dataReceived', onData);
  cdp.on('Network.loadingFinished', onDone);
  cdp.on('Network.responseReceivedExtraInfo', onHeaders);
  await action();
  await p.waitForSelector(ready);
  await p.waitForTimeout(500); // late requests (the surface grid after the slider defaults)
  cdp.off('Network.dataReceived', onData);
  cdp.off('Network.loadingFinished', onDone);
  cdp.off('Network.responseReceivedExtraInfo', onHeaders);
  cdp.off('Network.requestWillBeSent', onRequest);
  if (process.env.FIELDTUNE_WEIGHT_DEBUG) for (const [id, n] of sizes) console.log(`  ${n} ${urls.get(id.replace(/:h$/, '')) || id}${id.endsWith(':h') ? ' (headers)' : ''}`);
  return [...sizes.values()].reduce((a, b) => a + b, 0);
}

test('page weight: the Analysis page\'s first load is at most 1.6 MB with gzip, a reload at most 50 KB', async () => {
  // Service workers blocked: the browser's HTTP cache alone (immutable Plotly, ETags) must keep the reload small.
  const plain = await launchPlainBrowser();
  try {
    const context = await plain.newContext({ serviceWorkers: 'block', viewport: kSizes.desktop });
    const token = (await api('POST', '/tokens', { name: 'weight-check', role: 'read' })).token;
    await context.addInitScript((t) => sessionStorage.setItem('fieldtune.token', t), token);
    const p = await context.newPage();
    watch(p);
    const cdp = await context.newCDPSession(p);
    await cdp.send('Network.enable');
    const ready = '#plot-contour .main-svg';
    const first = await transferred(p, cdp, () => p.goto(`${server.url}/${kPages.analysis.hash(studyId)}`), ready);
    const again = await transferred(p, cdp, () => p.reload(), ready);
    console.log(`analysis page weight: first load ${first} bytes, reload ${again} bytes`);
    assert.ok(first <= kFirstLoadMaxBytes, `first load ${first} bytes > ${kFirstLoadMaxBytes}`);
    assert.ok(again <= kReloadMaxBytes, `reload ${again} bytes > ${kReloadMaxBytes}`);
    const plotly = await (await fetch(`${server.url}/vendor/assets.json`)).json();
    const head = await fetch(`${server.url}/${plotly.plotly}`, { headers: { 'Accept-Encoding': 'gzip' } });
    assert.match(head.headers.get('cache-control'), /immutable/);
    await context.close();
  } finally {
    await plain.close();
  }
});

test('the server-down banner appears when the server stops and goes when it returns; pages show their last copy', async () => {
  await page.setViewportSize(kSizes.phone);
  await open(page, 'analysis'); // the last good copies of the analysis and the results are kept on the phone
  await go(page, 'results');
  await server.kill();
  await page.waitForSelector('#server-banner:not([hidden])', { timeout: kBannerWaitMs });
  assert.equal(await page.locator('#net-state').getAttribute('class'), 'net down', 'the pill says the server is down');
  await go(page, 'analysis');
  const notice = page.locator('[data-cached=true]');
  await notice.waitFor();
  assert.match(await notice.textContent(), /saved \d+ (s|min) ago/, 'the copy says how old it is');
  await page.screenshot({ path: path.join(kArtifacts, 'phone-pass-server-down-phone.png') });
  await server.restart();
  await page.waitForSelector('#server-banner', { state: 'hidden', timeout: kBannerWaitMs });
  await page.waitForSelector('[data-section=anova] [data-source=model]');
  await page.waitForSelector('[data-cached=true]', { state: 'detached' }); // drawn afresh from the server
});
