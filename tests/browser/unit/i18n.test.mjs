// i18n completeness: every message has English and Chinese with the same placeholders, and every key the pages
// use (literal keys in web/js, key families built at run time, data-i18n in index.html) exists.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { kLanguages, kMessages, problemCode, problemText, setLang, t } from '../../../web/js/i18n.js';

const kWeb = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../../web');
const kHan = /[\u4e00-\u9fff]/;

function sources(dir) {
  return fs.readdirSync(dir, { withFileTypes: true }).flatMap((e) => {
    const p = path.join(dir, e.name);
    if (e.isDirectory()) return sources(p);
    return e.name.endsWith('.js') ? [p] : [];
  });
}

const placeholders = (text) => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();

test('every key has a non-empty English and Chinese text with the same placeholders', () => {
  assert.deepEqual(kLanguages, ['en', 'zh']);
  const keys = Object.keys(kMessages);
  assert.ok(keys.length > 200, `expected the full dictionary, found ${keys.length} keys`);
  for (const key of keys) {
    const entry = kMessages[key];
    assert.deepEqual(Object.keys(entry).sort(), ['en', 'zh'], `${key}: languages`);
    assert.ok(entry.en.trim().length > 0, `${key}: English is empty`);
    assert.ok(entry.zh.trim().length > 0, `${key}: Chinese is empty`);
    assert.deepEqual(placeholders(entry.zh), placeholders(entry.en), `${key}: placeholders differ`);
  }
});

test('Chinese texts are Chinese (except symbols and names kept as is)', () => {
  const same = Object.entries(kMessages).filter(([, e]) => e.en === e.zh).map(([k]) => k);
  // Statistical symbols read the same in both languages.
  assert.deepEqual(same.sort(), ['coef.vif', 'fit.r2'].sort());
  const noHan = Object.entries(kMessages).filter(([k, e]) => !kHan.test(e.zh) && !same.includes(k)).map(([k]) => k);
  assert.deepEqual(noHan, ['run.of'], 'only the "of" separator may be a symbol');
});

test('every literal key used in web/js and index.html exists', () => {
  const namespaces = new Set(Object.keys(kMessages).map((k) => k.split('.')[0]));
  const missing = [];
  for (const file of sources(path.join(kWeb, 'js'))) {
    const text = fs.readFileSync(file, 'utf8');
    for (const m of text.matchAll(/'([a-z0-9_]+)\.([a-z0-9_]+)'/g)) {
      if (namespaces.has(m[1]) && !(`${m[1]}.${m[2]}` in kMessages)) missing.push(`${path.basename(file)}: ${m[1]}.${m[2]}`);
    }
  }
  const html = fs.readFileSync(path.join(kWeb, 'index.html'), 'utf8');
  for (const m of html.matchAll(/data-i18n(?:-placeholder|-label)?="([^"]+)"/g)) if (!(m[1] in kMessages)) missing.push(`index.html: ${m[1]}`);
  assert.deepEqual(missing, []);
});

test('key families built at run time are complete', () => {
  const families = {
    nav: ['studies', 'run', 'results', 'analysis', 'optimum', 'studies_short', 'run_short', 'results_short', 'analysis_short', 'optimum_short'],
    role: ['admin', 'field', 'read', 'anonymous'],
    status: ['done', 'pending', 'excluded', 'queued', 'suggested'],
    design: ['box_behnken', 'central_composite', 'factorial_2level', 'factorial_3level', 'maximin_latin_hypercube', 'custom'],
    goal: ['maximize', 'minimize', 'target', 'in_range', 'none'],
    alpha: ['rotatable', 'orthogonal', 'spherical', 'face_centred', 'custom'],
    model: ['mean', 'linear', '2fi', 'quadratic', 'cubic'],
    reason: ['planned', 'manual', 'confirm', 'augment', 'explore', 'relocate'],
    explain: ['planned', 'confirm', 'augment', 'explore', 'relocate'],
    sig: ['highly', 'significant', 'marginal', 'not'],
    fit: ['std_dev', 'mean', 'cv_pct', 'r2', 'adj_r2', 'pred_r2', 'press', 'adeq_precision'],
    nature: ['maximum', 'minimum', 'saddle', 'stationary_ridge'],
    anova: ['model', 'block', 'residual', 'lack_of_fit', 'pure_error', 'total'],
    flag: ['on_boundary', 'outside_design_hull', 'desirability_capped'],
    results: ['show_all', 'show_active', 'show_excluded', 'exclude', 'include', 'correct', 'exclude_title', 'include_title', 'correct_title'],
  };
  const missing = Object.entries(families).flatMap(([ns, names]) => names.map((n) => `${ns}.${n}`)).filter((k) => !(k in kMessages));
  assert.deepEqual(missing, []);
});

