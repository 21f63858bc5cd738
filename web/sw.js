// Service worker: keeps the dashboard's own files for offline use, so the run sheet opens again between tea rows
// without a network (results typed then wait in the localStorage queue). Network first: online, every file is
// fresh; offline, the last copy is served. The API is never cached here (the pages cache what they need).
const kCache = 'fieldtune-shell-v2'; // v2: the design preview and the surfaces come from the API
const kShell = [
  './',
  'index.html',
  'css/app.css',
  'js/app.js',
  'js/api.js',
  'js/dom.js',
  'js/events.js',
  'js/format.js',
  'js/i18n.js',
  'js/plots.js',
  'js/queue.js',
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

self.addEventListener('fetch', (event) => {
  const url = new URL(event.request.url);
  if (event.request.method !== 'GET' || url.origin !== self.location.origin || url.pathname.startsWith('/api/')) return;
  event.respondWith(
    fetch(event.request)
      .then((response) => {
        if (response.ok) {
          const copy = response.clone();
          caches.open(kCache).then((cache) => cache.put(event.request, copy));
        }
        return response;
      })
      .catch(() => caches.match(event.request, { ignoreSearch: true }).then((hit) => hit || caches.match('index.html'))),
  );
});
