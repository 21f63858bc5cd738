// Is the server there? Polls GET /api/v1/health (every 20 s while it answers, every 2 s while it does not, at once
// after any request that got no answer) and tells listeners 'up', 'down' (the network is there, the server is not)
// or 'offline' (no network). Browser only.
import { kApiBase, onNetworkError } from './api.js';

const kUpPollMs = 20000;
const kDownPollMs = 2000;
const kTimeoutMs = 4000;

export function watchHealth(onChange) {
  let state = navigator.onLine ? 'up' : 'offline';
  let since = null;
  let timer = null;
  let checking = false;
  const set = (next) => {
    if (next === state) return;
    state = next;
    since = next === 'up' ? null : since || new Date();
    onChange(state, since);
  };
  async function check() {
    if (checking) return;
    checking = true;
    clearTimeout(timer);
    try {
      if (!navigator.onLine) {
        set('offline');
      } else {
        const controller = new AbortController();
        const abort = setTimeout(() => controller.abort(), kTimeoutMs);
        try {
          const response = await fetch(`${kApiBase}/health`, { cache: 'no-store', signal: controller.signal });
          set(response.ok || response.status < 500 ? 'up' : 'down');
        } catch {
          set(navigator.onLine ? 'down' : 'offline');
        } finally {
          clearTimeout(abort);
        }
      }
    } finally {
      checking = false;
      timer = setTimeout(check, state === 'up' ? kUpPollMs : kDownPollMs);
    }
  }
  onNetworkError(() => check());
  window.addEventListener('online', check);
  window.addEventListener('offline', check);
  timer = setTimeout(check, kUpPollMs);
  if (state !== 'up') onChange(state, (since = new Date()));
  return { check, state: () => state };
}
