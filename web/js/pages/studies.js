// Studies page: the list (archive / restore), and the create form with factors, responses, design and a preview of
// the run sheet (POST /designs:preview: the server's runs, exactly those the study will store). Browser only.
import * as api from '../api.js';
import { h, clear, put } from '../dom.js';
import { t } from '../i18n.js';
import { num, settingText } from '../format.js';
import { canAdmin, signInLink } from '../session.js';
import { emptyState, errorBox, field, factorName, scrollBox } from '../ui.js';

const kGoals = ['maximize', 'minimize', 'target', 'in_range', 'none'];
const kDesigns = ['box_behnken', 'central_composite', 'factorial_2level', 'factorial_3level', 'maximin_latin_hypercube'];
const kAlphas = ['rotatable', 'orthogonal', 'spherical', 'face_centred', 'custom'];
const kModels = ['quadratic', '2fi', 'linear', 'cubic'];
const kPreviewDelayMs = 400; // the preview follows the form's edits after this pause

export async function render(ctx) {
  const { root } = ctx;
  const showArchived = h('input', { type: 'checkbox', name: 'show-archived' });
  const list = h('div.study-list');
  put(root, 
    h('section.card', h('div.row.between', h('h1', t('studies.title')), field('studies.show_archived', showArchived, 'inline')), list),
    canAdmin() ? createForm() : null, // a field or read token may not create studies: no form to fail with
    canAdmin() ? phoneLinkForm() : null,
  );
  async function load() {
    clear(list);
    try {
      const studies = api.listOf(await api.get(`/studies${showArchived.checked ? '?archived=true' : ''}`), 'studies');
      if (!studies.length) put(list, emptyState('studies.empty', 'studies.empty_detail'));
      else put(list, studyTable(studies, load));
    } catch (error) {
      put(list, errorBox(error));
    }
  }
  showArchived.addEventListener('change', load);
  await load();
}

function studyTable(studies, reload) {
  const admin = canAdmin();
  const head = ['studies.name', 'studies.factors', 'studies.design', 'studies.state'].map((k) => t(k));
  return h(
    'table.data.cards.study-table',
    h('thead', h('tr', head.map((label) => h('th', { scope: 'col' }, label)), admin ? h('th', { scope: 'col' }, t('results.actions')) : null)),
    h(
      'tbody',
      studies.map((s) =>
        h(
          'tr',
          { dataset: { studyId: s.id } },
          h('td.wide', { dataset: { label: head[0] } }, h('a', { href: `#/s/${s.id}/run` }, s.name)),
          h('td.wide.wrap', { dataset: { label: head[1] } }, (s.factors || []).map((f) => `${f.letter || ''} ${factorName(f)}`).join(', ')),
          h('td', { dataset: { label: head[2] } }, t(`design.${s.design && s.design.type}`)),
          h('td', { dataset: { label: head[3] } }, s.archived ? t('studies.archived') : t('studies.active')),
          admin
            ? h(
                'td.wide',
                h(
                  'button.secondary',
                  {
                    type: 'button',
                    name: s.archived ? 'restore' : 'archive',
                    onclick: async (event) => {
                      event.target.disabled = true;
                      try {
                        await api.patch(`/studies/${s.id}`, { archived: !s.archived });
                        reload();
                      } catch (error) {
                        event.target.replaceWith(errorBox(error));
                      }
                    },
                  },
                  s.archived ? t('studies.restore') : t('studies.archive'),
                ),
              )
            : null,
        ),
      ),
    ),
  );
}

function input(name, attrs = {}) {
  return h('input', { name, ...attrs });
}

function select(name, values, labelPrefix, value) {
  return h('select', { name }, values.map((v) => h('option', { value: v, selected: v === value }, t(`${labelPrefix}.${v}`))));
}

// Key, label and unit: the fields factors and responses share ('factor' or 'response' labels).
function namedFields(kind, placeholder) {
  return [
    field(`${kind}.key`, input('key', { placeholder, required: true })),
    field(`${kind}.label`, input('label')),
    field(`${kind}.unit`, input('unit', { size: 6 })),
  ];
}

