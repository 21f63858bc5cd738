// Who is signed in: GET /api/v1/me's name and role, kept with the token's storage so a reload offline still knows
// which controls to show. Pages ask canAdmin()/canField(); the server enforces the roles all the same. Also the
// sign-in link an admin hands to a phone (the token in the URL fragment, which browsers never send to a server).
// Browser only, but for the pure link helpers.
import * as api from './api.js';

const kMeKey = 'fieldtune.me';
const kRank = { anonymous: 0, read: 1, field: 2, admin: 3 };
let me = null;

function stored() {
  try {
    return JSON.parse(sessionStorage.getItem(kMeKey) || localStorage.getItem(kMeKey) || 'null');
  } catch {
    return null;
  }
}

// Asks the server who the token is; offline, the last answer. Resolves to {name, role} or null (signed out).
export async function refreshMe() {
  if (!api.getToken()) {
    me = null;
    return null;
  }
  try {
    me = await api.get('/me');
    const where = localStorage.getItem('fieldtune.token') ? localStorage : sessionStorage;
    where.setItem(kMeKey, JSON.stringify(me));
  } catch (error) {
    if (error instanceof api.ApiError && error.status === 401) me = null;
    else me = stored();
  }
  return me;
}

export function forgetMe() {
  me = null;
  sessionStorage.removeItem(kMeKey);
  localStorage.removeItem(kMeKey);
}

export const currentMe = () => me || stored();
const rank = () => kRank[(currentMe() || {}).role] || 0;
export const canAdmin = () => rank() >= kRank.admin;
export const canField = () => rank() >= kRank.field;

// A sign-in link's fragment, "#signin=<token>" or "#signin=<token>&remember=1": {token, remember}, else null.
export function parseSignInFragment(hash) {
  const match = /^#signin=([^&]+)(&remember=1)?$/.exec(hash || '');
  if (!match) return null;
  let token;
  try {
    token = decodeURIComponent(match[1]);
  } catch {
    return null;
  }
  return token ? { token, remember: Boolean(match[2]) } : null;
}

// The link that signs a phone in with `token`: this dashboard's address with the token in its fragment.
export function signInLink(base, token, remember) {
  return `${base.split('#')[0]}#signin=${encodeURIComponent(token)}${remember ? '&remember=1' : ''}`;
}
