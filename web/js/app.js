// Dashboard entry: hash router, session token, language switch, network state, live events. Browser only.
import * as api from './api.js';
import { h, clear, put } from './dom.js';
import { subscribe } from './events.js';
import { applyStatic, getLang, setLang, t } from './i18n.js';
import { SubmissionQueue } from './queue.js';
import { rememberAdopted } from './study_data.js';
import { errorBox, showBanner } from './ui.js';
import * as studiesPage from './pages/studies.js';
import * as runSheetPage from './pages/run_sheet.js';
import * as resultsPage from './pages/results.js';
import * as analysisPage from './pages/analysis.js';
import * as optimumPage from './pages/optimum.js';

const kStudyPages = {
  run: runSheetPage,
  results: resultsPage,
  analysis: analysisPage,
  optimum: optimumPage,
};

// Results go to /trials; adopted suggestions (kind 'run', a local marker) to /runs; both idempotent by client_id.
export const queue = new SubmissionQueue(localStorage, (studyId, { kind, ...body }) =>
  api.post(`/studies/${studyId}/${kind === 'run' ? 'runs' : 'trials'}`, body, { headers: { 'Idempotency-Key': body.client_id } }),
);

// A suggestion adopted offline became a run when the network returned: remember why, for its title on the sheet.
queue.onSent(({ study_id: studyId, stored }) => {
  if (stored && stored.std_order !== undefined && stored.reason) rememberAdopted(studyId, stored.id, stored.reason);
});

const state = { cleanup: null, page: null, stopEvents: null, eventsStudy: null, liveState: '' };

function parseRoute() {
  const parts = location.hash.replace(/^#\/?/, '').split('/').filter(Boolean);
  if (parts[0] === 's' && parts[1]) return { studyId: Number(parts[1]), page: kStudyPages[parts[2]] ? parts[2] : 'run' };
  return { studyId: null, page: 'studies' };
}

function renderNav(route) {
  const nav = clear(document.getElementById('nav'));
  const link = (href, key, active) => h('a', { href, class: active ? 'active' : '', dataset: { nav: key } }, t(`nav.${key}`));
  put(nav, link('#/studies', 'studies', route.page === 'studies'));
  if (route.studyId) {
    for (const key of Object.keys(kStudyPages)) put(nav, link(`#/s/${route.studyId}/${key}`, key, route.page === key));
  }
}

function renderNetState() {
  const el = document.getElementById('net-state');
  const online = navigator.onLine;
  const live = state.liveState === 'live';
  el.textContent = online ? (live ? t('net.live') : t('net.online')) : t('net.offline');
  el.className = `net ${online ? (live ? 'live' : 'online') : 'offline'}`;
}

function ensureEvents(studyId) {
  if (state.eventsStudy === studyId) return;
  if (state.stopEvents) state.stopEvents();
  state.stopEvents = null;
  state.eventsStudy = studyId;
  state.liveState = '';
  if (!studyId) return renderNetState();
  state.stopEvents = subscribe(
    studyId,
    (event) => {
      if (state.page && state.page.onEvent) state.page.onEvent(event);
    },
    (s) => {
      state.liveState = s;
      renderNetState();
    },
  );
}

async function route() {
  const r = parseRoute();
  if (state.cleanup) state.cleanup();
  state.cleanup = null;
  showBanner('');
  renderNav(r);
  ensureEvents(r.studyId);
  const root = clear(document.getElementById('main'));
  const page = r.page === 'studies' ? studiesPage : kStudyPages[r.page];
  state.page = {};
  const ctx = { root, studyId: r.studyId, queue, showBanner, page: state.page };
  root.dataset.page = r.page;
  try {
    state.cleanup = (await page.render(ctx)) || null;
  } catch (error) {
    put(root, errorBox(error));
  }
}

function boot() {
  const lang = document.getElementById('lang');
  lang.value = getLang();
  lang.addEventListener('change', () => {
    setLang(lang.value);
    applyStatic(document);
    renderNetState();
    route();
  });
  const token = document.getElementById('token');
  token.value = api.getToken();
  document.getElementById('login').addEventListener('submit', (event) => {
    event.preventDefault();
    api.setToken(token.value.trim());
    state.eventsStudy = null;
    queue.flush();
    route();
  });
  window.addEventListener('online', () => {
    renderNetState();
    queue.flush();
  });
  window.addEventListener('offline', renderNetState);
  window.addEventListener('hashchange', route);
  setInterval(() => {
    if (navigator.onLine && queue.items().some((item) => item.state !== 'rejected')) queue.flush();
  }, 10000);
  applyStatic(document);
  renderNetState();
  // Offline reloads of the run sheet (service workers need a secure context: https or localhost).
  if ('serviceWorker' in navigator && window.isSecureContext) navigator.serviceWorker.register('sw.js').catch(() => {});
  if (!location.hash) location.hash = '#/studies';
  route();
  queue.flush();
}

boot();
