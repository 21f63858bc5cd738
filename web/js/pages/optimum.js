// Optimum and next runs: one headline answer — the recommendation (GET /suggestions' `recommended`: the best setting
// under the model that picks the next runs, the logit surface for a proportion) with its CI/PI and flags — then, for
// comparison, the quadratic model's own optimum
// per response as Design-Expert reports it and the desirability answer, a prediction form, and the suggestion list;
// one click puts a suggestion on the run sheet.
import * as api from '../api.js';
import { h, clear, put } from '../dom.js';
import { num, settingText } from '../format.js';
import { getLang, t } from '../i18n.js';
import { newClientId } from '../queue.js';
import { cachedGet, cachedSince, loadStudy, rememberAdopted, selectRunOnSheet } from '../study_data.js';
import { canField } from '../session.js';
import { cachedNotice, emptyState, errorBox, factorName } from '../ui.js';

const interval = (pair) => (Array.isArray(pair) ? `${num(pair[0], 4)} … ${num(pair[1], 4)}` : '—');
const actualOf = (settings) => (settings && settings.actual ? settings.actual : settings || {});

function flagList(flags) {
  const on = Object.entries(flags || {}).filter(([, v]) => v === true).map(([k]) => k);
  if (!on.length) return h('span.muted', t('optimum.no_flags'));
  return h('ul.flags', on.map((k) => h('li.warn', { dataset: { flag: k } }, t(`flag.${k}`))));
}

function settingsTable(factors, settings) {
  const actual = actualOf(settings);
  return h(
    'table.data.compact',
    h('tbody', factors.map((f) => h('tr', { dataset: { factor: f.key } }, h('th', factorName(f)), h('td.num', settingText(f, actual[f.key]))))),
  );
}

