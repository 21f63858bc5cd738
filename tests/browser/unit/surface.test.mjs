// The dashboard's side of the response surface (web/js/surface.js): the coding the sliders show, the GET /surface
// query for a slice and the API's answer handed to Plotly. The surface itself is computed by the server (core's
// prediction) and checked against POST /predict in tests/api/designs_surface_test.py; the dashboard evaluates no model.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { plotGrid, surfacePath, toActual, toCoded } from '../../../web/js/surface.js';

const kTolerance = 1e-12; // exact arithmetic identities
const kSeedFactors = [
  { key: 'omega', low: 2.62, high: 3.39 },
  { key: 'theta', low: 140, high: 170 },
  { key: 'lM', low: 40, high: 58 },
];

function close(actual, expected, tolerance, what) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: expected ${expected}, actual ${actual} (tolerance ${tolerance})`);
}

test('coding round-trips and maps low/high to -1/+1, the midpoint to 0 (omega: 3.005, the seed design centre)', () => {
  for (const f of kSeedFactors) {
    close(toCoded(f, f.low), -1, kTolerance, `${f.key} low`);
    close(toCoded(f, f.high), 1, kTolerance, `${f.key} high`);
    close(toActual(f, toCoded(f, (f.low + 2 * f.high) / 3)), (f.low + 2 * f.high) / 3, kTolerance, `${f.key} round trip`);
  }
  close(toActual(kSeedFactors[0], 0), 3.005, kTolerance, 'omega centre');
});

test('the surface query names the response, the two axes, the held coded values and the grid size', () => {
  const path = surfacePath(7, { response: 'success', factors: kSeedFactors, i: 0, j: 2, heldCoded: [0.9, -0.25, 0.4], steps: 41 });
  const [base, query] = path.split('?');
  assert.equal(base, '/studies/7/surface');
  const params = new URLSearchParams(query);
  assert.deepEqual(Object.fromEntries(params), { response: 'success', x: 'omega', y: 'lM', n: '41', fixed: 'theta:-0.25' });
  const noneHeld = new URLSearchParams(surfacePath(7, { response: 'r', factors: kSeedFactors.slice(0, 2), i: 1, j: 0, heldCoded: [0, 0] }).split('?')[1]);
  assert.equal(noneHeld.has('fixed'), false, 'two factors: nothing held');
  assert.deepEqual([noneHeld.get('x'), noneHeld.get('y'), noneHeld.get('n')], ['theta', 'omega', '31']);
});

test("the API's answer goes to Plotly unchanged: natural axes, z[row over y][column over x]", () => {
  const answer = { x: { key: 'omega', coded: [-1, 1], actual: [2.62, 3.39] }, y: { key: 'theta', coded: [-1, 1], actual: [140, 170] }, z: [[1, 2], [3, 4]] };
  assert.deepEqual(plotGrid(answer), { x: [2.62, 3.39], y: [140, 170], z: [[1, 2], [3, 4]] });
});
