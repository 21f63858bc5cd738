// HTTP client for /api/v1: bearer token from sessionStorage (or localStorage when "remember this device" was
// chosen), RFC 9457 problems turned into ApiError. Browser only.

import { problemText } from './i18n.js';

const kTokenKey = 'fieldtune.token';
export const kApiBase = '/api/v1';

// message: the problem in the dashboard's language (i18n problemText); problem.detail keeps the server's English.
export class ApiError extends Error {
  constructor(status, problem) {
    super((problem && (problem.detail || problem.title) && problemText(problem)) || `HTTP ${status}`);
    this.status = status;
    this.problem = problem || {};
  }
}

export function getToken() {
  return sessionStorage.getItem(kTokenKey) || localStorage.getItem(kTokenKey) || '';
}
// remember: keep the token in localStorage (every tab, after a restart of the browser) instead of this tab only.
export function setToken(token, { remember = false } = {}) {
  sessionStorage.removeItem(kTokenKey);
  localStorage.removeItem(kTokenKey);
  if (token) (remember ? localStorage : sessionStorage).setItem(kTokenKey, token);
}

// listener(error) whenever a request gets no answer at all (network down or the server stopped).
const networkErrorListeners = new Set();
export function onNetworkError(listener) {
  networkErrorListeners.add(listener);
  return () => networkErrorListeners.delete(listener);
}

export function authHeaders(extra = {}) {
  const token = getToken();
  return token ? { Authorization: `Bearer ${token}`, ...extra } : { ...extra };
}

// Sends one request. `body` objects are sent as JSON, strings as they are (with the given content type).
// Resolves to {status, data, headers}; rejects with ApiError on a non-2xx answer and TypeError when offline.
export async function request(method, path, { body, headers = {}, contentType } = {}) {
  const init = { method, headers: authHeaders(headers) };
  if (body !== undefined) {
    if (typeof body === 'string') {
      init.body = body;
      init.headers['Content-Type'] = contentType || 'text/plain';
    } else {
      init.body = JSON.stringify(body);
      init.headers['Content-Type'] = 'application/json';
    }
  }
  let response;
  try {
    response = await fetch(kApiBase + path, init);
  } catch (error) {
    for (const listener of networkErrorListeners) listener(error);
    throw error;
  }
  const type = response.headers.get('Content-Type') || '';
  let data = null;
  if (response.status !== 204 && response.status !== 304) {
    data = type.includes('json') ? await response.json().catch(() => null) : await response.text();
  }
  if (!response.ok && response.status !== 304) throw new ApiError(response.status, typeof data === 'object' ? data : { detail: data });
  return { status: response.status, data, headers: response.headers };
}

export const get = (path, options) => request('GET', path, options).then((r) => r.data);
export const post = (path, body, options = {}) => request('POST', path, { ...options, body }).then((r) => r.data);
export const patch = (path, body) => request('PATCH', path, { body }).then((r) => r.data);
export const del = (path) => request('DELETE', path).then((r) => r.data);

// Lists come either bare or wrapped ({studies: [...]}, {items: [...]}); this returns the array.
export function listOf(data, key) {
  if (Array.isArray(data)) return data;
  if (data && Array.isArray(data[key])) return data[key];
  if (data && Array.isArray(data.items)) return data.items;
  return [];
}
