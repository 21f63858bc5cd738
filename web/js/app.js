// Dashboard entry: hash router, sign-in (who and which role, GET /me), the header's menu, language switch, network
// and server state (the server-down banner), live events. Browser only.
import * as api from './api.js';
import { h, clear, put } from './dom.js';
import { subscribe } from './events.js';
import { applyStatic, getLang, setLang, t } from './i18n.js';
import { SubmissionQueue } from './queue.js';
import { rememberAdopted } from './study_data.js';
import { watchHealth } from './health.js';
import { currentMe, forgetMe, parseSignInFragment, refreshMe } from './session.js';
import { errorBox, hideToast, showBanner } from './ui.js';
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

const state = { cleanup: null, page: null, stopEvents: null, eventsStudy: null, liveState: '', server: 'up', downSince: null };

function parseRoute() {
  const parts = location.hash.replace(/^#\/?/, '').split('/').filter(Boolean);
  if (parts[0] === 's' && parts[1]) return { studyId: Number(parts[1]), page: kStudyPages[parts[2]] ? parts[2] : 'run' };
  return { studyId: null, page: 'studies' };
}

function renderNav(route) {
  const nav = clear(document.getElementById('nav'));
  // A phone shows the short label (data-short, drawn by CSS: the long one would not fit five across).
  const link = (href, key, active) =>
    h(
      'a',
      { href, class: active ? 'active' : '', dataset: { nav: key, short: t(`nav.${key}_short`) }, 'aria-current': active ? 'page' : null, title: t(`nav.${key}`) },
      h('span.long', t(`nav.${key}`)),
    );
  put(nav, link('#/studies', 'studies', route.page === 'studies'));
  if (route.studyId) {
    for (const key of Object.keys(kStudyPages)) put(nav, link(`#/s/${route.studyId}/${key}`, key, route.page === key));
  }
}

function renderNetState() {
  const el = document.getElementById('net-state');
  const online = navigator.onLine;
  const live = state.liveState === 'live';
  const down = online && state.server === 'down';
  el.textContent = !online ? t('net.offline') : down ? t('net.down') : live ? t('net.live') : t('net.online');
  el.className = `net ${!online ? 'offline' : down ? 'down' : live ? 'live' : 'online'}`;
  renderServerBanner();
}

// The server-down (or offline) banner: since when, what still works, and a retry.
function renderServerBanner() {
  const banner = document.getElementById('server-banner');
  const online = navigator.onLine;
  const show = !online || state.server === 'down';
  banner.hidden = !show;
  clear(banner);
  if (!show) return;
  const since = state.downSince ? state.downSince.toLocaleTimeString(getLang() === 'zh' ? 'zh-CN' : 'en-GB', { hour: '2-digit', minute: '2-digit' }) : '';
  banner.dataset.state = online ? 'down' : 'offline';
  put(
    banner,
    h('strong', online ? t('banner.down', { since }) : t('banner.offline', { since })),
    ' ',
    t('banner.kept'),
    h('button.secondary.retry', { type: 'button', name: 'retry', onclick: () => health.check() }, t('banner.retry')),
  );
}

// The header: "signed in as" and sign out when a token is kept, else the token box; the menu (phones) opens by
// itself when nobody is signed in.
function renderSession() {
  const me = currentMe();
  const signedIn = Boolean(api.getToken());
  const who = document.getElementById('whoami');
  who.hidden = !signedIn;
  who.textContent = signedIn ? t('login.signed_in_as', { name: me ? me.name : '…', role: me ? t(`role.${me.role}`) : '' }) : '';
  who.dataset.role = me ? me.role : '';
  document.getElementById('logout').hidden = !signedIn;
  document.getElementById('login').hidden = signedIn;
  document.body.dataset.role = me && signedIn ? me.role : '';
  if (!signedIn) setMenu(true);
}

function setMenu(open) {
  document.querySelector('.topbar').classList.toggle('menu-open', open);
  document.getElementById('menu-button').setAttribute('aria-expanded', String(open));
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
      if (s === 'retrying') health.check(); // the stream broke: is the server gone?
      renderNetState();
    },
  );
}

async function route() {
  const r = parseRoute();
  if (state.cleanup) state.cleanup();
  state.cleanup = null;
  if (state.routeKey !== `${r.studyId}/${r.page}`) hideToast(); // a toast belongs to the page that showed it
  state.routeKey = `${r.studyId}/${r.page}`;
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

let health = null;

async function signIn(token, remember) {
  api.setToken(token, { remember });
  forgetMe();
  state.eventsStudy = null;
  await refreshMe();
  renderSession();
  if (api.getToken()) setMenu(false);
  queue.flush();
  route();
}

function boot() {
  const lang = document.getElementById('lang');
  lang.value = getLang();
  lang.addEventListener('change', () => {
    setLang(lang.value);
    applyStatic(document);
    renderNetState();
    renderSession();
    route();
  });
  const token = document.getElementById('token');
  document.getElementById('login').addEventListener('submit', (event) => {
    event.preventDefault();
    const value = token.value.trim();
    token.value = '';
    signIn(value, document.getElementById('remember').checked);
  });
  document.getElementById('logout').addEventListener('click', () => signIn('', false));
  document.getElementById('menu-button').addEventListener('click', () => setMenu(!document.querySelector('.topbar').classList.contains('menu-open')));
  health = watchHealth((serverState, since) => {
    const wasDown = state.server !== 'up';
    state.server = serverState;
    state.downSince = since;
    renderNetState();
    if (serverState === 'up' && wasDown) {
      state.eventsStudy = null; // reconnect the live stream at once
      ensureEvents(parseRoute().studyId);
      queue.flush();
      // A page that shows an error or a saved copy is drawn afresh; one being typed into is left as it is.
      if (document.querySelector('#main .notice.error, #main [data-cached]')) route();
    }
  });
  window.addEventListener('online', () => {
    renderNetState();
    queue.flush();
  });
  window.addEventListener('offline', renderNetState);
  window.addEventListener('hashchange', () => {
    setMenu(!api.getToken());
    route();
  });
  setInterval(() => {
    if (navigator.onLine && queue.items().some((item) => item.state !== 'rejected')) queue.flush();
  }, 10000);
  applyStatic(document);
  renderNetState();
  renderSession();
  // Offline reloads of the run sheet (service workers need a secure context: https or localhost).
  if ('serviceWorker' in navigator && window.isSecureContext) navigator.serviceWorker.register('sw.js').catch(() => {});
  // A sign-in link (#signin=TOKEN): read once, then gone from the address bar and the history, before any page sees it.
  const link = parseSignInFragment(location.hash);
  if (link) {
    history.replaceState(null, '', `${location.pathname}${location.search}#/studies`);
    signIn(link.token, link.remember);
    return;
  }
  if (!location.hash) location.hash = '#/studies';
  refreshMe().then(() => {
    renderSession();
    route();
  });
  queue.flush();
}

boot();
