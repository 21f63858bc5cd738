// Offline queue: a submission is stored with its client_id before it is sent, survives failed sends, is sent
// exactly once when the network returns, and a refused one stays visible until discarded.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { SubmissionQueue, newClientId } from '../../../web/js/queue.js';

class MemoryStorage {
  constructor() {
    this.map = new Map();
  }
  getItem(k) {
    return this.map.has(k) ? this.map.get(k) : null;
  }
  setItem(k, v) {
    this.map.set(k, String(v));
  }
}

// A fake server: offline until `online` is set; stores each client_id once, like the API's idempotency.
function fakeServer() {
  const server = { online: false, stored: new Map(), calls: 0 };
  server.send = async (studyId, body) => {
    server.calls += 1;
    if (!server.online) throw new TypeError('Failed to fetch');
    if (body.responses.success > 100) throw Object.assign(new Error('outside its physical bounds'), { status: 422 });
    if (!server.stored.has(body.client_id)) server.stored.set(body.client_id, { id: server.stored.size + 1, studyId, ...body });
    return server.stored.get(body.client_id);
  };
  return server;
}

test('client ids are RFC 4122 version 4 and distinct', () => {
  const ids = new Set(Array.from({ length: 1000 }, () => newClientId()));
  assert.equal(ids.size, 1000);
  for (const id of ids) assert.match(id, /^[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$/);
});

test('offline submissions are kept in storage and sent exactly once when back online', async () => {
  const storage = new MemoryStorage();
  const server = fakeServer();
  const queue = new SubmissionQueue(storage, server.send);
  const a = { run_id: 1, responses: { success: 58 }, client_id: newClientId() };
  const b = { run_id: 2, responses: { success: 62 }, client_id: newClientId() };
  let result = await queue.add(7, a);
  assert.equal(result.sent, 0);
  result = await queue.add(7, b);
  assert.equal(result.left, 2);
  // A page reload: a new queue over the same storage still has both, in order, with their client ids.
  const reloaded = new SubmissionQueue(storage, server.send);
  assert.deepEqual(reloaded.items().map((i) => i.body.client_id), [a.client_id, b.client_id]);
  assert.match(reloaded.items()[0].error, /Failed to fetch/);
  const sent = [];
  reloaded.onSent((event) => sent.push(event.client_id));
  server.online = true;
  const [first, second] = await Promise.all([reloaded.flush(), reloaded.flush()]); // concurrent flushes do not double-send
  assert.equal(first.sent + second.sent, 2);
  assert.equal(server.stored.size, 2);
  assert.equal(reloaded.items().length, 0);
  assert.equal(server.stored.get(a.client_id).run_id, 1);
  assert.deepEqual(sent, [a.client_id, b.client_id], 'each acknowledged submission is reported once, in order');
});

test('a refused submission stays visible as rejected and does not block the others', async () => {
  const server = fakeServer();
  server.online = true;
  const queue = new SubmissionQueue(new MemoryStorage(), server.send);
  const bad = { run_id: 1, responses: { success: 150 }, client_id: newClientId() };
  const good = { run_id: 2, responses: { success: 40 }, client_id: newClientId() };
  await queue.add(1, bad);
  const result = await queue.add(1, good);
  assert.equal(result.sent, 1);
  assert.deepEqual(queue.items().map((i) => [i.body.client_id, i.state]), [[bad.client_id, 'rejected']]);
  assert.match(queue.items()[0].error, /physical bounds/);
  queue.discard(bad.client_id);
  assert.equal(queue.items().length, 0);
  assert.equal(server.stored.size, 1);
});

test('pending() lists one study only; change listeners see every save', async () => {
  const queue = new SubmissionQueue(new MemoryStorage(), fakeServer().send);
  const seen = [];
  queue.onChange((items) => seen.push(items.length));
  await queue.add(1, { run_id: 1, responses: { success: 1 }, client_id: newClientId() });
  await queue.add(2, { run_id: 9, responses: { success: 2 }, client_id: newClientId() });
  assert.equal(queue.pending(1).length, 1);
  assert.equal(queue.pending(2).length, 1);
  assert.ok(seen.length >= 2);
});
