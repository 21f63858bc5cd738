// Server-sent events from GET /api/v1/studies/{id}/events, read with fetch so the bearer token goes in a header
// (EventSource cannot send one). Reconnects with a growing delay. Browser only.
import { authHeaders, kApiBase } from './api.js';

// Parses complete SSE blocks out of `buffer`; returns {events: [{event, data, id}], rest}.
export function parseSse(buffer) {
  const events = [];
  const blocks = buffer.replace(/\r\n?/g, '\n').split('\n\n');
  const rest = blocks.pop();
  for (const block of blocks) {
    const event = { event: 'message', data: '', id: '' };
    const data = [];
    for (const line of block.split('\n')) {
      if (line === '' || line.startsWith(':')) continue;
      const colon = line.indexOf(':');
      const field = colon < 0 ? line : line.slice(0, colon);
      const value = colon < 0 ? '' : line.slice(colon + 1).replace(/^ /, '');
      if (field === 'data') data.push(value);
      else if (field === 'event') event.event = value;
      else if (field === 'id') event.id = value;
    }
    if (data.length) {
      event.data = data.join('\n');
      events.push(event);
    }
  }
  return { events, rest };
}

// Calls onEvent({event, data, id}) for every event of the study until the returned stop() is called.
// onState('live' | 'retrying') tells whether the stream is connected.
export function subscribe(studyId, onEvent, onState = () => {}) {
  let stopped = false;
  let controller = null;
  let delay = 1000;
  let lastId = '';
  async function run() {
    while (!stopped) {
      controller = new AbortController();
      try {
        const headers = authHeaders({ Accept: 'text/event-stream' });
        if (lastId) headers['Last-Event-ID'] = lastId;
        const response = await fetch(`${kApiBase}/studies/${studyId}/events`, { headers, signal: controller.signal });
        if (!response.ok || !response.body) throw new Error(`HTTP ${response.status}`);
        onState('live');
        delay = 1000;
        const reader = response.body.getReader();
        const decoder = new TextDecoder();
        let buffer = '';
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          buffer += decoder.decode(value, { stream: true });
          const parsed = parseSse(buffer);
          buffer = parsed.rest;
          for (const event of parsed.events) {
            if (event.id) lastId = event.id;
            onEvent(event);
          }
        }
      } catch (error) {
        if (stopped) return;
      }
      if (stopped) return;
      onState('retrying');
      await new Promise((resolve) => setTimeout(resolve, delay));
      delay = Math.min(delay * 2, 15000);
    }
  }
  run();
  return () => {
    stopped = true;
    if (controller) controller.abort();
  };
}
