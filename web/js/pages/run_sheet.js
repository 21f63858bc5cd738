// Run sheet (phone first): the next planned run (design runs, then runs added from suggestions) in big type, the
// result form, the offline queue (results, and suggestions adopted without network), and the state of every run.
// Submissions go through the SubmissionQueue, so nothing entered is lost offline.
import * as api from '../api.js';
import { h, clear, put } from '../dom.js';
import { num, settingText } from '../format.js';
import { t } from '../i18n.js';
import { newClientId } from '../queue.js';
import { adoptedReasons, cachedSince, isRunItem, loadRuns, loadStudy, settingsOf, takeSelectedRun } from '../study_data.js';
import { canField } from '../session.js';
import { cachedNotice, emptyState, errorBox, factorName, field, scrollBox, showToast } from '../ui.js';

const kOperatorKey = 'fieldtune.operator';
const kCrewLeaseSeconds = 1800; // a claim taken from the sheet: half an hour for a crew to do the run
const kPredictWaitMs = 3000; // a submit waits this long for the run's prediction interval, then saves without it

// "45 %" or "45/100 (45 %)": a response as the toast and the messages print it.
function responseShown(resp, v) {
  const unit = resp.unit ? ` ${resp.unit}` : '';
  if (v && typeof v === 'object') return `${v.successes}/${v.attempts} (${num((100 * v.successes) / v.attempts, 4)}${unit})`;
  return `${num(v, 6)}${unit}`;
}

// The value a response's bounds and interval are checked on (a count as its percentage when the unit is %).
function comparable(resp, v) {
  if (v && typeof v === 'object') return resp.unit === '%' || resp.max_value === 100 ? (100 * v.successes) / v.attempts : null;
  return v;
}

