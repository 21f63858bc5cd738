// Results: the trial table (sort, filter, exclude/include with a reason, correct a value with If-Match), CSV export
// and import with the server's per-row report. Browser only.
import * as api from '../api.js';
import { h, clear, put } from '../dom.js';
import { num, settingText } from '../format.js';
import { t } from '../i18n.js';
import { cachedSince, loadRuns, loadStudy, loadTrials } from '../study_data.js';
import { canField } from '../session.js';
import { cachedNotice, emptyState, errorBox, factorName, field, scrollBox } from '../ui.js';

const responseText = (v) => (v && typeof v === 'object' ? `${v.successes}/${v.attempts} (${num(v.value, 4)})` : num(v, 6));
const responseNumber = (v) => (v && typeof v === 'object' ? v.value : v);

// The file name the server gives an export (Content-Disposition: filename*=UTF-8''… first, RFC 6266), else `fallback`.
export function downloadName(header, fallback) {
  const star = /filename\*=UTF-8''([^;]+)/i.exec(header || '');
  if (star) {
    try {
      const name = decodeURIComponent(star[1].trim());
      if (name && !/[\\/]/.test(name)) return name;
    } catch {
      // a malformed escape: the plain filename instead
    }
  }
  const plain = /filename="([^"]+)"/i.exec(header || '');
  return plain ? plain[1] : fallback;
}

