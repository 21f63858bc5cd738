// Plotly figure specs for the analysis page: diagnostics, contour and 3D surface with design points and optimum.
// Pure builders returning {data, layout}; the page hands them to Plotly.react.
import { normalPlotPoints } from './stats.js';
import { toCoded } from './surface.js';

const kMargin = { l: 60, r: 20, t: 40, b: 50 };
const axisTitle = (text) => ({ title: { text } });

export function predictedVsActual(diagnostics, labels) {
  const actual = diagnostics.map((d) => d.actual);
  const predicted = diagnostics.map((d) => d.predicted);
  const finite = [...actual, ...predicted].filter(Number.isFinite);
  const lo = Math.min(...finite);
  const hi = Math.max(...finite);
  return {
    data: [
      { type: 'scatter', mode: 'markers', x: actual, y: predicted, text: diagnostics.map((d) => `#${d.run}`), name: labels.runs, marker: { size: 9 } },
      { type: 'scatter', mode: 'lines', x: [lo, hi], y: [lo, hi], name: 'y = x', line: { dash: 'dot', color: '#888' } },
    ],
    layout: { title: { text: labels.title }, margin: kMargin, xaxis: axisTitle(labels.actual), yaxis: axisTitle(labels.predicted), showlegend: false },
  };
}

export function residualsVsRun(diagnostics, labels) {
  const y = diagnostics.map((d) => d.student_external ?? d.residual);
  const n = diagnostics.length;
  const limit = 3;
  return {
    data: [
      { type: 'scatter', mode: 'lines+markers', x: diagnostics.map((d) => d.run), y, name: labels.residual, marker: { size: 8 } },
      { type: 'scatter', mode: 'lines', x: [1, Math.max(1, n)], y: [limit, limit], line: { dash: 'dash', color: '#c0392b' }, hoverinfo: 'skip' },
      { type: 'scatter', mode: 'lines', x: [1, Math.max(1, n)], y: [-limit, -limit], line: { dash: 'dash', color: '#c0392b' }, hoverinfo: 'skip' },
    ],
    layout: { title: { text: labels.title }, margin: kMargin, xaxis: axisTitle(labels.run), yaxis: axisTitle(labels.residual), showlegend: false },
  };
}

export function normalPlot(diagnostics, labels) {
  const points = normalPlotPoints(diagnostics.map((d) => d.student_external ?? d.residual));
  const finite = points.map((p) => p.value);
  const lo = Math.min(...finite, -2);
  const hi = Math.max(...finite, 2);
  return {
    data: [
      { type: 'scatter', mode: 'markers', x: points.map((p) => p.value), y: points.map((p) => p.z), text: points.map((p) => `${(100 * p.p).toFixed(1)} %`), marker: { size: 8 } },
      { type: 'scatter', mode: 'lines', x: [lo, hi], y: [lo, hi], line: { dash: 'dot', color: '#888' }, hoverinfo: 'skip' },
    ],
    layout: { title: { text: labels.title }, margin: kMargin, xaxis: axisTitle(labels.residual), yaxis: axisTitle(labels.quantile), showlegend: false },
  };
}

// Trials (design points) near the slice: every factor other than i, j within `tolerance` coded of its held value.
function pointsOnSlice(points, factors, i, j, heldCoded, tolerance = 0.05) {
  return points.filter((p) => factors.every((f, m) => m === i || m === j || Math.abs(toCoded(f, p.settings[m]) - heldCoded[m]) <= tolerance));
}

// Contour (2D) or surface (3D) of `grid` ({x, y, z} in natural units, from GET /surface via surface.js plotGrid)
// over factors i and j with the others held; design points and the optimum (natural settings array, predicted) marked.
export function responseSurface({ grid, factors, i, j, heldCoded, points, optimum, labels, kind = 'contour', compact = false }) {
  const fx = factors[i];
  const fy = factors[j];
  const name = (f) => (f.unit ? `${f.label || f.key} (${f.unit})` : f.label || f.key);
  const slice = pointsOnSlice(points, factors, i, j, heldCoded);
  // The optimum is marked only on the slice it lies on (its other factors at the held values).
  const onSlice = optimum && pointsOnSlice([optimum], factors, i, j, heldCoded).length === 1 ? optimum : null;
  const data = [];
  if (kind === 'contour') {
    // A thin colour bar (under the plot on a phone) instead of 40 % of a narrow plot's width.
    const colorbar = compact
      ? { orientation: 'h', thickness: 10, len: 1, y: -0.32, yanchor: 'top', title: { text: labels.response, side: 'top' } }
      : { thickness: 14, len: 0.9, title: { text: labels.response } };
    data.push({ type: 'contour', x: grid.x, y: grid.y, z: grid.z, colorscale: 'Viridis', contours: { showlabels: true }, name: labels.response, colorbar });
    data.push({ type: 'scatter', mode: 'markers', x: slice.map((p) => p.settings[i]), y: slice.map((p) => p.settings[j]), name: labels.designPoints, marker: { color: '#fff', size: 9, line: { color: '#000', width: 1.5 } } });
    if (onSlice) data.push({ type: 'scatter', mode: 'markers+text', x: [onSlice.settings[i]], y: [onSlice.settings[j]], text: [labels.optimum], textposition: 'top center', name: labels.optimum, marker: { symbol: 'star', size: 18, color: '#e74c3c' } });
    return {
      data,
      layout: {
        title: { text: labels.title, x: 0.01, xanchor: 'left' }, // left: the toolbar sits on the right
        margin: compact ? { l: 50, r: 10, t: 40, b: 50 } : kMargin,
        xaxis: axisTitle(name(fx)),
        yaxis: axisTitle(name(fy)),
        showlegend: !compact,
        legend: { orientation: 'h', y: -0.2 },
      },
      slice,
    };
  }
  data.push({ type: 'surface', x: grid.x, y: grid.y, z: grid.z, colorscale: 'Viridis', opacity: 0.9, name: labels.response, showscale: false });
  data.push({ type: 'scatter3d', mode: 'markers', x: slice.map((p) => p.settings[i]), y: slice.map((p) => p.settings[j]), z: slice.map((p) => p.value), name: labels.designPoints, marker: { size: 4, color: '#000' } });
  if (onSlice) data.push({ type: 'scatter3d', mode: 'markers', x: [onSlice.settings[i]], y: [onSlice.settings[j]], z: [onSlice.predicted], name: labels.optimum, marker: { size: 7, color: '#e74c3c', symbol: 'diamond' } });
  return {
    data,
    layout: {
      title: { text: labels.title, x: 0.01, xanchor: 'left' },
      margin: { l: 0, r: 0, t: 40, b: 0 },
      scene: { xaxis: axisTitle(name(fx)), yaxis: axisTitle(name(fy)), zaxis: axisTitle(labels.response) },
      legend: { orientation: 'h' },
    },
    slice,
  };
}
