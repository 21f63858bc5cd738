// Service worker: keeps the dashboard's own files for offline use, so the run sheet opens again between tea rows
// without a network (results typed then wait in the localStorage queue). Versioned files (a content hash in the
// name, vendor/*) never change: cache first. The others: network first, the last copy offline. Only a page
// navigation falls back to index.html (never a script or a plot library). The API is never cached here (the
// pages keep their last good copy in localStorage).
const kCache = 'fieldtune-shell-v3'; // v3: versioned assets cache-first, health/session modules, manifest
const kShell = [
  './',
  'index.html',
  'manifest.webmanifest',
  'icon.svg',
  'css/app.css',
  'js/app.js',
  'js/api.js',
  'js/dom.js',
  'js/events.js',
  'js/format.js',
  'js/health.js',
  'js/i18n.js',
  'js/plots.js',
  'js/queue.js',
  'js/session.js',
  'js/stats.js',
  'js/study_data.js',
  'js/surface.js',
  'js/ui.js',
  'js/pages/analysis.js',
  'js/pages/optimum.js',
  'js/pages/results.js',
  'js/pages/run_sheet.js',
  'js/pages/studies.js',
];
const kVersioned = /\/vendor\/[^/]+-[0-9a-f]{8,}\.[a-z.]+$/; // vendor/plotly-<sha256 prefix>.min.js

self.addEventListener('install', (event) => {
  event.waitUntil(caches.open(kCache).then((cache) => cache.addAll(kShell)).then(() => self.skipWaiting()));
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((keys) => Promise.all(keys.filter((k) => k !== kCache).map((k) => caches.delete(k))))
      .then(() => self.clients.claim()),
  );
});

function keep(request, response) {
  if (response.ok) {
    const copy = response.clone();
    caches.open(kCache).then((cache) => cache.put(request, copy));
  }
  return response;
}

self.addEventListener('fetch', (event) => {
  const request = event.request;
  const url = new URL(request.url);
  if (request.method !== 'GET' || url.origin !== self.location.origin || url.pathname.startsWith('/api/')) return;
  if (kVersioned.test(url.pathname)) {
    event.respondWith(caches.match(request).then((hit) => hit || fetch(request).then((response) => keep(request, response))));
    return;
  }
  event.respondWith(
    fetch(request)
      .then((response) => keep(request, response))
      .catch(() =>
        caches.match(request, { ignoreSearch: true }).then((hit) => {
          if (hit) return hit;
          if (request.mode === 'navigate') return caches.match('index.html');
          return Response.error();
        }),
      ),
  );
});
