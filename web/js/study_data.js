// Loading a study's resources with an offline cache in localStorage (the run sheet must open between tea rows
// without a network), and the suggestions adopted on this phone. Browser only.
import * as api from './api.js';

const cacheKey = (what, id) => `fieldtune.cache.${what}.${id}`;

// GET path; on success the answer is cached with its time, on a network failure (no network, or the server
// down) the cached copy is returned with .cached = true and .at (ms since the epoch) for "saved 5 min ago".
export async function cachedGet(what, id, path) {
  try {
    const data = await api.get(path);
    try {
      localStorage.setItem(cacheKey(what, id), JSON.stringify({ v: 2, at: Date.now(), data }));
    } catch {
      // storage full: the page still works online
    }
    return { data, cached: false, at: Date.now() };
  } catch (error) {
    const copy = localStorage.getItem(cacheKey(what, id));
    if (error instanceof TypeError && copy) {
      const parsed = JSON.parse(copy);
      // v1 copies were the bare answer, without a time.
      return parsed && parsed.v === 2 ? { data: parsed.data, cached: true, at: parsed.at } : { data: parsed, cached: true, at: null };
    }
    throw error;
  }
}

export const loadStudy = (id) => cachedGet('study', id, `/studies/${id}`);
export const loadRuns = (id) => cachedGet('runs', id, `/studies/${id}/runs`).then((r) => ({ ...r, runs: api.listOf(r.data, 'runs') }));
export const loadTrials = (id) => cachedGet('trials', id, `/studies/${id}/trials`).then((r) => ({ ...r, trials: api.listOf(r.data, 'trials') }));

// The oldest time of the cached answers among `results` (null when all are fresh): what a page's notice shows.
export function cachedSince(...results) {
  const cached = results.filter((r) => r && r.cached);
  if (!cached.length) return null;
  return Math.min(...cached.map((r) => r.at ?? 0)); // 0: a copy of unknown age
}

// Natural settings of a run or trial as an array in factor order.
export function settingsOf(item, factors) {
  const s = item.settings || {};
  return factors.map((f, i) => (Array.isArray(s) ? s[i] : s[f.key]));
}

// Suggestions the engineer turned into runs ("one click"): the server adds them to the plan (POST /runs); this
// phone remembers why each was added (run id -> suggestion reason) to title it on the sheet.
const adoptedKey = (id) => `fieldtune.adopted.${id}`;
export function adoptedReasons(studyId) {
  try {
    return JSON.parse(localStorage.getItem(adoptedKey(studyId)) || '{}');
  } catch {
    return {};
  }
}
export function rememberAdopted(studyId, runId, reason) {
  try {
    localStorage.setItem(adoptedKey(studyId), JSON.stringify({ ...adoptedReasons(studyId), [runId]: reason }));
  } catch {
    // storage full: the run is on the sheet all the same, titled as a planned run
  }
}

// The queue carries two kinds of submissions: results (POST /trials) and adopted suggestions (POST /runs), the
// latter marked with kind: 'run' (a local field, never sent).
export const isRunItem = (item) => item.body.kind === 'run';

// A run chosen elsewhere (a planned suggestion) to open on the run sheet; read once.
const kSelectRunKey = 'fieldtune.select-run';
export function selectRunOnSheet(studyId, runId) {
  sessionStorage.setItem(kSelectRunKey, JSON.stringify({ study: studyId, run: runId }));
}
export function takeSelectedRun(studyId) {
  const raw = sessionStorage.getItem(kSelectRunKey);
  sessionStorage.removeItem(kSelectRunKey);
  try {
    const chosen = JSON.parse(raw || 'null');
    return chosen && chosen.study === studyId ? chosen.run : null;
  } catch {
    return null;
  }
}
