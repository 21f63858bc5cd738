// The response surface as the API computes it (GET /studies/{id}/surface: the fitted model's predicted mean on a
// grid, by core's prediction): the query for a slice and the answer as Plotly's x, y, z. The dashboard does not
// evaluate the model itself. Also the coding of factor values the sliders and labels show. Pure (no DOM).

// Coded value (x - mid) / half-range of a natural value of factor {low, high}, and back.
export function toCoded(factor, x) {
  return (x - (factor.low + factor.high) / 2) / ((factor.high - factor.low) / 2);
}
export function toActual(factor, c) {
  return (factor.low + factor.high) / 2 + (c * (factor.high - factor.low)) / 2;
}

// The GET /studies/{id}/surface path for factors i (x axis) and j (y axis) of `factors`, the others held at
// heldCoded[m], `steps` points per axis.
export function surfacePath(studyId, { response, factors, i, j, heldCoded, steps = 31 }) {
  const fixed = factors
    .map((f, m) => (m === i || m === j ? null : `${f.key}:${heldCoded[m] ?? 0}`))
    .filter((item) => item !== null)
    .join(',');
  const query = new URLSearchParams({ response, x: factors[i].key, y: factors[j].key, n: String(steps) });
  if (fixed) query.set('fixed', fixed);
  return `/studies/${studyId}/surface?${query}`;
}

// The API's answer as Plotly takes it: natural-unit axes and z[row over y][column over x].
export function plotGrid(answer) {
  return { x: answer.x.actual, y: answer.y.actual, z: answer.z };
}
