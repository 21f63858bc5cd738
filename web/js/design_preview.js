// Client-side preview of a design's runs in standard order (one block, before randomisation), so the create form
// can show the run sheet before the study exists. The server (core/designs) generates the real runs on create;
// the tables here follow the same standard order (Box-Behnken groups as core/designs/box_behnken.cc). Pure.

// Box-Behnken factor groups per k (0-based), as Box & Behnken (1960) / R rsm::bbd.
const kBoxBehnkenGroups = {
  3: [[0, 1], [0, 2], [1, 2]],
  4: [[0, 1], [2, 3], [0, 3], [1, 2], [0, 2], [1, 3]],
  5: [[0, 1], [0, 2], [2, 3], [3, 4], [1, 4], [0, 3], [0, 4], [1, 2], [1, 3], [2, 4]],
  6: [[0, 1, 3], [1, 2, 4], [2, 3, 5], [0, 3, 4], [1, 4, 5], [0, 2, 5]],
  7: [[3, 4, 5], [0, 5, 6], [1, 4, 6], [0, 1, 3], [2, 3, 6], [0, 2, 4], [1, 2, 5]],
};

const sign = (index, j) => ((index >> j) & 1 ? 1 : -1);

function twoLevel(k, half) {
  const base = half ? k - 1 : k;
  const out = [];
  for (let i = 0; i < 2 ** base; i += 1) {
    const p = Array.from({ length: k }, (_, j) => (j < base ? sign(i, j) : 0));
    if (half) p[k - 1] = p.slice(0, base).reduce((a, b) => a * b, 1);
    out.push(p);
  }
  return out;
}

function centres(k, count) {
  return Array.from({ length: count }, () => new Array(k).fill(0));
}

function repeat(points, times) {
  const out = [];
  for (let r = 0; r < times; r += 1) out.push(...points.map((p) => p.slice()));
  return out;
}

// Coded runs for spec {type, centre_points, replicates, alpha, alpha_value, fraction} and k factors.
// Returns {runs: [[coded...]], alpha} or {error: i18n key, params}.
export function previewDesign(spec, k) {
  const centre = Number(spec.centre_points || 0);
  const replicates = Math.max(1, Number(spec.replicates || 1));
  if (spec.type === 'box_behnken') {
    const groups = kBoxBehnkenGroups[k];
    if (!groups) return { error: 'preview.bbd_k', params: { k } };
    const points = [];
    for (const group of groups) {
      for (let i = 0; i < 2 ** group.length; i += 1) {
        const p = new Array(k).fill(0);
        group.forEach((factor, j) => {
          p[factor] = sign(i, j);
        });
        points.push(p);
      }
    }
    return { runs: [...repeat(points, replicates), ...centres(k, centre)] };
  }
  if (spec.type === 'factorial_2level') {
    return { runs: [...repeat(twoLevel(k, false), replicates), ...centres(k, centre)] };
  }
  if (spec.type === 'factorial_3level') {
    const points = [];
    for (let i = 0; i < 3 ** k; i += 1) {
      let rest = i;
      points.push(Array.from({ length: k }, () => {
        const digit = rest % 3;
        rest = Math.floor(rest / 3);
        return digit - 1;
      }));
    }
    return { runs: [...repeat(points, replicates), ...centres(k, centre)] };
  }
  if (spec.type === 'central_composite') {
    if (k < 2) return { error: 'preview.ccd_k', params: { k } };
    const half = spec.fraction === 'half';
    const factorial = repeat(twoLevel(k, half), replicates);
    const alphaKinds = {
      rotatable: () => (factorial.length / replicates) ** 0.25,
      spherical: () => Math.sqrt(k),
      face_centred: () => 1,
      custom: () => Number(spec.alpha_value),
    };
    const alphaOf = alphaKinds[spec.alpha || 'rotatable'];
    if (!alphaOf) return { error: 'preview.alpha_server', params: {} };
    const alpha = alphaOf();
    if (!(alpha > 0)) return { error: 'preview.alpha_value', params: {} };
    const axial = [];
    for (let r = 0; r < replicates; r += 1) {
      for (let j = 0; j < k; j += 1) {
        for (const s of [-1, 1]) {
          const p = new Array(k).fill(0);
          p[j] = s * alpha;
          axial.push(p);
        }
      }
    }
    const runs = [...factorial, ...axial, ...centres(k, centre + Number(spec.axial_centre_points || 0))];
    if (spec.inscribed) for (const p of runs) p.forEach((x, j) => { p[j] = x / alpha; });
    return { runs, alpha };
  }
  return { error: 'preview.unknown_type', params: { type: spec.type } };
}
