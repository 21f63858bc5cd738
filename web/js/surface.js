// Response surface evaluation from the model's coded coefficients and term names ("A", "AB", "A^2", "A^2B").
// Pure functions (no DOM): used by the analysis plots and by the unit tests.

const kLetters = 'ABCDEFGHIJKLMNOPQRSTUVWXYZ'; // as core/factor.cc: 'A' + index

// Letter of factor i, in the order of the study's factors.
export function factorLetter(i) {
  return kLetters[i];
}

// Parses a term name into exponents per factor: "A^2B" with k=3 -> [2, 1, 0].
// "Intercept", "1" and "(Intercept)" give all zeros. Throws on an unknown letter.
export function parseTerm(name, k) {
  const powers = new Array(k).fill(0);
  const text = String(name).trim();
  if (text === '' || text === '1' || /^\(?intercept\)?$/i.test(text)) return powers;
  let i = 0;
  while (i < text.length) {
    const index = kLetters.indexOf(text[i]);
    if (index < 0 || index >= k) throw new Error(`unknown factor letter '${text[i]}' in term '${name}'`);
    i += 1;
    let power = 1;
    if (text[i] === '^') {
      const match = /^\^(\d+)/.exec(text.slice(i));
      if (!match) throw new Error(`bad exponent in term '${name}'`);
      power = Number(match[1]);
      i += match[0].length;
    }
    powers[index] += power;
  }
  return powers;
}

// Turns [{term, estimate}] into [{powers, estimate}] for k factors; aliased terms (estimate null) are left out.
export function compileModel(coefficients, k) {
  return coefficients
    .filter((c) => c.estimate !== null && c.estimate !== undefined && Number.isFinite(c.estimate))
    .map((c) => ({ term: c.term, powers: parseTerm(c.term, k), estimate: c.estimate }));
}

// Predicted response at a coded point from a compiled model.
export function evaluateCoded(compiled, coded) {
  let sum = 0;
  for (const { powers, estimate } of compiled) {
    let product = estimate;
    for (let i = 0; i < powers.length; i += 1) {
      if (powers[i] !== 0) product *= coded[i] ** powers[i];
    }
    sum += product;
  }
  return sum;
}

// Coded value (x - mid) / half-range of a natural value of factor {low, high}, and back.
export function toCoded(factor, x) {
  return (x - (factor.low + factor.high) / 2) / ((factor.high - factor.low) / 2);
}
export function toActual(factor, c) {
  return (factor.low + factor.high) / 2 + (c * (factor.high - factor.low)) / 2;
}

// Evenly spaced values from a to b, `steps` of them (both ends included).
export function linspace(a, b, steps) {
  if (steps < 2) return [a];
  return Array.from({ length: steps }, (_, s) => a + ((b - a) * s) / (steps - 1));
}

// Grid of predictions for factors i (x axis) and j (y axis) over [-range, range] coded, the other factors held at
// `heldCoded[m]`. Returns natural-unit axes and z[row over y][column over x], as Plotly's contour/surface take them.
export function surfaceGrid({ coefficients, factors, i, j, heldCoded, steps = 31, range = 1 }) {
  const k = factors.length;
  const compiled = compileModel(coefficients, k);
  const cx = linspace(-range, range, steps);
  const cy = linspace(-range, range, steps);
  const point = heldCoded.slice(0, k);
  const z = cy.map((yc) =>
    cx.map((xc) => {
      point[i] = xc;
      point[j] = yc;
      return evaluateCoded(compiled, point);
    }),
  );
  return {
    x: cx.map((c) => toActual(factors[i], c)),
    y: cy.map((c) => toActual(factors[j], c)),
    z,
  };
}
