// Loading a study's resources with an offline cache in localStorage (the run sheet must open between tea rows
// without a network), and the locally adopted suggestions that appear on the run sheet. Browser only.
import * as api from './api.js';

const cacheKey = (what, id) => `fieldtune.cache.${what}.${id}`;

// GET path; on success the answer is cached, on a network failure the cached copy is returned with .cached = true.
export async function cachedGet(what, id, path) {
  try {
    const data = await api.get(path);
    try {
      localStorage.setItem(cacheKey(what, id), JSON.stringify(data));
    } catch {
      // storage full: the page still works online
    }
    return { data, cached: false };
  } catch (error) {
    const copy = localStorage.getItem(cacheKey(what, id));
    if (error instanceof TypeError && copy) return { data: JSON.parse(copy), cached: true };
    throw error;
  }
}

export const loadStudy = (id) => cachedGet('study', id, `/studies/${id}`);
export const loadRuns = (id) => cachedGet('runs', id, `/studies/${id}/runs`).then((r) => ({ ...r, runs: api.listOf(r.data, 'runs') }));

// Natural settings of a run or trial as an array in factor order.
export function settingsOf(item, factors) {
  const s = item.settings || {};
  return factors.map((f, i) => (Array.isArray(s) ? s[i] : s[f.key]));
}

// Suggestions the engineer turned into runs ("one click"): kept per study until a trial is stored for them.
const extraKey = (id) => `fieldtune.extra.${id}`;
export function extraRuns(studyId) {
  try {
    return JSON.parse(localStorage.getItem(extraKey(studyId)) || '[]');
  } catch {
    return [];
  }
}
export function addExtraRun(studyId, run) {
  const runs = extraRuns(studyId);
  runs.push({ ...run, extra_id: `x${Date.now().toString(36)}${runs.length}` });
  localStorage.setItem(extraKey(studyId), JSON.stringify(runs));
}
export function removeExtraRun(studyId, extraId) {
  localStorage.setItem(extraKey(studyId), JSON.stringify(extraRuns(studyId).filter((r) => r.extra_id !== extraId)));
}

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
