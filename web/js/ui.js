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
    error.message || String(error),
    detail && detail !== error.message ? h('small.server-detail', { lang: 'en' }, ` (${detail})`) : null,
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
