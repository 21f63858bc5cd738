// Offline submission queue: every trial is written to storage with its client_id before it is sent, and removed only
// when the server acknowledged it (or refused it for good). Pure logic over injected storage/send; not thread-safe
// (one page at a time; a second tab simply sends the same client_id again, which the server stores once).

const kQueueKey = 'fieldtune.queue.v1';

// A random RFC 4122 v4 id; crypto.getRandomValues works on plain http too (randomUUID needs a secure context).
export function newClientId(cryptoImpl = globalThis.crypto) {
  const b = cryptoImpl.getRandomValues(new Uint8Array(16));
  b[6] = (b[6] & 0x0f) | 0x40;
  b[8] = (b[8] & 0x3f) | 0x80;
  const hex = [...b].map((x) => x.toString(16).padStart(2, '0')).join('');
  return `${hex.slice(0, 8)}-${hex.slice(8, 12)}-${hex.slice(12, 16)}-${hex.slice(16, 20)}-${hex.slice(20)}`;
}

export class SubmissionQueue {
  // storage: {getItem, setItem} (localStorage); send(studyId, body) resolves when stored, rejects with an error
  // whose `status` is set for an HTTP answer (4xx other than 401/403/408/429 = refused for good, kept as
  // 'rejected' for the user to read and discard) or unset when offline (kept, retried on the next flush).
  constructor(storage, send) {
    this.storage = storage;
    this.send = send;
    this.flushing = null;
    this.listeners = new Set();
    this.sentListeners = new Set();
  }

  items() {
    try {
      return JSON.parse(this.storage.getItem(kQueueKey) || '[]');
    } catch {
      return [];
    }
  }

  save(items) {
    this.storage.setItem(kQueueKey, JSON.stringify(items));
    for (const listener of this.listeners) listener(items);
  }

  onChange(listener) {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  // listener({client_id, study_id, stored}) after the server acknowledged a queued submission.
  onSent(listener) {
    this.sentListeners.add(listener);
    return () => this.sentListeners.delete(listener);
  }

  pending(studyId) {
    return this.items().filter((item) => item.study_id === studyId);
  }

  // Stores the submission (body must carry client_id) and tries to send everything queued.
  async add(studyId, body, now = new Date()) {
    const items = this.items();
    items.push({ study_id: studyId, body, queued_at: now.toISOString(), state: 'queued', error: '' });
    this.save(items);
    return this.flush();
  }

  discard(clientId) {
    this.save(this.items().filter((item) => item.body.client_id !== clientId));
  }

  // Sends queued items in order; stops at the first network failure (still offline). Returns {sent, left, results}.
  flush() {
    if (this.flushing) return this.flushing.then(() => this.flush());
    this.flushing = this.doFlush().finally(() => {
      this.flushing = null;
    });
    return this.flushing;
  }

  async doFlush() {
    const results = [];
    let sent = 0;
    for (const item of this.items()) {
      if (item.state === 'rejected') continue;
      try {
        const stored = await this.send(item.study_id, item.body);
        results.push({ client_id: item.body.client_id, stored });
        sent += 1;
        this.save(this.items().filter((other) => other.body.client_id !== item.body.client_id));
        for (const listener of this.sentListeners) listener({ client_id: item.body.client_id, study_id: item.study_id, stored });
      } catch (error) {
        const status = error && error.status;
        if (status && status >= 400 && status < 500 && ![401, 403, 408, 429].includes(status)) {
          this.save(
            this.items().map((other) =>
              other.body.client_id === item.body.client_id ? { ...other, state: 'rejected', error: error.message } : other,
            ),
          );
          results.push({ client_id: item.body.client_id, error });
          continue;
        }
        this.save(
          this.items().map((other) =>
            other.body.client_id === item.body.client_id ? { ...other, error: String((error && error.message) || error) } : other,
          ),
        );
        break;
      }
    }
    return { sent, left: this.items().length, results };
  }
}