function factorRow(remove) {
  return h(
    'div.grid-row',
    { dataset: { row: 'factor' } },
    namedFields('factor', 'omega'),
    field('factor.low', input('low', { type: 'number', step: 'any', required: true })),
    field('factor.high', input('high', { type: 'number', step: 'any', required: true })),
    field('factor.step', input('step', { type: 'number', step: 'any', min: 0, placeholder: t('factor.step_hint') })),
    h('button.icon', { type: 'button', title: t('action.remove'), 'aria-label': t('action.remove'), onclick: remove }, '×'),
  );
}

function responseRow(remove) {
  const optional = (name) => input(name, { type: 'number', step: 'any' });
  return h(
    'div.grid-row',
    { dataset: { row: 'response' } },
    namedFields('response', 'success'),
    field('response.goal', select('goal', kGoals, 'goal', 'maximize')),
    field('response.lower', optional('lower')),
    field('response.upper', optional('upper')),
    field('response.target', optional('target')),
    field('response.min_value', optional('min_value')),
    field('response.max_value', optional('max_value')),
    field('response.weight', input('weight', { type: 'number', step: 'any', min: 0.1, max: 10, value: 1 })),
    field('response.importance', input('importance', { type: 'number', step: 1, min: 1, max: 5, value: 3 })),
    h('button.icon', { type: 'button', title: t('action.remove'), 'aria-label': t('action.remove'), onclick: remove }, '×'),
  );
}

function rowsOf(container, build) {
  const add = () => {
    const row = build(() => row.remove());
    put(container, row);
    return row;
  };
  return add;
}

const value = (row, name) => row.querySelector(`[name="${name}"]`).value.trim();
const numberOrNull = (text) => (text === '' ? null : Number(text));

// Reads the form into the POST /studies body.
function readForm(form) {
  const factors = [...form.querySelectorAll('[data-row=factor]')].map((row) => {
    const f = { key: value(row, 'key'), label: value(row, 'label') || value(row, 'key'), unit: value(row, 'unit'), low: Number(value(row, 'low')), high: Number(value(row, 'high')) };
    const step = numberOrNull(value(row, 'step')); // the resolution: the server rounds generated runs to it
    if (step !== null) f.step = step;
    return f;
  });
  const responses = [...form.querySelectorAll('[data-row=response]')].map((row) => {
    const r = { key: value(row, 'key'), label: value(row, 'label') || value(row, 'key'), unit: value(row, 'unit'), goal: value(row, 'goal') };
    for (const name of ['lower', 'upper', 'target', 'min_value', 'max_value']) {
      const v = numberOrNull(value(row, name));
      if (v !== null) r[name] = v;
    }
    r.weight = Number(value(row, 'weight') || 1);
    r.importance = Number(value(row, 'importance') || 3);
    return r;
  });
  const design = { type: form.elements['design-type'].value, centre_points: Number(form.elements['centre-points'].value || 0) };
  const replicates = Number(form.elements.replicates.value || 1);
  if (replicates > 1) design.replicates = replicates;
  if (design.type === 'maximin_latin_hypercube') design.points = Number(form.elements.points.value || 0);
  if (design.type === 'central_composite') {
    design.alpha = form.elements.alpha.value;
    if (design.alpha === 'custom') design.alpha_value = Number(form.elements['alpha-value'].value);
    design.fraction = form.elements.fraction.value;
  }
  if (form.elements.randomize.checked) {
    design.randomize = true;
    design.seed = Number(form.elements.seed.value || 1);
  }
  return { name: form.elements.name.value.trim(), notes: form.elements.notes.value, model: form.elements.model.value, factors, responses, design };
}

