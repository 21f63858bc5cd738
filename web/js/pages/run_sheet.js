// Run sheet (phone first): the next planned run (design runs, then runs added from suggestions) in big type, the
// result form, the offline queue (results, and suggestions adopted without network), and the state of every run.
// Submissions go through the SubmissionQueue, so nothing entered is lost offline.
import { post } from '../api.js';
import { h, clear, put } from '../dom.js';
import { num } from '../format.js';
import { t } from '../i18n.js';
import { newClientId } from '../queue.js';
import { adoptedReasons, isRunItem, loadRuns, loadStudy, settingsOf, takeSelectedRun } from '../study_data.js';
import { emptyState, errorBox, factorName, field } from '../ui.js';

const kOperatorKey = 'fieldtune.operator';
const kCrewLeaseSeconds = 1800; // a claim taken from the sheet: half an hour for a crew to do the run

export async function render(ctx) {
  const { root, studyId, queue } = ctx;
  const view = { study: null, runs: [], cached: false, selected: takeSelectedRun(studyId), message: null };
  const top = h('div');
  const card = h('section.card.next-run');
  const queueBox = h('section.card.queue', { dataset: { section: 'queue' } });
  const runsBox = h('section.card.runs');
  const messageSlot = h('div.message', { 'aria-live': 'polite' });
  put(root, top, card, queueBox, runsBox);

  async function load() {
    try {
      const [study, runs] = await Promise.all([loadStudy(studyId), loadRuns(studyId)]);
      view.study = study.data;
      view.runs = runs.runs;
      view.cached = study.cached || runs.cached;
    } catch (error) {
      put(clear(top), errorBox(error));
      return;
    }
    draw();
  }

  const queuedIds = () => new Set(queue.pending(studyId).filter((item) => !isRunItem(item)).map((item) => item.body.run_id));
  // Suggestions adopted without network, waiting in the queue to be added to the plan.
  const queuedRuns = () => queue.pending(studyId).filter(isRunItem);

  // A run of the sheet: 'suggested' when it was added after the design (the server's source "added" and reason; from
  // an older server, this phone's memory of the suggestions it adopted), else 'planned'.
  function withKind(r) {
    const reason = r.source ? (r.source === 'added' ? r.reason || 'manual' : '') : adoptedReasons(studyId)[r.id];
    return reason ? { ...r, kind: 'suggested', reason } : { ...r, kind: 'planned' };
  }

  // Runs to do, in run order (the design's, then those added from suggestions).
  function candidates() {
    const queued = queuedIds();
    return [...view.runs]
      .sort((a, b) => a.run_order - b.run_order)
      .filter((r) => r.status !== 'done' && !queued.has(r.id))
      .map(withKind);
  }

  function current() {
    const list = candidates();
    if (view.selected) {
      const chosen = view.runs.find((r) => r.id === view.selected);
      if (chosen) return withKind(chosen);
    }
    return list[0] || null;
  }

  function draw() {
    const study = view.study;
    const done = view.runs.filter((r) => r.status === 'done').length;
    const excluded = view.runs.filter((r) => r.status === 'excluded').length;
    put(clear(top), 
      h('h1', study.name, study.archived ? h('span.tag', t('studies.archived')) : null),
      h('p.progress', { dataset: { done, total: view.runs.length } }, t('run.progress', { done, total: view.runs.length })),
      view.cached ? h('p.notice', t('run.cached')) : null,
      excluded ? h('p.notice.warn', { dataset: { excludedRuns: excluded } }, t('run.excluded_runs', { n: excluded })) : null,
      study.archived ? null : h('button', { type: 'button', name: 'take-run', onclick: takeRun }, t('run.take')),
    );
    drawCard();
    drawQueue();
    drawRuns();
  }

  // The work queue: claims the next run for this crew (the operator name, else "dashboard"; the same name gets its
  // own claim back) and shows it.
  async function takeRun() {
    const client = localStorage.getItem(kOperatorKey) || 'dashboard';
    try {
      const run = await post(`/studies/${studyId}/runs:claim`, { client, lease_seconds: kCrewLeaseSeconds });
      view.selected = run.id;
      view.message = h('p.notice.ok', { dataset: { state: 'claimed', runId: run.id } }, t('run.taken', { run: run.run_order, client }));
      await load();
    } catch (error) {
      view.message = h('p.notice.error', { dataset: { state: 'claim-failed' } }, error.message);
      showMessage();
    }
  }

  // Who holds a run (the work queue), or nothing.
  const holder = (r) =>
    r.claimed_by ? h('span.holder', { title: t('run.lease_until', { time: r.lease_expires_at }) }, r.claimed_by) : '';

  // Rebuilds the card only when the run to show changes (or `force`): a live refresh must never wipe a result
  // that is being typed. The message slot is updated every time.
  function drawCard(force = false) {
    const run = current();
    const id = run ? String(run.id) : '';
    const sameRun = card.dataset.runId === id && card.dataset.kind === (run ? run.kind : '') && card.querySelector('form.result');
    if (force || !sameRun) {
      clear(card);
      card.dataset.runId = id;
      card.dataset.kind = run ? run.kind : '';
      if (!run) {
        put(card, emptyState('run.all_done', 'run.all_done_detail'), messageSlot);
        return showMessage();
      }
      const factors = view.study.factors;
      const settings = settingsOf(run, factors);
      const title =
        run.kind !== 'suggested'
          ? t('run.planned_title', { run: run.run_order, std: run.std_order })
          : run.reason === 'manual'
            ? t('run.manual_title', { run: run.run_order })
            : t('run.suggested_title', { reason: t(`reason.${run.reason}`), run: run.run_order });
      put(
        card,
        h('h2', title, run.status === 'done' ? h('span.tag.done', t('status.done')) : null),
        run.claimed_by ? h('p.notice.held', t('run.held_by', { client: run.claimed_by, time: run.lease_expires_at })) : null,
        h(
          'dl.settings',
          factors.map((f, i) =>
            h('div.setting', { dataset: { factor: f.key, value: settings[i] } }, h('dt', factorName(f)), h('dd', num(settings[i], 6), h('small', f.unit || ''))),
          ),
        ),
        resultForm(run),
        messageSlot,
      );
    }
    showMessage();
  }

  function showMessage() {
    put(clear(messageSlot), view.message);
  }

  function responseInput(resp) {
    const valueInput = h('input', { name: `value-${resp.key}`, type: 'number', step: 'any', inputmode: 'decimal', required: true });
    const successes = h('input', { name: `successes-${resp.key}`, type: 'number', min: 0, step: 1, inputmode: 'numeric' });
    const attempts = h('input', { name: `attempts-${resp.key}`, type: 'number', min: 1, step: 1, inputmode: 'numeric', value: 100 });
    const mode = h(
      'select',
      { name: `mode-${resp.key}` },
      h('option', { value: 'value' }, t('run.mode_value')),
      h('option', { value: 'count' }, t('run.mode_count')),
    );
    const valueBox = h('div.value-box', field('run.value', valueInput, 'big'));
    const countBox = h('div.count-box', field('run.successes', successes, 'big'), h('span.of', t('run.of')), field('run.attempts', attempts, 'big'));
    const sync = () => {
      valueBox.hidden = mode.value !== 'value';
      countBox.hidden = mode.value !== 'count';
    };
    mode.addEventListener('change', sync);
    sync();
    return h('fieldset.response', { dataset: { response: resp.key } }, h('legend', factorName(resp)), mode, valueBox, countBox);
  }

  function readResponses(form) {
    const out = {};
    for (const resp of view.study.responses) {
      const mode = form.elements[`mode-${resp.key}`].value;
      if (mode === 'value') {
        const text = form.elements[`value-${resp.key}`].value.trim();
        if (text === '') continue;
        out[resp.key] = Number(text);
      } else {
        const s = form.elements[`successes-${resp.key}`].value.trim();
        const a = form.elements[`attempts-${resp.key}`].value.trim();
        if (s === '' || a === '') continue;
        out[resp.key] = { successes: Number(s), attempts: Number(a) };
      }
    }
    return out;
  }

  function resultForm(run) {
    const operator = h('input', { name: 'operator', value: localStorage.getItem(kOperatorKey) || '', autocomplete: 'name' });
    const notes = h('textarea', { name: 'notes', rows: 2 });
    const form = h(
      'form.result',
      { name: 'result', novalidate: true },
      view.study.responses.map(responseInput),
      h('div.row', field('run.operator', operator), field('run.notes', notes)),
      h('button.big', { type: 'submit', name: 'submit-result' }, t('run.submit')),
    );
    form.addEventListener('submit', async (event) => {
      event.preventDefault();
      const responses = readResponses(form);
      if (!Object.keys(responses).length) {
        view.message = h('p.notice.error', { dataset: { state: 'invalid' } }, t('run.need_value'));
        showMessage();
        return;
      }
      localStorage.setItem(kOperatorKey, operator.value.trim());
      const body = { responses, operator: operator.value.trim(), notes: notes.value.trim(), client_id: newClientId() };
      view.lastClientId = body.client_id;
      body.run_id = run.id;
      view.selected = null;
      const label = t('run.run_short', { run: run.run_order });
      view.message = h('p.notice', { dataset: { state: 'sending' } }, t('run.sending', { label }));
      // The queue keeps the client_id and the body until the server has it.
      form.querySelector('button[type=submit]').disabled = true;
      showMessage();
      const result = await queue.add(studyId, body);
      const mine = result.results.find((r) => r.client_id === body.client_id);
      if (mine && mine.stored) {
        view.message = h('p.notice.ok', { dataset: { state: 'saved', trialId: mine.stored.id } }, t('run.saved', { label, id: mine.stored.id }));
        await load();
      } else if (mine && mine.error) {
        view.message = h('p.notice.error', { dataset: { state: 'rejected' } }, t('run.rejected', { label, detail: mine.error.message }));
        draw();
      } else {
        view.message = h('p.notice.warn', { dataset: { state: 'queued' } }, t('run.queued', { label }));
        draw();
      }
      form.querySelector('button[type=submit]').disabled = false; // when the same form stays on screen
    });
    return form;
  }

  function drawQueue() {
    clear(queueBox);
    const items = queue.pending(studyId);
    queueBox.dataset.count = items.length;
    put(queueBox, h('h2', t('queue.title', { n: items.length })));
    if (!items.length) {
      put(queueBox, h('p.muted', t('queue.empty')));
      return;
    }
    put(queueBox, 
      h('p', t('queue.explain')),
      h(
        'ul.queue-list',
        items.map((item) =>
          h(
            'li',
            { dataset: { clientId: item.body.client_id, state: item.state } },
            h('code', item.body.client_id.slice(0, 8)),
            ' ',
            isRunItem(item) ? t('run.adopted_queued', { reason: t(`reason.${item.body.reason}`) }) : t('run.run_short', { run: runOrderOf(item.body.run_id) }),
            ' · ',
            Object.entries(isRunItem(item) ? item.body.settings : item.body.responses)
              .map(([k, v]) => `${k} = ${typeof v === 'object' ? `${v.successes}/${v.attempts}` : v}`)
              .join(', '),
            ' · ',
            item.state === 'rejected' ? t('queue.rejected') : t('queue.waiting'),
            item.state === 'rejected' ? h('small.error', ` ${item.error}`) : item.error ? h('small.muted', ` · ${t('queue.no_network')}`) : null,
            item.state === 'rejected'
              ? h('button.secondary', { type: 'button', onclick: () => queue.discard(item.body.client_id) }, t('queue.discard'))
              : null,
          ),
        ),
      ),
      h('button.secondary', { type: 'button', name: 'send-now', onclick: () => queue.flush() }, t('queue.send_now')),
    );
  }

  const runOrderOf = (id) => (view.runs.find((r) => r.id === id) || {}).run_order || id;

  function drawRuns() {
    clear(runsBox);
    const factors = view.study.factors;
    const queued = queuedIds();
    const waiting = queuedRuns();
    put(runsBox, h('h2', t('run.all_runs')));
    if (!view.runs.length && !waiting.length) {
      put(runsBox, emptyState('run.no_runs', 'run.no_runs_detail'));
      return;
    }
    const row = (plain) => {
      const r = withKind(plain);
      const status = queued.has(r.id) ? 'queued' : r.status || 'pending';
      return h(
        'tr',
        { dataset: { runId: r.id, status, kind: r.kind }, class: view.selected === r.id ? 'selected' : '', onclick: () => select(r.id) },
        h('td', r.kind === 'suggested' ? `★ ${r.run_order}` : r.run_order),
        h('td', r.kind === 'suggested' ? t(`reason.${r.reason}`) : r.std_order),
        settingsOf(r, factors).map((x) => h('td', num(x, 5))),
        h('td', h(`span.status.${status}`, t(`status.${status}`))),
        h('td.held', holder(r)),
      );
    };
    // An adopted suggestion still in the queue: shown, not yet a run (it has no id before the server adds it).
    const waitingRow = (item) =>
      h(
        'tr',
        { dataset: { clientId: item.body.client_id, status: 'queued', kind: 'suggested' } },
        h('td', '★'),
        h('td', t(`reason.${item.body.reason}`)),
        factors.map((f) => h('td', num(item.body.settings[f.key], 5))),
        h('td', h('span.status.queued', t('status.queued'))),
        h('td.held'),
      );
    put(runsBox, 
      h(
        'div.scroll',
        h(
          'table.data.runs-table',
          h('thead', h('tr', h('th', t('runs.run')), h('th', t('runs.std')), factors.map((f) => h('th', factorName(f))), h('th', t('runs.status')), h('th', t('runs.held_by')))),
          h('tbody', [...view.runs].sort((a, b) => a.run_order - b.run_order).map(row), waiting.map(waitingRow)),
        ),
      ),
    );
  }

  function select(id) {
    view.selected = id;
    view.message = null;
    drawCard(true);
    drawRuns();
    card.scrollIntoView({ behavior: 'smooth', block: 'start' });
  }

  const stopQueue = queue.onChange(() => {
    if (!view.study) return;
    drawQueue();
    drawRuns();
  });
  let reloadTimer = null;
  ctx.page.onEvent = () => {
    clearTimeout(reloadTimer);
    reloadTimer = setTimeout(load, 200);
  };
  // A result queued offline and sent later (on 'online', the periodic retry, or "Send now") is confirmed here.
  const stopSent = queue.onSent(({ client_id: clientId, study_id: sid, stored }) => {
    if (sid !== studyId) return;
    // Also after a reload (the page that typed it is gone): any queued result of this study that reaches the server.
    if (stored && stored.std_order !== undefined) {
      view.message = h('p.notice.ok', { dataset: { state: 'run-added', runId: stored.id } }, t('run.adopted_sent', { run: stored.run_order }));
    } else if (clientId === view.lastClientId || !view.message || view.message.dataset.state !== 'sending') {
      view.message = h('p.notice.ok', { dataset: { state: 'saved', trialId: stored.id } }, t('run.sent_later', { id: stored.id }));
    }
    clearTimeout(reloadTimer);
    reloadTimer = setTimeout(load, 100);
  });
  const onOnline = () => queue.flush();
  window.addEventListener('online', onOnline);
  await load();
  return () => {
    stopQueue();
    stopSent();
    clearTimeout(reloadTimer);
    window.removeEventListener('online', onOnline);
  };
}
