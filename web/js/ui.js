// Shared page pieces: error boxes, banners, empty states, small form helpers. Browser only.
import * as api from './api.js';
import { h } from './dom.js';
import { t } from './i18n.js';

// A visible explanation for a failed request: what failed and what to do (sign in, wrong role, not found).
export function errorBox(error) {
  let key = 'error.generic';
  if (error instanceof api.ApiError) {
    if (error.status === 401) key = 'error.unauthorized';
    else if (error.status === 403) key = 'error.forbidden';
    else if (error.status === 404) key = 'error.not_found';
  } else if (error instanceof TypeError) {
    key = 'error.network';
  }
  const detail = error.problem && error.problem.detail;
  return h(
    'div.notice.error',
    { role: 'alert', dataset: { problem: (error.problem && error.problem.type) || '' } },
    h('strong', t(key)),
    ' ',
    // A request with no answer says so in the page's language, not the browser's "Failed to fetch".
    error instanceof TypeError ? t('error.network_detail') : error.message || String(error),
    detail && detail !== error.message ? h('small.server-detail', { lang: 'en' }, ` (${detail})`) : null,
  );
}

// A table that may be wider than the screen, in its own keyboard-scrollable region (axe scrollable-region-focusable).
export function scrollBox(label, child) {
  return h('div.scroll', { tabindex: 0, role: 'region', 'aria-label': label }, child);
}

// The toast at the top of the screen: text, an optional action button, gone after `ms` (0: stays).
let toastTimer = null;
export function showToast(text, { state = '', action = null, kind = '', ms = 8000, data = {} } = {}) {
  const toast = document.getElementById('toast');
  clearTimeout(toastTimer);
  toast.textContent = '';
  toast.className = `toast ${kind}`;
  toast.dataset.state = state;
  for (const [k, v] of Object.entries(data)) toast.dataset[k] = v;
  toast.append(h('span', text));
  if (action) toast.append(' · ', h('button', { type: 'button', name: action.name, onclick: action.onclick }, action.label));
  toast.hidden = false;
  if (ms) toastTimer = setTimeout(hideToast, ms);
}
export function hideToast() {
  const toast = document.getElementById('toast');
  clearTimeout(toastTimer);
  toast.hidden = true;
  toast.textContent = '';
  for (const k of Object.keys(toast.dataset)) delete toast.dataset[k];
}

// "3 min" for a time `at` (ms since the epoch) before `now`.
export function ageText(at, now = Date.now()) {
  const s = Math.max(0, Math.round((now - at) / 1000));
  if (s < 90) return t('age.seconds', { n: s });
  if (s < 90 * 60) return t('age.minutes', { n: Math.round(s / 60) });
  if (s < 36 * 3600) return t('age.hours', { n: Math.round(s / 3600) });
  return t('age.days', { n: Math.round(s / 86400) });
}

// A page drawn from its last good copy: how old it is, and a retry.
export function cachedNotice(at, retry) {
  return h(
    'div.notice.warn',
    { dataset: { cached: 'true' } },
    at ? t('cache.age', { age: ageText(at) }) : t('run.cached'),
    ' ',
    h('button.secondary', { type: 'button', name: 'retry-load', onclick: retry }, t('cache.retry')),
  );
}

export function showBanner(message, kind = 'error') {
  const banner = document.getElementById('banner');
  banner.textContent = message;
  banner.className = `banner ${kind}`;
  banner.hidden = !message;
}

// An empty state: what is missing and what to do next.
export function emptyState(titleKey, detailKey, params = {}, action = null) {
  return h('div.empty', { dataset: { empty: titleKey } }, h('strong', t(titleKey, params)), h('p', t(detailKey, params)), action);
}

// <label>text <input></label> with the input returned as .input.
export function field(labelKey, input, extraClass = '') {
  const label = h(`label.field${extraClass ? '.' + extraClass : ''}`, h('span', t(labelKey)), input);
  label.input = input;
  return label;
}

// A factor's display name as the user typed it, with its unit.
export function factorName(f) {
  return f.unit ? `${f.label || f.key} (${f.unit})` : f.label || f.key;
}