// The run sheet the study will get, from the server (POST /designs:preview); a notice when the factors are not
// complete yet, the server's problem, or "unavailable offline".
async function previewTable(body) {
  const k = body.factors.length;
  const bad = body.factors.find((f) => !f.key || !(Number.isFinite(f.low) && Number.isFinite(f.high) && f.low < f.high));
  if (bad) return h('p.notice.error', t('preview.limits', { key: bad.key || '?' }));
  if (!navigator.onLine) return h('p.notice', { dataset: { preview: 'offline' } }, t('preview.offline'));
  let result;
  try {
    result = await api.post('/designs:preview', { factors: body.factors, design: body.design });
  } catch (error) {
    if (!(error instanceof api.ApiError)) return h('p.notice', { dataset: { preview: 'offline' } }, t('preview.offline'));
    return h('div', { dataset: { preview: 'problem' } }, errorBox(error), error.problem.pointer ? h('p.pointer', t('error.field', { pointer: error.problem.pointer })) : null);
  }
  const blocks = result.design.blocks > 1;
  return h(
    'div.preview',
    { dataset: { preview: 'runs' } },
    h('p', t('preview.summary', { n: result.n, k }), result.design.alpha ? ` α = ${num(result.design.alpha, 4)}` : ''),
    result.outside_range ? outsideNotice(result, body.factors) : null,
    scrollBox(t('create.preview'), h(
      'table.data.compact',
      h('thead', h('tr', h('th', t('runs.std')), h('th', t('runs.run')), blocks ? h('th', t('preview.block')) : null, body.factors.map((f) => h('th', factorName(f))))),
      h(
        'tbody',
        result.runs.map((run) =>
          h(
            'tr',
            { class: run.outside_range ? 'outside' : '', dataset: { std: run.std_order } },
            h('td', run.std_order),
            h('td', run.run_order),
            blocks ? h('td', run.block) : null,
            body.factors.map((f) => h('td', settingText(f, run.settings[f.key]))),
          ),
        ),
      ),
    )),
  );
}

// A rotatable (or orthogonal, spherical) CCD puts its axial runs at ±α beyond the typed low–high: say how far, per
// factor, before the study is created, and offer the face-centred design that stays inside (α = 1).
function outsideNotice(result, factors) {
  const spans = factors
    .map((f) => {
      const xs = result.runs.map((r) => r.settings[f.key]).filter(Number.isFinite);
      const lo = Math.min(...xs);
      const hi = Math.max(...xs);
      if (lo >= f.low - 1e-12 && hi <= f.high + 1e-12) return null;
      return t('preview.outside_factor', { name: factorName(f), lo: settingText(f, lo), hi: settingText(f, hi), low: settingText(f, f.low), high: settingText(f, f.high) });
    })
    .filter(Boolean);
  return h(
    'div.notice.warn',
    { dataset: { preview: 'outside' } },
    h('p', t('preview.outside', { n: result.outside_range }), ' ', t('preview.outside_why', { alpha: num(result.design.alpha, 4) })),
    spans.length ? h('ul', spans.map((text) => h('li', text))) : null,
    h('button.secondary', { type: 'button', name: 'use-face-centred', dataset: { action: 'face-centred' } }, t('preview.use_face_centred')),
  );
}

// An admin hands a phone a sign-in link: a new token (POST /tokens, its secret shown this once) in the link's
// fragment, which the phone reads once and removes from its address bar.
function phoneLinkForm() {
  const name = input('link-name', { required: true, placeholder: t('link.name_hint'), autocomplete: 'off' });
  const role = h('select', { name: 'link-role' }, ['field', 'read'].map((r) => h('option', { value: r }, t(`role.${r}`))));
  const remember = input('link-remember', { type: 'checkbox', checked: true });
  const out = h('div.link-out', { 'aria-live': 'polite' });
  const form = h(
    'form.card.phone-link',
    { name: 'phone-link', novalidate: true },
    h('h2', t('link.title')),
    h('p.muted', t('link.explain')),
    h('div.row', field('link.name', name), field('link.role', role), field('link.remember', remember, 'inline'), h('button', { type: 'submit', name: 'create-link' }, t('link.create'))),
    out,
  );
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    clear(out);
    if (!name.value.trim()) {
      put(out, h('p.notice.error', t('link.need_name')));
      return;
    }
    try {
      const token = await api.post('/tokens', { name: name.value.trim(), role: role.value });
      const link = signInLink(location.href, token.token, remember.checked);
      const box = h('input.link-text', { name: 'link-text', readonly: true, value: link, 'aria-label': t('link.title'), onfocus: (e) => e.target.select() });
      put(
        out,
        h('p.notice.ok', { dataset: { state: 'link-created', tokenName: token.name } }, t('link.created', { name: token.name, role: t(`role.${token.role}`) })),
        box,
        h('button.secondary', { type: 'button', name: 'copy-link', onclick: () => navigator.clipboard && navigator.clipboard.writeText(link).catch(() => box.select()) }, t('link.copy')),
      );
    } catch (error) {
      put(out, errorBox(error));
    }
  });
  return form;
}