export async function render(ctx) {
  const { root, studyId } = ctx;
  const view = { study: null, runs: [], trials: [], sort: { key: 'id', dir: 1 }, filter: '', state: 'all', open: null };
  const head = h('div');
  const tools = h('section.card.tools');
  const table = h('section.card.trials');
  put(root, head, tools, table);

  async function load() {
    try {
      const [study, runs, trials] = await Promise.all([loadStudy(studyId), loadRuns(studyId), loadTrials(studyId)]);
      view.study = study.data;
      view.runs = runs.runs;
      view.trials = trials.trials;
      view.cachedAt = cachedSince(study, runs, trials);
    } catch (error) {
      put(clear(head), errorBox(error), retryButton());
      return;
    }
    put(clear(head), h('h1', t('results.title'), ' · ', view.study.name), view.cachedAt !== null ? cachedNotice(view.cachedAt, () => load()) : null);
    if (!tools.childNodes.length) drawTools(); // once: a live reload must not wipe an import report or a typed filter
    drawTable();
  }

  const retryButton = () => h('button.secondary', { type: 'button', name: 'retry-load', onclick: () => load() }, t('cache.retry'));

  const runOrder = (id) => (view.runs.find((r) => r.id === id) || {}).run_order;

  function columns() {
    const s = view.study;
    return [
      { key: 'id', label: '#', value: (tr) => tr.id },
      { key: 'run', label: t('runs.run'), value: (tr) => runOrder(tr.run_id) ?? '—' },
      ...s.factors.map((f) => ({ key: `f:${f.key}`, label: factorName(f), value: (tr) => tr.settings[f.key], show: (v) => settingText(f, v) })),
      ...s.responses.map((r) => ({
        key: `r:${r.key}`,
        label: factorName(r),
        value: (tr) => responseNumber(tr.responses[r.key]),
        show: (_, tr) => (tr.responses[r.key] === undefined ? '—' : responseText(tr.responses[r.key])),
      })),
      { key: 'operator', label: t('run.operator'), value: (tr) => tr.operator || '' },
      { key: 'notes', label: t('run.notes'), value: (tr) => tr.notes || '', cls: 'notes' },
      { key: 'created_at', label: t('results.time'), value: (tr) => tr.created_at || '' },
      { key: 'state', label: t('runs.status'), value: (tr) => (tr.excluded ? 'excluded' : 'active') },
    ];
  }

  function visible() {
    const cols = columns();
    const needle = view.filter.toLowerCase();
    const rows = view.trials.filter((tr) => {
      if (view.state === 'active' && tr.excluded) return false;
      if (view.state === 'excluded' && !tr.excluded) return false;
      if (!needle) return true;
      return cols.some((c) => String(c.value(tr)).toLowerCase().includes(needle)) || (tr.exclusion_reason || '').toLowerCase().includes(needle);
    });
    const col = cols.find((c) => c.key === view.sort.key) || cols[0];
    return rows.sort((a, b) => {
      const x = col.value(a);
      const y = col.value(b);
      const cmp = typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y));
      return cmp * view.sort.dir;
    });
  }

  function drawTools() {
    const filter = h('input', { name: 'filter', type: 'search', value: view.filter, placeholder: t('results.filter_hint') });
    filter.addEventListener('input', () => {
      view.filter = filter.value;
      drawTable();
    });
    const state = h(
      'select',
      { name: 'state-filter' },
      ['all', 'active', 'excluded'].map((s) => h('option', { value: s, selected: view.state === s }, t(`results.show_${s}`))),
    );
    state.addEventListener('change', () => {
      view.state = state.value;
      drawTable();
    });
    const file = h('input', { type: 'file', name: 'import-file', accept: '.csv,text/csv' });
    const report = h('div.import-report', { 'aria-live': 'polite' });
    put(clear(tools), 
      h('div.row', field('results.filter', filter), field('results.state', state)),
      h(
        'div.row',
        h('button.secondary', { type: 'button', name: 'export', onclick: () => exportCsv(report) }, t('results.export')),
        field('results.import_file', file),
        h('button.secondary', { type: 'button', name: 'import', onclick: () => importCsv(file, report) }, t('results.import')),
      ),
      report,
    );
  }

  async function exportCsv(report) {
    clear(report);
    try {
      const response = await fetch(`${api.kApiBase}/studies/${studyId}/export.csv`, { headers: api.authHeaders() });
      if (!response.ok) throw new api.ApiError(response.status, await response.json().catch(() => null));
      const blob = await response.blob();
      const name = downloadName(response.headers.get('Content-Disposition'), `study-${studyId}.csv`);
      const link = h('a', { href: URL.createObjectURL(blob), download: name }, t('results.download'));
      put(report, link);
      link.click();
    } catch (error) {
      put(report, errorBox(error));
    }
  }

  async function importCsv(file, report) {
    clear(report);
    if (!file.files.length) {
      put(report, h('p.notice.error', t('results.choose_file')));
      return;
    }
    try {
      const text = await file.files[0].text();
      const out = await api.post(`/studies/${studyId}/import`, text, { contentType: 'text/csv' });
      put(report, h('p.notice.ok', { dataset: { imported: out.imported } }, t('results.imported', { n: out.imported, replayed: out.replayed || 0 })));
      await load();
    } catch (error) {
      put(report, errorBox(error));
      const errors = (error.problem && error.problem.errors) || [];
      if (errors.length) {
        put(report, 
          h(
            'table.data.compact.import-errors',
            h('thead', h('tr', h('th', t('results.row')), h('th', t('results.column')), h('th', t('results.problem')))),
            h('tbody', errors.map((e) => h('tr', h('td', e.row || '—'), h('td', e.column || '—'), h('td', e.detail)))),
          ),
        );
      }
    }
  }

  function drawTable() {
    clear(table);
    if (!view.trials.length) {
      put(table, emptyState('results.empty', 'results.empty_detail'));
      return;
    }
    const cols = columns();
    const rows = visible();
    const excluded = view.trials.filter((tr) => tr.excluded).length;
    put(table, h('p', t('results.count', { n: view.trials.length, excluded, shown: rows.length })));
    if (excluded === view.trials.length) put(table, h('p.notice.warn', t('results.all_excluded')));
    // Sort headers are buttons (keyboard and screen readers), with aria-sort on the sorted column.
    const sortHead = (c) =>
      h(
        'th',
        {
          class: 'sortable',
          scope: 'col',
          dataset: { sort: c.key },
          'aria-sort': view.sort.key === c.key ? (view.sort.dir > 0 ? 'ascending' : 'descending') : null,
        },
        h(
          'button',
          {
            type: 'button',
            onclick: () => {
              view.sort = { key: c.key, dir: view.sort.key === c.key ? -view.sort.dir : 1 };
              drawTable();
              table.querySelector(`th[data-sort="${CSS.escape(c.key)}"] button`)?.focus();
            },
          },
          c.label,
          view.sort.key === c.key ? (view.sort.dir > 0 ? ' ▲' : ' ▼') : '',
        ),
      );
    const field = canField(); // exclude, include and correct need the field role
    put(table,
      scrollBox(
        t('results.table'),
        h(
          'table.data.trial-table',
          h('thead', h('tr', cols.map(sortHead), field ? h('th.pin', { scope: 'col' }, t('results.actions')) : null)),
          h(
            'tbody',
            rows.map((tr) => [
              h(
                'tr',
                { dataset: { trialId: tr.id, excluded: tr.excluded ? 'true' : 'false' }, class: tr.excluded ? 'excluded' : '' },
                cols.map((c) =>
                  h('td', { dataset: { col: c.key }, class: c.cls || null, title: c.cls === 'notes' && tr.notes ? tr.notes : null }, c.key === 'state' ? stateCell(tr) : c.show ? c.show(c.value(tr), tr) : c.value(tr)),
                ),
                field
                  ? h(
                      'td.pin',
                      h(
                        'div.actions',
                        h('button.secondary', { type: 'button', name: tr.excluded ? 'include' : 'exclude', onclick: () => openForm(tr.id, tr.excluded ? 'include' : 'exclude') }, t(tr.excluded ? 'results.include' : 'results.exclude')),
                        h('button.secondary', { type: 'button', name: 'correct', onclick: () => openForm(tr.id, 'correct') }, t('results.correct')),
                      ),
                    )
                  : null,
              ),
              view.open && view.open.id === tr.id ? h('tr.edit', h('td', { colspan: cols.length + 1 }, editForm(tr, view.open.kind))) : null,
            ]),
          ),
        ),
      ),
    );
  }

  function stateCell(tr) {
    if (!tr.excluded) return h('span.status.done', t('results.active'), tr.correction_reason ? h('small', ` · ${t('results.corrected')}: ${tr.correction_reason}`) : null);
    return h('span.status.excluded', t('status.excluded'), tr.exclusion_reason ? h('small', ` · ${tr.exclusion_reason}`) : null);
  }

  function openForm(id, kind) {
    view.open = view.open && view.open.id === id && view.open.kind === kind ? null : { id, kind };
    drawTable();
  }

  function editForm(tr, kind) {
    const reason = h('input', { name: 'reason', required: true });
    const status = h('div.status');
    // A count (successes of attempts) is corrected as a count, a value as a value.
    const inputs = kind === 'correct'
      ? view.study.responses.map((r) => {
          const v = tr.responses[r.key];
          if (v && typeof v === 'object') {
            return h(
              'span.row',
              field('run.successes', h('input', { name: `correct-${r.key}-successes`, type: 'number', min: 0, step: 1, value: v.successes })),
              field('run.attempts', h('input', { name: `correct-${r.key}-attempts`, type: 'number', min: 1, step: 1, value: v.attempts })),
            );
          }
          return field('results.new_value', h('input', { name: `correct-${r.key}`, type: 'number', step: 'any', value: v === undefined ? '' : v }));
        })
      : [];
    const form = h(
      'form.inline-edit',
      { name: `${kind}-form` },
      h('strong', t(`results.${kind}_title`, { id: tr.id })),
      inputs,
      field('results.reason', reason),
      h('button', { type: 'submit', name: `confirm-${kind}` }, t(`results.${kind}`)),
      h('button.secondary', { type: 'button', onclick: () => openForm(tr.id, kind) }, t('action.cancel')),
      status,
    );
    form.addEventListener('submit', async (event) => {
      event.preventDefault();
      clear(status);
      if (!reason.value.trim()) {
        put(status, h('p.notice.error', t('results.need_reason')));
        return;
      }
      try {
        if (kind === 'correct') {
          const responses = {};
          for (const r of view.study.responses) {
            const count = form.elements[`correct-${r.key}-successes`];
            if (count) {
              responses[r.key] = { successes: Number(count.value), attempts: Number(form.elements[`correct-${r.key}-attempts`].value) };
              continue;
            }
            const text = form.elements[`correct-${r.key}`].value.trim();
            if (text !== '') responses[r.key] = Number(text);
          }
          const body = { responses, operator: tr.operator || '', notes: tr.notes || '', reason: reason.value.trim() };
          if (tr.run_id) body.run_id = tr.run_id;
          else body.settings = tr.settings;
          if (tr.outside_region) body.allow_outside = true;
          await api.request('PUT', `/studies/${studyId}/trials/${tr.id}`, { body, headers: { 'If-Match': `"${tr.version}"` } });
        } else {
          await api.post(`/studies/${studyId}/trials/${tr.id}:${kind}`, { reason: reason.value.trim() });
        }
        view.open = null;
        await load();
      } catch (error) {
        put(status, errorBox(error));
        if (error.status === 409 || error.status === 412) put(status, h('p', t('results.stale')));
      }
    });
    return form;
  }

  let reloadTimer = null;
  ctx.page.onEvent = () => {
    if (view.open) return; // do not redraw under an open form
    clearTimeout(reloadTimer);
    // Checked again when the timer fires: a form opened in the meantime keeps what the user typed.
    reloadTimer = setTimeout(() => { if (!view.open) load(); }, 200);
  };
  await load();
  return () => clearTimeout(reloadTimer);
}
