// The sign-in link's fragment (web/js/session.js): what signInLink writes parseSignInFragment reads back, any token
// (URL-unsafe characters too); anything else is not a sign-in link.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { parseSignInFragment, signInLink } from '../../../web/js/session.js';

test('a sign-in link round-trips its token and the remember flag', () => {
  for (const token of ['ft_abc123', 'a+b/c=d&e#f', '令牌']) {
    for (const remember of [true, false]) {
      const link = signInLink('http://127.0.0.1:8080/#/s/1/run', token, remember);
      assert.ok(link.startsWith('http://127.0.0.1:8080/#signin='), link);
      assert.equal(link.split('#').length, 2, 'one fragment, the old one dropped');
      assert.deepEqual(parseSignInFragment(link.slice(link.indexOf('#'))), { token, remember });
    }
  }
});

test('other fragments are not sign-in links', () => {
  for (const hash of ['', '#/studies', '#signin=', '#signin=x&remember=2', '#signin=%E0%A4%A', '#/signin=x', 'signin=x']) {
    assert.equal(parseSignInFragment(hash), null, hash);
  }
});