function createForm() {
  const factors = h('div.rows');
  const responses = h('div.rows');
  const addFactor = rowsOf(factors, factorRow);
  const addResponse = rowsOf(responses, responseRow);
  addFactor();
  addResponse();
  const designType = select('design-type', kDesigns, 'design', 'box_behnken');
  const ccdOnly = h(
    'div.row.ccd-only',
    field('design.alpha', select('alpha', kAlphas, 'alpha', 'rotatable')),
    field('design.alpha_value', input('alpha-value', { type: 'number', step: 'any', min: 0 })),
    field('design.fraction', h('select', { name: 'fraction' }, h('option', { value: 'full' }, t('fraction.full')), h('option', { value: 'half' }, t('fraction.half')))),
  );
  const latinOnly = h(
    'div.row.latin-only',
    field('design.points', input('points', { type: 'number', min: 2, max: 50, step: 1, value: 12 })),
    h('p.muted', { dataset: { hint: 'latin' } }, t('design.latin_hint')),
  );
  const showCcd = () => {
    ccdOnly.hidden = designType.value !== 'central_composite';
    latinOnly.hidden = designType.value !== 'maximin_latin_hypercube';
  };
  designType.addEventListener('change', showCcd);
  showCcd();
  const preview = h('div.preview-box');
  const status = h('div.status', { 'aria-live': 'polite' });
  const form = h(
    'form.card.create',
    { name: 'create-study', novalidate: true },
    h('h2', t('create.title')),
    h('div.row', field('studies.name', input('name', { required: true })), field('create.notes', input('notes'))),
    h('h3', t('create.factors')),
    factors,
    h('button.secondary', { type: 'button', name: 'add-factor', onclick: () => addFactor() }, t('create.add_factor')),
    h('h3', t('create.responses')),
    responses,
    h('button.secondary', { type: 'button', name: 'add-response', onclick: () => addResponse() }, t('create.add_response')),
    h('h3', t('create.design')),
    h(
      'div.row',
      field('design.type', designType),
      field('design.centre_points', input('centre-points', { type: 'number', min: 0, step: 1, value: 5 })),
      field('design.replicates', input('replicates', { type: 'number', min: 1, step: 1, value: 1 })),
      field('create.model', select('model', kModels, 'model', 'quadratic')),
      field('design.randomize', input('randomize', { type: 'checkbox' }), 'inline'),
      field('design.seed', input('seed', { type: 'number', min: 0, step: 1, value: 1 })),
    ),
    ccdOnly,
    latinOnly,
    h(
      'div.row',
      h('button.secondary', { type: 'button', name: 'preview', onclick: () => showPreview() }, t('create.preview')),
      h('button', { type: 'submit', name: 'create' }, t('create.submit')),
    ),
    status,
    preview,
  );
  // The latest request wins: an older answer arriving late is dropped.
  let previewTimer = null;
  let previewRequest = 0;
  async function showPreview() {
    clearTimeout(previewTimer);
    const request = ++previewRequest;
    if (!preview.childNodes.length) put(preview, h('p.muted', t('preview.loading')));
    const table = await previewTable(readForm(form));
    if (request === previewRequest) put(clear(preview), table);
  }
  const schedulePreview = (event) => {
    if (event.target.closest('[data-row=response]') || ['name', 'notes', 'model'].includes(event.target.name)) return;
    clearTimeout(previewTimer);
    previewTimer = setTimeout(showPreview, kPreviewDelayMs);
  };
  preview.addEventListener('click', (event) => {
    if (!event.target.closest('[data-action=face-centred]')) return;
    form.elements.alpha.value = 'face_centred';
    showPreview();
  });
  form.addEventListener('input', schedulePreview);
  form.addEventListener('change', schedulePreview);
  form.addEventListener('submit', async (event) => {
    event.preventDefault();
    clear(status);
    clearTimeout(previewTimer);
    const body = readForm(form);
    try {
      const study = await api.post('/studies', body);
      location.hash = `#/s/${study.id}/run`;
    } catch (error) {
      put(status, errorBox(error));
      if (error.problem && error.problem.pointer) put(status, h('p.pointer', t('error.field', { pointer: error.problem.pointer })));
    }
  });
  return form;
}