export async function render(ctx) {
  const { root, studyId, queue } = ctx;
  const head = h('div');
  const recommendedBox = h('section.card.headline', { dataset: { section: 'recommended' } });
  const optimumBox = h('section.card', { dataset: { section: 'optimum' } });
  const predictBox = h('section.card', { dataset: { section: 'predict' } });
  const suggestBox = h('section.card', { dataset: { section: 'suggestions' } });
  put(root, head, recommendedBox, suggestBox, optimumBox, predictBox);
  let study = null;

  async function load() {
    try {
      const studyResult = await loadStudy(studyId);
      study = studyResult.data;
      const [optimum, suggestions] = await Promise.all([
        // family=gaussian: the least-squares optima and the desirability (a proportion's default is its logit surface).
        cachedGet('optimum', studyId, `/studies/${studyId}/optimum?family=gaussian`),
        cachedGet('suggestions', studyId, `/studies/${studyId}/suggestions?count=5`),
      ]);
      const at = cachedSince(studyResult, optimum, suggestions);
      put(clear(head), h('h1', t('optimum.title'), ' · ', study.name), at !== null ? cachedNotice(at, () => load()) : null);
      // The suggestions' own recommendation (their family's model), so the headline and the next runs agree.
      const s = suggestions.data || {};
      drawRecommended('recommended' in s ? s.recommended : optimum.data.recommended);
      drawOptimum(optimum.data);
      drawSuggestions(api.listOf(suggestions.data, 'suggestions'));
      if (!predictBox.childNodes.length) drawPredict();
    } catch (error) {
      put(clear(optimumBox), errorBox(error), h('button.secondary', { type: 'button', name: 'retry-load', onclick: () => load() }, t('cache.retry')));
    }
  }

  // The one answer to act on: what the suggestions' model (the quadratic trend plus a smooth residual fitted to every
  // trial, or a proportion's logit surface) predicts best now. Its intervals come from the same model as the next runs.
  function drawRecommended(r) {
    put(clear(recommendedBox), h('h2', t('optimum.recommended')));
    if (!r) {
      put(recommendedBox, emptyState('optimum.no_recommendation', 'optimum.no_recommendation_detail'));
      return;
    }
    const def = targetResponse();
    const unit = def ? def.unit || '' : '';
    put(
      recommendedBox,
      h(
        'div.optimum.recommended',
        { dataset: { rule: r.rule } },
        settingsTable(study.factors, r.settings),
        h('p.big-number', { dataset: { predicted: r.predicted } }, num(r.predicted, 4), h('small', ` ${unit}`)),
        h(
          'dl.stats',
          h('div', h('dt', t('optimum.se')), h('dd', num(r.se, 4))),
          h('div', h('dt', t('optimum.ci')), h('dd', interval(r.ci))),
          h('div', h('dt', t('optimum.pi')), h('dd', interval(r.pi))),
        ),
        r.clipped ? h('p.muted', t('optimum.clipped')) : null,
        flagList(r.flags),
        h('p.muted', t('optimum.recommended_basis', { trend: r.trend || '' })),
        r.explanation && getLang() === 'en' ? h('p.muted', r.explanation) : null,
      ),
    );
  }

  // The response the recommendation is about: the study's only response, or the first with a goal.
  function targetResponse() {
    const withGoal = study.responses.filter((r) => r.goal && r.goal !== 'none');
    if (withGoal.length >= 2) return { key: 'desirability', unit: '' };
    return withGoal[0] || study.responses[0];
  }

  function drawOptimum(optimum) {
    put(clear(optimumBox), h('h2', t('optimum.model_optimum')), h('p.muted', t('optimum.model_optimum_note')));
    const optima = optimum.model_optima || [];
    if (!optima.length) {
      put(optimumBox, emptyState('optimum.none', 'optimum.none_detail', { responses: (optimum.not_estimable || []).join(', ') }));
      return;
    }
    const columns = h('div.columns');
    for (const o of optima) {
      const def = study.responses.find((r) => r.key === o.response) || { key: o.response };
      put(columns, 
        h(
          'div.optimum',
          { dataset: { response: o.response } },
          h('h3', factorName(def), ' · ', t(`goal.${o.goal}`)),
          settingsTable(study.factors, o.settings),
          h('p.big-number', { dataset: { predicted: o.predicted } }, num(o.predicted, 4), h('small', ` ${def.unit || ''}`)),
          h(
            'dl.stats',
            h('div', h('dt', t('optimum.se')), h('dd', num(o.se, 4))),
            h('div', h('dt', t('optimum.ci')), h('dd', interval(o.ci))),
            h('div', h('dt', t('optimum.pi')), h('dd', interval(o.pi))),
          ),
          flagList(o.flags),
        ),
      );
    }
    const desirability = optimum.desirability;
    put(columns, 
      h(
        'div.optimum.desirability',
        h('h3', t('optimum.desirability')),
        desirability && (desirability.solutions || []).length
          ? [
              settingsTable(study.factors, desirability.solutions[0].settings),
              h('p', t('optimum.d_value', { d: num(desirability.solutions[0].desirability, 4) })),
              desirability.capped ? h('p.warn', t('flag.desirability_capped')) : null,
            ]
          : h('p.muted', t('optimum.no_desirability')),
      ),
    );
    put(optimumBox, columns, optimum.method ? h('p.muted', t('optimum.method', { method: '' }), h('span', { lang: 'en' }, optimum.method)) : null); // the server's English
  }

  // English shows the server's sentence; other languages a sentence built from the suggestion's own fields.
  function explanationOf(s) {
    if (getLang() === 'en') return s.explanation;
    return t(`explain.${s.reason}`, { run: s.run_order ?? '', ei: num(s.expected_improvement ?? 0, 3) });
  }

  function drawSuggestions(list) {
    put(clear(suggestBox), h('h2', t('optimum.suggestions')));
    if (!list.length) {
      put(suggestBox, emptyState('optimum.no_suggestions', 'optimum.no_suggestions_detail'));
      return;
    }
    put(suggestBox, 
      h(
        'ol.suggestions',
        list.map((s, index) =>
          h(
            'li',
            { dataset: { reason: s.reason, index } },
            h('strong', t(`reason.${s.reason}`)),
            ' — ',
            study.factors.map((f) => `${f.label || f.key} ${settingText(f, actualOf(s.settings)[f.key])}`).join(', '),
            s.predicted !== undefined ? h('span', ` · ${t('optimum.predicted_short', { value: num(s.predicted, 4) })}`) : null,
            s.pi ? h('span', ` · ${t('optimum.pi')} ${interval(s.pi)}`) : null,
            s.explanation ? h('p.muted', { title: s.explanation }, explanationOf(s)) : null,
            canField() ? h('button', { type: 'button', name: 'use-suggestion', onclick: (event) => use(s, event.target.closest('li')) }, t('optimum.use')) : null,
          ),
        ),
      ),
    );
  }

  // A planned run is selected on the sheet; any other suggestion is added to the plan (POST /runs, through the
  // offline queue with a client_id, so a click without network is sent once when it returns) and opened there.
  async function use(s, item) {
    if (s.run_id) {
      selectRunOnSheet(studyId, s.run_id);
      location.hash = `#/s/${studyId}/run`;
      return;
    }
    const button = item.querySelector('button[name=use-suggestion]');
    button.disabled = true;
    const coded = Object.values((s.settings && s.settings.coded) || {});
    const body = { kind: 'run', settings: actualOf(s.settings), reason: s.reason, client_id: newClientId() };
    if (s.reason === 'relocate' || coded.some((c) => Math.abs(c) > 1)) body.allow_outside = true;
    const result = await queue.add(studyId, body);
    const mine = result.results.find((r) => r.client_id === body.client_id);
    if (mine && mine.error) {
      queue.discard(body.client_id); // refused for good: shown here, not left in the run sheet's queue
      button.disabled = false;
      put(item, errorBox(mine.error));
      return;
    }
    if (mine && mine.stored) {
      rememberAdopted(studyId, mine.stored.id, s.reason);
      selectRunOnSheet(studyId, mine.stored.id);
    }
    location.hash = `#/s/${studyId}/run`;
  }

  function drawPredict() {
    const inputs = study.factors.map((f) => h('input', { name: `predict-${f.key}`, type: 'number', step: 'any', value: (f.low + f.high) / 2 }));
    const out = h('div.prediction', { 'aria-live': 'polite' });
    const form = h(
      'form',
      { name: 'predict' },
      h('h2', t('optimum.predict')),
      h('div.row', study.factors.map((f, i) => h('label.field', h('span', factorName(f)), inputs[i]))),
      h('button', { type: 'submit' }, t('optimum.predict_button')),
      out,
    );
    form.addEventListener('submit', async (event) => {
      event.preventDefault();
      clear(out);
      try {
        const settings = Object.fromEntries(study.factors.map((f, i) => [f.key, Number(inputs[i].value)]));
        const result = await api.post(`/studies/${studyId}/predict`, { settings });
        const rows = result.predictions || [];
        if (!rows.length) put(out, h('p.muted', t('optimum.none')));
        for (const p of rows) {
          put(out, h('p', { dataset: { response: p.response } }, `${p.response}: ${num(p.predicted, 5)} · ${t('optimum.ci')} ${interval(p.ci)} · ${t('optimum.pi')} ${interval(p.pi)} · `, flagList(p.flags)));
        }
      } catch (error) {
        put(out, errorBox(error));
      }
    });
    put(clear(predictBox), form);
  }

  let reloadTimer = null;
  ctx.page.onEvent = () => {
    clearTimeout(reloadTimer);
    reloadTimer = setTimeout(load, 200);
  };
  await load();
  return () => clearTimeout(reloadTimer);
}
