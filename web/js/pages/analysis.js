// Analysis: ANOVA with significance (and, for a proportion, the binomial surface's analysis of deviance beside it), fit statistics with plain-language warnings, coefficients, equations,
// contribution ranking, canonical analysis, diagnostics plots and the response surface (contour and 3D) for any
// pair of factors with the others on sliders. Updates live on model events. Browser only.
import * as api from '../api.js';
import { h, clear, put } from '../dom.js';
import { equationText, fixed, modelWarnings, num, pValue, settingText, significance, termCount } from '../format.js';
import { t } from '../i18n.js';
import * as plots from '../plots.js';
import { plotGrid, surfacePath, toActual, toCoded } from '../surface.js';
import { cachedGet, cachedSince, loadStudy, loadTrials } from '../study_data.js';
import { cachedNotice, emptyState, errorBox, factorName, field, scrollBox } from '../ui.js';

const kPlotConfig = { responsive: true, displaylogo: false };
const kSurfaceSteps = 41; // grid points per axis of GET /surface, for the contour and the 3D surface
const kSurfaceDelayMs = 120; // a slider's drag asks the server again after this pause
// Plotly from web/vendor/ under a content-hashed name (scripts/install-web.sh; served gzip-precompressed and
// immutable), named by vendor/assets.json; the npm path when the vendor copy is missing.
const kAssets = 'vendor/assets.json';
const kPlotlyFallback = 'node_modules/plotly.js-dist-min/plotly.min.js'; // installed by npm ci in web/ (pinned)

async function plotlySrc() {
  try {
    const response = await fetch(kAssets);
    if (response.ok) return (await response.json()).plotly || kPlotlyFallback;
  } catch {
    // offline without a cached copy: the fallback path may still be in the service worker's cache
  }
  return kPlotlyFallback;
}

// Plotly (4.8 MB, 1.5 MB gzipped) is loaded only for a model that has plots, so the phone's run sheet and a new
// study's analysis never download it.
let plotlyLoading = null;
function loadPlotly() {
  if (window.Plotly) return Promise.resolve(window.Plotly);
  if (!plotlyLoading) {
    plotlyLoading = plotlySrc().then(
      (src) =>
        new Promise((resolve, reject) => {
          const script = document.createElement('script');
          script.src = src;
          script.onload = () => resolve(window.Plotly);
          script.onerror = () => {
            plotlyLoading = null;
            script.remove();
            reject(new Error(`cannot load ${src}`));
          };
          document.head.append(script);
        }),
    );
  }
  return plotlyLoading;
}

// "A^2" -> "A²"; with factors, "A" -> "A-omega" (Design-Expert's source names).
export function termLabel(term, factors) {
  const pretty = term.replace(/\^2/g, '²').replace(/\^3/g, '³');
  if (/^[A-Z]$/.test(term) && factors) {
    const f = factors[term.charCodeAt(0) - 65];
    if (f) return `${term}-${f.label || f.key}`;
  }
  return pretty;
}

function sourceLabel(source, factors) {
  const known = ['model', 'block', 'residual', 'lack_of_fit', 'pure_error', 'total'];
  return known.includes(source) ? t(`anova.${source}`) : termLabel(source, factors);
}

// Whether `key` of `study` is a success rate: declared kind proportion, or every trial that has it gives counts.
function isProportion(study, key, trials) {
  const def = study.responses.find((r) => r.key === key);
  if (def && def.kind === 'proportion') return true;
  const values = trials.filter((tr) => !tr.excluded && tr.responses && tr.responses[key] != null).map((tr) => tr.responses[key]);
  return values.length > 0 && values.every((v) => typeof v === 'object' && v.attempts > 0);
}