test('every problem code the server can send has a message in both languages', () => {
  // The slugs of server/codec/problem.cc: {status, "slug", "title"} per kind.
  const source = fs.readFileSync(path.join(kWeb, '..', 'server', 'codec', 'problem.cc'), 'utf8');
  const slugs = [...source.matchAll(/\{\d{3}, "([a-z0-9-]+)",/g)].map((m) => m[1]);
  assert.ok(slugs.length >= 20, `found ${slugs.length} problem kinds in server/codec/problem.cc`);
  assert.deepEqual(slugs.filter((slug) => !(`problem.${slug}` in kMessages)), [], 'problem codes without a message');
});

test('problemText: English keeps the server detail, 中文 translates the code and names the field, unknown codes fall back', () => {
  const outside = {
    type: 'urn:fieldtune:problem:outside-region',
    status: 422,
    detail: "'omega' = 3.6 is outside the design region [2.62, 3.39]",
    pointer: '/settings/omega',
  };
  assert.equal(problemCode(outside), 'outside-region');
  setLang('en');
  assert.equal(problemText(outside), outside.detail);
  setLang('zh');
  assert.equal(problemText(outside), '设置超出设计区域（字段 omega）。');
  assert.equal(problemText(outside, () => 'ω 主动手指角速度'), '设置超出设计区域（字段 ω 主动手指角速度）。');
  assert.equal(problemText({ type: 'urn:fieldtune:problem:conflict', detail: 'study 3 is archived' }), '当前状态下无法完成（方案可能已归档）。');
  const unknown = { type: 'urn:fieldtune:problem:brand-new', detail: 'something new' };
  assert.equal(problemCode(unknown), 'brand-new');
  assert.equal(problemText(unknown), 'something new', 'an unknown code shows the server English detail');
  assert.equal(problemText({ type: 'about:blank', detail: 'plain' }), 'plain');
  setLang('en');
});

test('t() fills placeholders in the chosen language', () => {
  setLang('zh');
  assert.equal(t('run.progress', { done: 3, total: 17 }), '已完成 3 / 17 次计划试验');
  setLang('en');
  assert.equal(t('run.progress', { done: 3, total: 17 }), '3 of 17 planned runs done');
  assert.equal(t('no.such_key'), 'no.such_key');
});

test('the service worker keeps every file of the dashboard for offline use', () => {
  const sw = fs.readFileSync(path.join(kWeb, 'sw.js'), 'utf8');
  const shell = JSON.parse(`[${/const kShell = \[([^\]]*)\]/.exec(sw)[1].replace(/'/g, '"').replace(/,\s*$/, '')}]`);
  const files = [
    'index.html',
    'manifest.webmanifest',
    'icon.svg',
    ...fs.readdirSync(path.join(kWeb, 'css')).map((f) => `css/${f}`),
    ...sources(path.join(kWeb, 'js')).map((f) => path.relative(kWeb, f).split(path.sep).join('/')),
  ];
  assert.deepEqual(files.filter((f) => !shell.includes(f)), [], 'files missing from kShell in sw.js');
  assert.deepEqual(shell.filter((f) => f !== './' && !files.includes(f)), [], 'kShell names files that do not exist');
});