export async function render(ctx) {
  const { root, studyId, queue } = ctx;
  const view = { study: null, runs: [], cached: false, selected: takeSelectedRun(studyId), message: null };
  const top = h('div');
  const card = h('section.card.next-run');
  const queueBox = h('section.card.queue', { dataset: { section: 'queue' } });
  const runsBox = h('section.card.runs');
  const messageSlot = h('div.message', { 'aria-live': 'polite' });
  put(root, top, card, queueBox, runsBox);
  const intervals = new Map(); // run id -> promise of POST /predict's answer at the run

  async function load() {
    intervals.clear(); // a new result changes the model, and with it the intervals
    try {
      const [study, runs] = await Promise.all([loadStudy(studyId), loadRuns(studyId)]);
      view.study = study.data;
      view.runs = runs.runs;
      view.cached = study.cached || runs.cached;
      view.cachedAt = cachedSince(study, runs);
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
      view.cached ? cachedNotice(view.cachedAt, () => load()) : null,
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
      const run = await api.post(`/studies/${studyId}/runs:claim`, { client, lease_seconds: kCrewLeaseSeconds });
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
      card.dataset.runOrder = run ? run.run_order : '';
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
            h('div.setting', { dataset: { factor: f.key, value: settings[i] } }, h('dt', factorName(f)), h('dd', settingText(f, settings[i]), h('small', f.unit || ''))),
          ),
        ),
        resultForm(run),
        removable(run) ? removeControl(run) : null,
        messageSlot,
      );
    }
    showMessage();
  }

  // An added run (an adopted suggestion) that nobody has run or holds can go off the sheet again (DELETE, audited).
  const removable = (run) =>
    canField() && !view.study.archived && run.source === 'added' && run.status === 'pending' && !(run.trial_ids || []).length && !run.claimed_by;

  function removeControl(run) {
    const box = h('div.remove-run', { dataset: { section: 'remove-run' } });
    const ask = () =>
      put(
        clear(box),
        h('p', t('run.remove_ask', { run: run.run_order })),
        h(
          'div.row',
          h('button.danger', { type: 'button', name: 'remove-run-yes', onclick: remove }, t('run.remove_yes')),
          h('button.secondary', { type: 'button', name: 'remove-run-no', onclick: idle }, t('run.remove_no')),
        ),
      );
    const idle = () => put(clear(box), h('button.secondary', { type: 'button', name: 'remove-run', onclick: ask }, t('run.remove')));
    async function remove() {
      try {
        await api.del(`/studies/${studyId}/runs/${run.id}`);
        view.selected = null;
        showToast(t('run.removed_toast', { run: run.run_order }), { state: 'run-removed', data: { runId: run.id } });
        await load();
      } catch (error) {
        idle();
        view.message = h('p.notice.error', { role: 'alert', dataset: { state: 'remove-refused', problem: (error.problem && error.problem.state) || '' } }, t('run.remove_failed', { run: run.run_order, detail: error.message }));
        showMessage();
      }
    }
    idle();
    return box;
  }

  function showMessage() {
    put(clear(messageSlot), view.message);
  }

  function responseInput(resp) {
    const valueInput = h('input', {
      name: `value-${resp.key}`,
      type: 'number',
      step: 'any',
      inputmode: 'decimal',
      required: true,
      min: Number.isFinite(resp.min_value) ? resp.min_value : null,
      max: Number.isFinite(resp.max_value) ? resp.max_value : null,
    });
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
    return h('fieldset.response', { dataset: { response: resp.key } }, h('legend', factorName(resp)), field('run.mode', mode), valueBox, countBox);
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

  // A plain reason when a value is outside its response's physical bounds (or a count is impossible), else ''.
  function boundsProblem(responses) {
    for (const resp of view.study.responses) {
      const v = responses[resp.key];
      if (v === undefined) continue;
      const name = resp.label || resp.key;
      if (typeof v === 'object') {
        if (!(Number.isInteger(v.successes) && Number.isInteger(v.attempts) && v.attempts >= 1 && v.successes >= 0 && v.successes <= v.attempts)) {
          return t('run.bad_count', { name, successes: v.successes, attempts: v.attempts });
        }
        continue;
      }
      if (!Number.isFinite(v)) return t('run.not_a_number', { name });
      const lo = Number.isFinite(resp.min_value) ? resp.min_value : -Infinity;
      const hi = Number.isFinite(resp.max_value) ? resp.max_value : Infinity;
      if (v < lo || v > hi) {
        return t('run.out_of_bounds', { name, value: num(v, 6), min: Number.isFinite(lo) ? num(lo, 6) : '−∞', max: Number.isFinite(hi) ? num(hi, 6) : '∞', unit: resp.unit || '' });
      }
    }
    return '';
  }

  // The current model's 95 % prediction interval at a run (POST /predict), asked once per run and model version.
  function intervalsFor(run) {
    const key = String(run.id);
    if (!intervals.has(key)) {
      const settings = Object.fromEntries(view.study.factors.map((f, i) => [f.key, settingsOf(run, view.study.factors)[i]]));
      intervals.set(
        key,
        api.post(`/studies/${studyId}/predict`, { settings }).then((r) => r.predictions || []).catch(() => []),
      );
    }
    return intervals.get(key);
  }

  // Values outside the model's prediction interval at this run: [{name, value, lo, hi}] for "unusual — save anyway?".
  async function unusualValues(run, responses) {
    if (!navigator.onLine) return [];
    const timeout = new Promise((resolve) => setTimeout(() => resolve([]), kPredictWaitMs));
    const predictions = await Promise.race([intervalsFor(run), timeout]);
    const out = [];
    for (const resp of view.study.responses) {
      const p = predictions.find((x) => x.response === resp.key);
      const v = comparable(resp, responses[resp.key]);
      if (!p || !Array.isArray(p.pi) || !Number.isFinite(p.pi[0]) || !Number.isFinite(p.pi[1]) || !Number.isFinite(v)) continue; // no model yet
      if (v < p.pi[0] || v > p.pi[1]) out.push({ name: resp.label || resp.key, value: num(v, 6), lo: num(p.pi[0], 3), hi: num(p.pi[1], 3), unit: resp.unit || '' });
    }
    return out;
  }

  // Undo of a save (this session): the trial is excluded with a reason (nothing is ever deleted).
  async function undo(trialId, run) {
    try {
      await api.post(`/studies/${studyId}/trials/${trialId}:exclude`, { reason: t('run.undo_reason') });
      showToast(t('run.undone_toast', { run: run.run_order }), { state: 'undone', data: { trialId } });
      view.selected = run.id;
      await load();
    } catch (error) {
      showToast(t('run.undo_failed', { detail: error.message }), { state: 'undo-failed', kind: 'error' });
    }
  }

  function resultForm(run) {
    const operator = h('input', { name: 'operator', value: localStorage.getItem(kOperatorKey) || '', autocomplete: 'name' });
    const notes = h('textarea', { name: 'notes', rows: 2 });
    intervalsFor(run); // asked now, so the check on submit does not wait
    const form = h(
      'form.result',
      { name: 'result', novalidate: true },
      view.study.responses.map(responseInput),
      h('div.row', field('run.operator', operator), field('run.notes', notes)),
      h('button.big', { type: 'submit', name: 'submit-result' }, t('run.submit')),
    );
    let confirmed = false; // "save anyway" was chosen for these values
    form.addEventListener('input', () => {
      confirmed = false;
    });
    form.addEventListener('submit', async (event) => {
      event.preventDefault();
      const responses = readResponses(form);
      if (!Object.keys(responses).length) {
        view.message = h('p.notice.error', { dataset: { state: 'invalid' } }, t('run.need_value'));
        showMessage();
        return;
      }
      // Outside the response's physical bounds: refused here, in plain words, and never queued.
      const refusal = boundsProblem(responses);
      if (refusal) {
        view.message = h('p.notice.error', { role: 'alert', dataset: { state: 'refused' } }, refusal);
        showMessage();
        return;
      }
      const button = form.querySelector('button[type=submit]');
      button.disabled = true;
      const unusual = confirmed ? [] : await unusualValues(run, responses);
      button.disabled = false;
      if (unusual.length) {
        view.message = h(
          'div.notice.warn',
          { role: 'alert', dataset: { state: 'unusual' } },
          h('p', unusual.map((u) => t('run.unusual', u)).join(' ')),
          h('p', h('strong', t('run.unusual_ask'))),
          h('div.row',
            h('button', { type: 'button', name: 'save-anyway', onclick: () => { confirmed = true; form.requestSubmit(); } }, t('run.save_anyway')),
            h('button.secondary', { type: 'button', name: 'change-value', onclick: () => { view.message = null; showMessage(); [...form.querySelectorAll('input[type=number]')].find((el) => el.offsetParent)?.focus(); } }, t('run.change_value')),
          ),
        );
        showMessage();
        return;
      }
      confirmed = false;
      localStorage.setItem(kOperatorKey, operator.value.trim());
      const body = { responses, operator: operator.value.trim(), notes: notes.value.trim(), client_id: newClientId() };
      view.lastClientId = body.client_id;
      body.run_id = run.id;
      const label = t('run.run_short', { run: run.run_order });
      view.message = h('p.notice', { dataset: { state: 'sending' } }, t('run.sending', { label }));
      // The queue keeps the client_id and the body until the server has it.
      button.disabled = true;
      showMessage();
      const result = await queue.add(studyId, body);
      button.disabled = false; // when the same form stays on screen
      const mine = result.results.find((r) => r.client_id === body.client_id);
      if (mine && mine.stored) {
        view.selected = null;
        view.message = null;
        const shown = view.study.responses.filter((r) => responses[r.key] !== undefined).map((r) => responseShown(r, responses[r.key])).join(', ');
        const trialId = mine.stored.id;
        showToast(t('run.saved_toast', { run: run.run_order, value: shown }), {
          state: 'saved',
          data: { trialId, runId: run.id },
          ms: 15000,
          action: { name: 'undo', label: t('run.undo'), onclick: () => undo(trialId, run) },
        });
        await load();
        card.scrollIntoView({ block: 'start' }); // the next run's title and settings, under the toast
      } else if (mine && mine.error) {
        // Refused by the server: out of the queue, the form and the typed value stay, the reason in plain words.
        queue.discard(body.client_id);
        view.selected = run.id;
        view.message = h('p.notice.error', { role: 'alert', dataset: { state: 'refused' } }, t('run.refused', { label, detail: mine.error.message }));
        showMessage();
      } else {
        view.selected = null;
        view.message = h('p.notice.warn', { dataset: { state: 'queued' } }, t('run.queued', { label }));
        draw();
      }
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
    const head = [t('runs.run'), t('runs.std'), ...factors.map(factorName), t('runs.status'), t('runs.held_by')];
    // A phone's run card names a factor by its letter and unit (the full names are on the card above).
    const short = [t('runs.run'), t('runs.std'), ...factors.map((f, i) => `${f.letter || String.fromCharCode(65 + i)}${f.unit ? ` (${f.unit})` : ''}`), t('runs.status'), t('runs.held_by')];
    const statusAt = 2 + factors.length; // then the holder (the work queue)
    const row = (plain) => {
      const r = withKind(plain);
      const status = queued.has(r.id) ? 'queued' : r.status || 'pending';
      return h(
        'tr',
        { dataset: { runId: r.id, status, kind: r.kind }, class: view.selected === r.id ? 'selected' : '', onclick: () => select(r.id) },
        // A button, so a keyboard or a screen reader picks the run too (the row's click is the mouse's shortcut).
        h('td', { dataset: { label: short[0] } }, h('button.row-pick', { type: 'button', name: 'pick-run', 'aria-label': t('run.pick', { run: r.run_order }) }, r.kind === 'suggested' ? `★ ${r.run_order}` : String(r.run_order))),
        h('td', { dataset: { label: short[1] } }, r.kind === 'suggested' ? t(`reason.${r.reason}`) : r.std_order),
        settingsOf(r, factors).map((x, i) => h('td', { dataset: { label: short[2 + i] } }, settingText(factors[i], x))),
        h('td', { dataset: { label: short[statusAt] } }, h(`span.status.${status}`, t(`status.${status}`))),
        h('td.held', { dataset: { label: short[statusAt + 1] } }, holder(r)),
      );
    };
    // An adopted suggestion still in the queue: shown, not yet a run (it has no id before the server adds it).
    const waitingRow = (item) =>
      h(
        'tr',
        { dataset: { clientId: item.body.client_id, status: 'queued', kind: 'suggested' } },
        h('td', { dataset: { label: short[0] } }, '★'),
        h('td', { dataset: { label: short[1] } }, t(`reason.${item.body.reason}`)),
        factors.map((f, i) => h('td', { dataset: { label: short[2 + i] } }, settingText(f, item.body.settings[f.key]))),
        h('td', { dataset: { label: short[statusAt] } }, h('span.status.queued', t('status.queued'))),
        h('td.held', { dataset: { label: short[statusAt + 1] } }),
      );
    put(runsBox,
      scrollBox(
        t('run.all_runs'),
        h(
          'table.data.runs-table.cards',
          h('thead', h('tr', head.map((label) => h('th', { scope: 'col' }, label)))),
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