export async function render(ctx) {
  const { root, studyId } = ctx;
  const view = { study: null, response: null, analysis: null, trials: [], optimum: null, surface: null, etag: '' };
  const head = h('div');
  const body = h('div.analysis');
  put(root, head, body);

  let loading = false;
  async function load() {
    loading = true;
    try {
      const studyResult = await loadStudy(studyId);
      const study = studyResult.data;
      view.study = study;
      if (!view.response || !study.responses.some((r) => r.key === view.response)) view.response = study.responses[0].key;
      const [analysis, trials, optimum] = await Promise.all([
        // The per-run diagnostics (residual plots) are only in the body when asked for (computed once per version).
        // family=gaussian: the least-squares (Design-Expert) analysis, which a proportion's default is not.
        cachedGet(`model.${view.response}`, studyId, `/studies/${studyId}/model?response=${encodeURIComponent(view.response)}&include=diagnostics&family=gaussian`),
        loadTrials(studyId),
        cachedGet('optimum', studyId, `/studies/${studyId}/optimum?family=gaussian`).catch(() => null),
      ]);
      view.analysis = analysis.data;
      view.trials = trials.trials;
      // A success rate (declared a proportion, or every trial given as successes out of attempts): the quasi-binomial
      // logit surface's analysis of deviance goes beside the ANOVA (GET /model?family=quasibinomial).
      view.deviance = null;
      if (isProportion(study, view.response, view.trials)) {
        const path = `/studies/${studyId}/model?response=${encodeURIComponent(view.response)}&family=quasibinomial`;
        const binomial = await cachedGet(`binomial.${view.response}`, studyId, path).catch(() => null);
        view.deviance = binomial && binomial.data && binomial.data.estimable ? binomial.data : null;
      }
      view.optimum = optimum && optimum.data;
      view.cachedAt = cachedSince(studyResult, analysis, trials);
      loading = false;
    } catch (error) {
      loading = false;
      put(clear(body), errorBox(error), h('button.secondary', { type: 'button', name: 'retry-load', onclick: () => load() }, t('cache.retry')));
      return;
    }
    if (!body.isConnected) return; // the page was left (or re-rendered, e.g. a language switch) while loading
    drawHead();
    drawBody();
  }

  function drawHead() {
    const select = h(
      'select',
      { name: 'response' },
      view.study.responses.map((r) => h('option', { value: r.key, selected: r.key === view.response }, factorName(r))),
    );
    select.addEventListener('change', () => {
      view.response = select.value;
      load();
    });
    put(clear(head), 
      h(
        'div.row.between',
        h('h1', t('analysis.title'), ' · ', view.study.name),
        view.study.responses.length > 1 ? field('analysis.response', select) : null,
      ),
      h('p.muted', { dataset: { modelVersion: view.analysis.version } }, t('analysis.version', { version: view.analysis.version, n: view.analysis.n ?? 0 })),
      view.cachedAt !== null ? cachedNotice(view.cachedAt, () => load()) : null,
    );
  }

  function missingState() {
    const a = view.analysis;
    const total = view.trials.length;
    const excluded = view.trials.filter((tr) => tr.excluded).length;
    const k = view.study.factors.length;
    const needed = termCount(view.study.model || 'quadratic', k);
    const params = { n: a.n ?? 0, needed, total, excluded, model: t(`model.${view.study.model || 'quadratic'}`), detail: a.detail || '' };
    if (total === 0) return emptyState('analysis.no_trials', 'analysis.no_trials_detail', params, h('a.button', { href: `#/s/${studyId}/run` }, t('nav.run')));
    if (excluded === total) return emptyState('analysis.all_excluded', 'analysis.all_excluded_detail', params, h('a.button', { href: `#/s/${studyId}/results` }, t('nav.results')));
    return emptyState('analysis.not_estimable', 'analysis.not_estimable_detail', params, h('p.muted', a.detail || ''));
  }

  function drawBody() {
    const a = view.analysis;
    clear(body);
    if (!a.estimable) {
      put(body, missingState());
      return;
    }
    const factors = a.factors && a.factors.length ? a.factors : view.study.factors;
    put(body, 
      warningsCard(a),
      view.deviance ? h('div.pair', { dataset: { section: 'anova-deviance' } }, anovaCard(a, factors), devianceCard(view.deviance, factors)) : anovaCard(a, factors),
      fitCard(a),
      coefficientsCard(a, factors),
      equationCard(a),
      contributionCard(a),
      canonicalCard(a, factors),
      diagnosticsCard(a),
      surfaceCard(a, factors),
    );
    drawPlots(a);
  }

  function warningsCard(a) {
    const own = modelWarnings(a);
    const server = a.warnings || [];
    const card = h('section.card.warnings', { dataset: { section: 'warnings' } }, h('h2', t('analysis.warnings')));
    if (!own.length && !server.length) put(card, h('p.ok', t('analysis.no_warnings')));
    put(card, 
      h('ul', own.map((w) => h('li.warn', { dataset: { warning: w.key } }, t(w.key, w.params)))),
      server.length ? h('details', h('summary', t('analysis.server_notes', { n: server.length })), h('ul', { lang: 'en' }, server.map((w) => h('li', w)))) : null, // the server's own sentences
    );
    return card;
  }

  // A table of tests, one row per source: its label, the numeric columns ([key, header, decimals]; decimals null for an
  // integer), the p-value and its significance badge. `source` names the row (data-source), `strong` marks it.
  function testTable(cls, rows, { source, label, columns, strong = () => false }) {
    const heads = ['anova.source', ...columns.map(([, head]) => head), 'anova.p', 'anova.significance'];
    return h(
      `table.data.${cls}`,
      h('thead', h('tr', heads.map((k) => h('th', t(k))))),
      h(
        'tbody',
        rows.map((r) => {
          const sig = significance(r.p);
          return h(
            'tr',
            { dataset: { source: source(r) }, class: strong(r) ? 'strong' : '' },
            h('td', label(r)),
            ...columns.map(([key, , decimals]) => h('td.num', { dataset: { col: key } }, decimals == null ? r[key] : fixed(r[key], decimals))),
            h('td.num', { dataset: { col: 'p' } }, pValue(r.p)),
            h('td', sig ? h(`span.sig.${sig}`, t(`sig.${sig}`)) : ''),
          );
        }),
      ),
    );
  }

  function anovaCard(a, factors) {
    return h(
      'section.card',
      { dataset: { section: 'anova' } },
      h('h2', t('analysis.anova')),
      h('p.muted', t('analysis.anova_note')),
      scrollBox(
        t('analysis.anova'),
        testTable('anova', a.anova || [], {
          source: (r) => r.source,
          label: (r) => sourceLabel(r.source, factors),
          strong: (r) => r.source === 'model' || r.source === 'total',
          columns: [['ss', 'anova.ss', 2], ['df', 'anova.df', null], ['ms', 'anova.ms', 2], ['f', 'anova.f', 2]],
        }),
      ),
    );
  }

  function devianceCard(b, factors) {
    const f = b.fit || {};
    const o = b.optimum;
    return h(
      'section.card',
      { dataset: { section: 'deviance' } },
      h('h2', t('analysis.deviance')),
      h('p.read-which', { dataset: { readWhich: 'binomial' } }, t('analysis.deviance_read')),
      scrollBox(
        t('analysis.deviance'),
        testTable('deviance', b.deviance_table || [], {
          source: (r) => r.term,
          label: (r) => termLabel(r.term, factors),
          columns: [['deviance', 'deviance.deviance', 2], ['df', 'anova.df', null], ['lr_chisq', 'deviance.lr_chisq', 2], ['f', 'anova.f', 2]],
        }),
      ),
      h(
        'dl.stats',
        [
          ['dispersion', fixed(f.dispersion, 3)],
          ['deviance_r2', fixed(f.deviance_r2, 4)],
          ['residual', `${fixed(f.deviance, 2)} / ${f.df_residual}`],
          ['optimum', o ? `${fixed(o.rate, 1)} % (${fixed(o.ci_low, 1)}–${fixed(o.ci_high, 1)} %)` : '—'],
        ].map(([key, text]) => h('div', { dataset: { stat: key } }, h('dt', t(`deviance.${key}`)), h('dd', text))),
      ),
    );
  }

  function fitCard(a) {
    const f = a.fit || {};
    const items = [
      ['std_dev', fixed(f.std_dev, 2)],
      ['mean', fixed(f.mean, 2)],
      ['cv_pct', fixed(f.cv_pct, 2)],
      ['r2', fixed(f.r2, 4)],
      ['adj_r2', fixed(f.adj_r2, 4)],
      ['pred_r2', fixed(f.pred_r2, 4)],
      ['press', fixed(f.press, 2)],
      ['adeq_precision', fixed(f.adeq_precision, 3)],
    ];
    return h(
      'section.card',
      { dataset: { section: 'fit' } },
      h('h2', t('analysis.fit')),
      h('dl.stats', items.map(([key, text]) => h('div', { dataset: { stat: key } }, h('dt', t(`fit.${key}`)), h('dd', text)))),
      h('p.muted', t('analysis.fit_note')),
    );
  }

  function coefficientsCard(a, factors) {
    return h(
      'section.card',
      { dataset: { section: 'coefficients' } },
      h('h2', t('analysis.coefficients')),
      scrollBox(
        t('analysis.coefficients'),
        h(
          'table.data',
          h('thead', h('tr', ['coef.term', 'coef.estimate', 'coef.se', 'coef.ci', 'coef.t', 'coef.p', 'coef.vif'].map((k) => h('th', t(k))))),
          h(
            'tbody',
            (a.coefficients || []).map((c) =>
              h(
                'tr',
                { dataset: { term: c.term } },
                h('td', c.term === 'Intercept' ? t('coef.intercept') : termLabel(c.term, factors)),
                h('td.num', num(c.estimate, 5)),
                h('td.num', num(c.std_error, 4)),
                h('td.num', `${num(c.ci_low, 4)} … ${num(c.ci_high, 4)}`),
                h('td.num', fixed(c.t, 2)),
                h('td.num', pValue(c.p)),
                h('td.num', fixed(c.vif, 2)),
              ),
            ),
          ),
        ),
      ),
    );
  }

  function equationCard(a) {
    const eq = a.equation || {};
    return h(
      'section.card',
      { dataset: { section: 'equation' } },
      h('h2', t('analysis.equations')),
      h('h3', t('analysis.coded')),
      h('pre.equation', { dataset: { equation: 'coded' }, title: eq.coded || '' }, equationText(eq.coded)),
      h('h3', t('analysis.actual')),
      h('pre.equation', { dataset: { equation: 'actual' }, title: eq.actual || '' }, equationText(eq.actual)),
      h('p.muted', t('analysis.equation_note')),
    );
  }

  // A contribution row names its factor by key (or letter): show the label as the user typed it.
  function nameOf(factor) {
    const f = view.study.factors.find((x) => x.key === factor || x.letter === factor);
    return f ? f.label || f.key : factor;
  }

  function contributionCard(a) {
    const rows = [...(a.contribution || [])].sort((x, y) => x.rank - y.rank);
    return h(
      'section.card',
      { dataset: { section: 'contribution' } },
      h('h2', t('analysis.contribution')),
      rows.length
        ? h(
            'table.data.compact.wrap-cells',
            h('thead', h('tr', h('th', t('contribution.rank')), h('th', t('contribution.factor')), h('th', 'K'))),
            h('tbody', rows.map((c) => h('tr', { dataset: { factor: c.factor } }, h('td', c.rank), h('td', nameOf(c.factor)), h('td.num', fixed(c.k, 2))))),
          )
        : h('p.muted', t('analysis.no_contribution')),
      rows.length ? h('p', t('analysis.ranking', { order: rows.map((c) => nameOf(c.factor)).join(' > ') })) : null,
      h('p.muted', t('analysis.contribution_note')),
    );
  }

  function canonicalCard(a, factors) {
    const c = a.canonical;
    const card = h('section.card', { dataset: { section: 'canonical' } }, h('h2', t('analysis.canonical')));
    if (!c) return put(card, h('p.muted', t('analysis.no_canonical'))), card;
    put(card, 
      h('p', { dataset: { nature: c.nature } }, t('canonical.nature_line', { nature: t(`nature.${c.nature}`) }), ' ', c.inside_region ? t('canonical.inside') : t('canonical.outside')),
      h(
        'table.data.compact',
        h('thead', h('tr', h('th', t('canonical.factor')), h('th', t('canonical.coded')), h('th', t('canonical.actual')))),
        h('tbody', factors.map((f, i) => h('tr', h('td', factorName(f)), h('td.num', num(c.stationary_point.coded[i], 4)), h('td.num', settingText(f, c.stationary_point.actual[i]))))),
      ),
      h('p', t('canonical.predicted', { value: num(c.predicted, 5) })),
      h('p', t('canonical.eigenvalues', { values: (c.eigenvalues || []).map((v) => num(v, 5)).join(', ') })),
    );
    return card;
  }

  function diagnosticsCard(a) {
    const ready = (a.diagnostics || []).length > 0;
    return h(
      'section.card.plots',
      { dataset: { section: 'diagnostics' } },
      h('h2', t('analysis.diagnostics')),
      ready
        ? h('div.plot-grid', h('div.plot', { id: 'plot-pred-actual' }), h('div.plot', { id: 'plot-resid-run' }), h('div.plot', { id: 'plot-normal' }))
        : h('p.muted', t('analysis.no_diagnostics')),
    );
  }

  function surfaceCard(a, factors) {
    const k = factors.length;
    const card = h('section.card.plots', { dataset: { section: 'surface' } }, h('h2', t('analysis.surface')));
    if (k < 2) return put(card, h('p.muted', t('analysis.surface_one_factor'))), card;
    const s = view.surface && view.surface.k === k ? view.surface : { k, i: 0, j: 1, held: new Array(k).fill(0) };
    view.surface = s;
    const pick = (name, value) =>
      h('select', { name }, factors.map((f, m) => h('option', { value: m, selected: m === value }, `${f.letter || String.fromCharCode(65 + m)}: ${factorName(f)}`)));
    const xs = pick('surface-x', s.i);
    const ys = pick('surface-y', s.j);
    const sliders = h('div.sliders');
    const drawSliders = () => {
      clear(sliders);
      factors.forEach((f, m) => {
        if (m === s.i || m === s.j) return;
        const out = h('output', `${settingText(f, toActual(f, s.held[m]))} ${f.unit || ''}`);
        const slider = h('input', { type: 'range', min: -1, max: 1, step: 0.05, value: s.held[m], name: `hold-${f.key}` });
        slider.addEventListener('input', () => {
          s.held[m] = Number(slider.value);
          out.textContent = `${settingText(f, toActual(f, s.held[m]))} ${f.unit || ''}`;
          drawSurface(a, factors);
        });
        put(sliders, h('label.slider', h('span', t('analysis.hold', { factor: factorName(f) })), slider, out));
      });
      if (!sliders.childNodes.length) put(sliders, h('p.muted', t('analysis.no_held')));
    };
    const change = () => {
      let i = Number(xs.value);
      let j = Number(ys.value);
      if (i === j) j = (i + 1) % k;
      s.i = i;
      s.j = j;
      ys.value = String(j);
      drawSliders();
      drawSurface(a, factors);
    };
    xs.addEventListener('change', change);
    ys.addEventListener('change', change);
    const atOptimum = h('button.secondary', { type: 'button', name: 'hold-optimum' }, t('analysis.hold_at_optimum'));
    atOptimum.addEventListener('click', () => {
      const o = optimumPoint(factors);
      if (!o) return;
      factors.forEach((f, m) => {
        s.held[m] = Math.max(-1, Math.min(1, toCoded(f, o.settings[m])));
      });
      drawSliders();
      drawSurface(a, factors);
    });
    drawSliders();
    put(card, 
      h('div.row', field('analysis.x_factor', xs), field('analysis.y_factor', ys), optimumPoint(factors) ? atOptimum : null),
      sliders,
      h('div.plot-grid.two', h('div.plot.tall', { id: 'plot-contour' }), h('div.plot.tall', { id: 'plot-surface' })),
    );
    return card;
  }

  function optimumPoint(factors) {
    const optima = (view.optimum && view.optimum.model_optima) || [];
    const o = optima.find((x) => x.response === view.response);
    if (!o || !o.settings) return null;
    const actual = o.settings.actual || o.settings;
    return { settings: factors.map((f) => actual[f.key]), predicted: o.predicted };
  }

  function trialPoints(factors) {
    return view.trials
      .filter((tr) => !tr.excluded && tr.responses[view.response] !== undefined)
      .map((tr) => {
        const v = tr.responses[view.response];
        return { settings: factors.map((f) => tr.settings[f.key]), value: typeof v === 'object' ? v.value : v };
      });
  }

  // The surface grid comes from the server (GET /surface: the live model's predicted mean, by core); debounced while
  // a slider moves, the latest request wins, and offline the plots say so.
  let surfaceTimer = null;
  let surfaceRequest = 0;
  function drawSurface(a, factors) {
    clearTimeout(surfaceTimer);
    surfaceTimer = setTimeout(() => fetchSurface(factors), kSurfaceDelayMs);
  }

  // One surface request and redraw at a time: slider moves during one are coalesced into a single next one.
  let surfaceBusy = false;
  let surfaceAgain = false;
  async function fetchSurface(factors) {
    if (surfaceBusy) {
      surfaceAgain = true;
      return;
    }
    surfaceBusy = true;
    try {
      await fetchSurfaceOnce(factors);
    } finally {
      surfaceBusy = false;
    }
    if (surfaceAgain) {
      surfaceAgain = false;
      fetchSurface(factors);
    }
  }

  async function fetchSurfaceOnce(factors) {
    if (!window.Plotly || !view.surface) return;
    const s = view.surface;
    const request = ++surfaceRequest;
    const c = document.getElementById('plot-contour');
    const d = document.getElementById('plot-surface');
    let grid;
    try {
      if (!navigator.onLine) throw new TypeError('offline');
      const path = surfacePath(studyId, { response: view.response, factors, i: s.i, j: s.j, heldCoded: s.held, steps: kSurfaceSteps });
      grid = plotGrid(await api.get(path));
    } catch (error) {
      if (request !== surfaceRequest) return;
      for (const el of [c, d]) {
        if (!el) continue;
        if (window.Plotly.purge) window.Plotly.purge(el);
        clear(el);
        put(el, error instanceof api.ApiError ? errorBox(error) : h('p.notice', { dataset: { surface: 'offline' } }, t('analysis.surface_offline')));
      }
      return;
    }
    if (request !== surfaceRequest || !body.isConnected) return;
    const responseDef = view.study.responses.find((r) => r.key === view.response) || { key: view.response };
    const common = {
      grid,
      factors,
      i: s.i,
      j: s.j,
      heldCoded: s.held,
      points: trialPoints(factors),
      optimum: optimumPoint(factors),
      labels: { response: factorName(responseDef), designPoints: t('plot.design_points'), optimum: t('plot.optimum') },
      compact: (c ? c.clientWidth : 0) < 480, // a phone: the colour bar goes under the contour, thin
    };
    const contour = plots.responseSurface({ ...common, kind: 'contour', labels: { ...common.labels, title: t('plot.contour') } });
    const surface = plots.responseSurface({ ...common, kind: 'surface', labels: { ...common.labels, title: t('plot.surface') } });
    for (const el of [c, d]) el?.querySelectorAll(':scope > .notice').forEach((n) => n.remove());
    if (c) window.Plotly.react(c, contour.data, contour.layout, kPlotConfig);
    if (d) window.Plotly.react(d, surface.data, surface.layout, kPlotConfig);
  }

  // Tables are drawn at once; the plots say "loading plots…" until Plotly (loaded only for an estimable model) is
  // there, and a model that changed meanwhile (a live event) is drawn instead of a stale one.
  let plotGeneration = 0;
  async function drawPlots(a) {
    if (!body.isConnected) return;
    const generation = ++plotGeneration;
    const plotEls = [...body.querySelectorAll('.plot')];
    if (!window.Plotly) for (const el of plotEls) put(clear(el), h('p.muted.plot-loading', { dataset: { plots: 'loading' } }, t('analysis.loading_plots')));
    try {
      await loadPlotly();
    } catch {
      if (generation !== plotGeneration || !body.isConnected) return;
      for (const el of plotEls) put(clear(el), h('p.notice', { dataset: { plots: 'missing' } }, t('analysis.no_plotly')));
      return;
    }
    if (generation !== plotGeneration || !body.isConnected) return; // left, or a newer model is being drawn
    for (const el of plotEls) el.querySelector(':scope > .plot-loading')?.remove();
    const diagnostics = a.diagnostics || [];
    const factors = a.factors && a.factors.length ? a.factors : view.study.factors;
    if (diagnostics.length) {
      const pa = plots.predictedVsActual(diagnostics, { title: t('plot.pred_actual'), actual: t('plot.actual'), predicted: t('plot.predicted'), runs: t('plot.runs') });
      const rr = plots.residualsVsRun(diagnostics, { title: t('plot.resid_run'), run: t('plot.run_order'), residual: t('plot.ext_residual') });
      const np = plots.normalPlot(diagnostics, { title: t('plot.normal'), residual: t('plot.ext_residual'), quantile: t('plot.normal_quantile') });
      window.Plotly.react('plot-pred-actual', pa.data, pa.layout, kPlotConfig);
      window.Plotly.react('plot-resid-run', rr.data, rr.layout, kPlotConfig);
      window.Plotly.react('plot-normal', np.data, np.layout, kPlotConfig);
    }
    if (factors.length >= 2) fetchSurface(factors);
  }

  let reloadTimer = null;
  ctx.page.onEvent = (event) => {
    if (event.event !== 'model') return;
    let version = null;
    try {
      version = JSON.parse(event.data).version;
    } catch {
      // keep-alive or malformed: reload anyway
    }
    if (view.analysis && version === view.analysis.version) return;
    if (!view.analysis && loading) return; // the first load, under way, reads the current model
    clearTimeout(reloadTimer);
    reloadTimer = setTimeout(() => load(), 150);
  };
  await load(); // Plotly is loaded by drawPlots, after the tables are on screen
  return () => {
    clearTimeout(reloadTimer);
    clearTimeout(surfaceTimer);
    surfaceRequest += 1; // an answer arriving after the page is left is dropped
  };
}
