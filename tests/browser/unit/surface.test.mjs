// Surface evaluation from coded coefficients and term names, checked against the seed paper's model
// (JIA et al. 2022, Trans. CSAM 53(5); restated in tests/data/tea_bbd_midpoint.csv's source) and exact identities.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { compileModel, evaluateCoded, parseTerm, surfaceGrid, toActual, toCoded } from '../../../web/js/surface.js';

const kTolerance = 1e-9; // exact arithmetic identities
const kPrintedTolerance = 0.005; // values the paper / seed notes print to 2 decimals

// The paper's coded model: 40.80 + 6.625A − 3.125B − 6.25C + 9.25AB − 6.00AC + 13.50BC + 7.975A² + 6.475B² + 7.225C².
const kSeedCoefficients = [
  { term: 'Intercept', estimate: 40.8 },
  { term: 'A', estimate: 6.625 },
  { term: 'B', estimate: -3.125 },
  { term: 'C', estimate: -6.25 },
  { term: 'AB', estimate: 9.25 },
  { term: 'AC', estimate: -6.0 },
  { term: 'BC', estimate: 13.5 },
  { term: 'A^2', estimate: 7.975 },
  { term: 'B^2', estimate: 6.475 },
  { term: 'C^2', estimate: 7.225 },
];
const kSeedFactors = [
  { key: 'omega', low: 2.62, high: 3.39 },
  { key: 'theta', low: 140, high: 170 },
  { key: 'lM', low: 40, high: 58 },
];

function close(actual, expected, tolerance, what) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: expected ${expected}, actual ${actual} (tolerance ${tolerance})`);
}

test('term names parse into exponents per factor', () => {
  assert.deepEqual(parseTerm('Intercept', 3), [0, 0, 0]);
  assert.deepEqual(parseTerm('1', 3), [0, 0, 0]);
  assert.deepEqual(parseTerm('A', 3), [1, 0, 0]);
  assert.deepEqual(parseTerm('BC', 3), [0, 1, 1]);
  assert.deepEqual(parseTerm('A^2', 3), [2, 0, 0]);
  assert.deepEqual(parseTerm('A^2B', 3), [2, 1, 0]);
  assert.deepEqual(parseTerm('AB^2', 3), [1, 2, 0]);
  assert.deepEqual(parseTerm('ABC', 3), [1, 1, 1]);
  assert.deepEqual(parseTerm('C^3', 3), [0, 0, 3]);
  assert.throws(() => parseTerm('D', 3), /unknown factor letter/);
});

test('seed model at the centre is the intercept 40.80', () => {
  close(evaluateCoded(compileModel(kSeedCoefficients, 3), [0, 0, 0]), 40.8, kTolerance, 'centre');
});

test("seed model's corner omega=3.39, theta=140, lM=40 predicts 88.7 % (seed notes)", () => {
  const coded = [3.39, 140, 40].map((x, i) => toCoded(kSeedFactors[i], x));
  close(evaluateCoded(compileModel(kSeedCoefficients, 3), coded), 88.7, 0.05, 'corner (printed to 1 decimal)');
  close(evaluateCoded(compileModel(kSeedCoefficients, 3), [1, -1, -1]), 88.725, kTolerance, 'corner, exact sum');
});

test("the paper's reported optimum predicts 75.08 % under the design's own coding (omega centre 3.005)", () => {
  const coded = [3.379, 152.994, 40.038].map((x, i) => toCoded(kSeedFactors[i], x));
  close(evaluateCoded(compileModel(kSeedCoefficients, 3), coded), 75.08, kPrintedTolerance, 'reported optimum');
});

test('aliased terms (estimate null) are left out', () => {
  const compiled = compileModel([...kSeedCoefficients, { term: 'ABC', estimate: null }], 3);
  assert.equal(compiled.length, kSeedCoefficients.length);
});

test('coding round-trips and maps low/high to -1/+1', () => {
  for (const f of kSeedFactors) {
    close(toCoded(f, f.low), -1, kTolerance, `${f.key} low`);
    close(toCoded(f, f.high), 1, kTolerance, `${f.key} high`);
    close(toActual(f, toCoded(f, (f.low + 2 * f.high) / 3)), (f.low + 2 * f.high) / 3, 1e-12, `${f.key} round trip`);
  }
});

test('surface grid: axes in actual units, z[row y][column x] equals the model at that point', () => {
  const steps = 5;
  const held = [0, 0, 0.4];
  const grid = surfaceGrid({ coefficients: kSeedCoefficients, factors: kSeedFactors, i: 0, j: 1, heldCoded: held, steps });
  assert.equal(grid.x.length, steps);
  assert.equal(grid.y.length, steps);
  assert.equal(grid.z.length, steps);
  close(grid.x[0], 2.62, kTolerance, 'x low');
  close(grid.x[steps - 1], 3.39, kTolerance, 'x high');
  close(grid.y[0], 140, kTolerance, 'y low');
  const compiled = compileModel(kSeedCoefficients, 3);
  for (const [r, c] of [[0, 0], [0, 4], [4, 0], [2, 3]]) {
    const expected = evaluateCoded(compiled, [toCoded(kSeedFactors[0], grid.x[c]), toCoded(kSeedFactors[1], grid.y[r]), 0.4]);
    close(grid.z[r][c], expected, kTolerance, `z[${r}][${c}]`);
  }
  assert.deepEqual(held, [0, 0, 0.4], 'the held values are not modified');
});
