// Ground-truth response surfaces of the field simulator: the randomised families and their true optimum.
// The ranges below are chosen to look like field data on a success rate (a best setting of 70-95 %, a spread of tens
// of points over the region), not to favour any strategy; they are documented per family.
#include "core/ground_truth.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include "core/designs/run_order.h"

namespace fieldtune {
namespace {

constexpr int kK = kGroundTruthFactors;
constexpr std::array<GroundTruthFamily, 6> kAll = {GroundTruthFamily::kSeed,    GroundTruthFamily::kQuadratic,
                                                   GroundTruthFamily::kPeaks,   GroundTruthFamily::kPlateau,
                                                   GroundTruthFamily::kRidge,   GroundTruthFamily::kCliff};

using Vec = std::array<double, kK>;

// Uniform and normal variates from splitmix64 (the same numbers on every platform).
class Draw {
 public:
  Draw(GroundTruthFamily family, uint64_t seed)
      : bits_(seed * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(family) * 0xbf58476d1ce4e5b9ULL + 1) {}
  double Uniform() { return static_cast<double>(bits_.Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Below(int n) { return static_cast<int>(bits_.Below(static_cast<uint64_t>(n))); }
  double Sign() { return Uniform() < 0.5 ? -1.0 : 1.0; }
  double Normal() {  // Box–Muller
    const double u1 = std::max(Uniform(), 1e-300), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  Vec UnitVector() {
    Vec v;
    double n = 0;
    do {
      for (double& c : v) c = Normal();
      n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    } while (n < 1e-6);
    for (double& c : v) c /= n;
    return v;
  }

 private:
  SplitMix64 bits_;
};

double Dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec Cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
// A unit vector orthogonal to the unit vector `d`, random.
Vec Orthogonal(const Vec& d, Draw& draw) {
  for (;;) {
    Vec e = draw.UnitVector();
    const double p = Dot(e, d);
    for (int i = 0; i < kK; ++i) e[i] -= p * d[i];
    const double n = std::sqrt(Dot(e, e));
    if (n > 1e-3) {
      for (double& c : e) c /= n;
      return e;
    }
  }
}

void AddOuter(GroundTruth& t, const Vec& v, double scale) {  // Q += scale * v v'
  for (int i = 0; i < kK; ++i) {
    for (int j = 0; j < kK; ++j) t.quadratic[i * kK + j] += scale * v[i] * v[j];
  }
}

// The seed paper's coded model (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92):
// phi = 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2.
void Seed(GroundTruth& t) {
  t.shape = "the seed paper's quadratic";
  t.constant = 40.80;
  t.linear = {6.625, -3.125, -6.25};
  t.quadratic = {7.975, 9.25 / 2, -6.00 / 2,  //
                 9.25 / 2, 6.475, 13.50 / 2,  //
                 -6.00 / 2, 13.50 / 2, 7.225};
}

// f(x) = f* + g'(x - x*) - (x - x*)' H (x - x*) with H = R diag(l) R' positive definite (eigenvalues 0.3-1 before
// scaling, so the curvature differs up to about 3x between directions) and g_i pointing out of the cube in the
// coordinates where x* is on the boundary (0 elsewhere). f is concave and x* satisfies the KKT conditions, so x* is
// the maximum over the cube: a corner (3 coordinates at +-1), an edge (2), a face (1) or an interior point (0), one of
// the four with equal probability; free coordinates uniform in [-0.7, 0.7]. f* is 70-95 %, and the whole is scaled so
// that the worst corner of the cube is 30-60 points below f* (a concave function is lowest at a vertex).
void Quadratic(GroundTruth& t, Draw& draw) {
  static const char* const kShapes[] = {"optimum at a corner", "optimum on an edge", "optimum on a face",
                                        "optimum inside the cube"};
  const int kind = draw.Below(4);
  const int active = 3 - kind;
  t.shape = kShapes[kind];
  std::array<int, kK> order = {0, 1, 2};
  for (int i = kK - 1; i > 0; --i) std::swap(order[i], order[draw.Below(i + 1)]);
  Vec xs{}, g{};
  for (int n = 0; n < kK; ++n) {
    const int i = order[n];
    if (n < active) {
      xs[i] = draw.Sign();
      g[i] = xs[i] * draw.Uniform(0.5, 1.5);
    } else {
      xs[i] = draw.Uniform(-0.7, 0.7);
    }
  }
  // A random rotation from Gram–Schmidt on normal vectors.
  const Vec r0 = draw.UnitVector();
  const Vec r1 = Orthogonal(r0, draw);
  const Vec r2 = Cross(r0, r1);
  double h[kK][kK] = {};
  const Vec lambda = {draw.Uniform(0.3, 1.0), draw.Uniform(0.3, 1.0), draw.Uniform(0.3, 1.0)};
  for (int i = 0; i < kK; ++i) {
    for (int j = 0; j < kK; ++j) h[i][j] = lambda[0] * r0[i] * r0[j] + lambda[1] * r1[i] * r1[j] + lambda[2] * r2[i] * r2[j];
  }
  auto deviation = [&](const Vec& x) {  // g'(x - x*) - (x - x*)'H(x - x*)
    Vec d;
    for (int i = 0; i < kK; ++i) d[i] = x[i] - xs[i];
    double q = 0;
    for (int i = 0; i < kK; ++i) {
      for (int j = 0; j < kK; ++j) q += d[i] * h[i][j] * d[j];
    }
    return Dot(g, d) - q;
  };
  double worst = 0;
  for (int c = 0; c < 8; ++c) {
    worst = std::min(worst, deviation({c & 1 ? 1.0 : -1.0, c & 2 ? 1.0 : -1.0, c & 4 ? 1.0 : -1.0}));
  }
  const double f_star = draw.Uniform(70.0, 95.0);
  const double scale = draw.Uniform(30.0, 60.0) / std::max(-worst, 1e-9);
  // Expand: constant = f* - s(g'x* + x*'Hx*), linear = s(g + 2Hx*), Q = -sH.
  double hx[kK] = {}, xhx = 0;
  for (int i = 0; i < kK; ++i) {
    for (int j = 0; j < kK; ++j) hx[i] += h[i][j] * xs[j];
    xhx += xs[i] * hx[i];
  }
  t.constant = f_star - scale * (Dot(g, xs) + xhx);
  for (int i = 0; i < kK; ++i) {
    t.linear[i] = scale * (g[i] + 2 * hx[i]);
    for (int j = 0; j < kK; ++j) t.quadratic[i * kK + j] = -scale * h[i][j];
  }
}

// A plane of 30-50 % at the centre rising 3-8 points per coded unit in a random direction, plus one or two (equal
// odds) Gaussian peaks centred uniformly in [-0.9, 0.9]^3 with sigma 0.2-0.5 coded and height 10-40 points.
void Peaks(GroundTruth& t, Draw& draw) {
  t.constant = draw.Uniform(30.0, 50.0);
  const Vec d = draw.UnitVector();
  const double slope = draw.Uniform(3.0, 8.0);
  for (int i = 0; i < kK; ++i) t.linear[i] = slope * d[i];
  const int n = draw.Uniform() < 0.5 ? 1 : 2;
  t.shape = n == 1 ? "a slope and one peak" : "a slope and two peaks";
  for (int p = 0; p < n; ++p) {
    GaussianPeak peak;
    peak.centre = {draw.Uniform(-0.9, 0.9), draw.Uniform(-0.9, 0.9), draw.Uniform(-0.9, 0.9)};
    peak.sigma = draw.Uniform(0.2, 0.5);
    peak.height = draw.Uniform(10.0, 40.0);
    t.peaks.push_back(peak);
  }
}

// floor + (ceiling - floor) * logistic(s): floor 10-35 %, ceiling 80-95 %; s = s0 + w'x with s0 in [-1.5, 1] and w
// a random direction of steepness 2-5 per coded unit, so the top of the cube reaches well into the plateau; with
// probability 1/2 one random factor instead has an interior optimum, -q (x_j - c)^2 with q 1.5-4 and c in [-0.6, 0.6].
void Plateau(GroundTruth& t, Draw& draw) {
  t.saturating = true;
  t.floor = draw.Uniform(10.0, 35.0);
  t.ceiling = draw.Uniform(80.0, 95.0);
  t.constant = draw.Uniform(-1.5, 1.0);
  Vec w = draw.UnitVector();
  const bool curved = draw.Uniform() < 0.5;
  t.shape = curved ? "a plateau with an interior optimum in one factor" : "a plateau";
  if (curved) {
    const int j = draw.Below(kK);
    w[j] = 0;
    const double n = std::sqrt(Dot(w, w));
    for (double& c : w) c = n > 1e-6 ? c / n : 0.0;
    const double q = draw.Uniform(1.5, 4.0), c = draw.Uniform(-0.6, 0.6);
    t.quadratic[j * kK + j] = -q;  // -q (x_j - c)^2 = -q x_j^2 + 2qc x_j - qc^2
    t.linear[j] += 2 * q * c;
    t.constant -= q * c * c;
  }
  const double steep = draw.Uniform(2.0, 5.0);
  for (int i = 0; i < kK; ++i) t.linear[i] += steep * w[i];
}

// 50-65 % at the centre rising 8-16 points per coded unit along a random direction d; across it (a random e ⟂ d) a
// crest of width parameter 15-30 points per squared coded unit whose position bends with the distance along d
// (bend -0.5..0.5, offset -0.3..0.3); the third direction v = d × e has an interior optimum v0 in [-0.4, 0.4] with
// curvature 4-10. The top is usually on the boundary, where the ridge leaves the cube.
void Ridge(GroundTruth& t, Draw& draw) {
  t.shape = "a bent rising ridge";
  t.constant = draw.Uniform(50.0, 65.0);
  const Vec d = draw.UnitVector();
  const Vec e = Orthogonal(d, draw);
  const Vec v = Cross(d, e);
  const double rise = draw.Uniform(8.0, 16.0);
  for (int i = 0; i < kK; ++i) {
    t.linear[i] = rise * d[i];
    t.ridge_along[i] = d[i];
    t.ridge_across[i] = e[i];
  }
  t.ridge_width = draw.Uniform(15.0, 30.0);
  t.ridge_bend = draw.Uniform(-0.5, 0.5);
  t.ridge_offset = draw.Uniform(-0.3, 0.3);
  const double q = draw.Uniform(4.0, 10.0), v0 = draw.Uniform(-0.4, 0.4);
  AddOuter(t, v, -q);  // -q (v'x - v0)^2
  for (int i = 0; i < kK; ++i) t.linear[i] += 2 * q * v0 * v[i];
  t.constant -= q * v0 * v0;
}

// 55-75 % at the centre, rising 10-20 points per coded unit towards a threshold in [-0.3, 0.6] of one random factor
// (either sign), beyond which success drops by 40-70 points within a few hundredths of a coded unit (logistic of
// width 0.03); the other factors have interior optima in [-0.6, 0.6] with curvature 3-10. The best setting sits just
// before the cliff.
void Cliff(GroundTruth& t, Draw& draw) {
  t.shape = "a rise to a cliff in one factor";
  t.constant = draw.Uniform(55.0, 75.0);
  t.cliff_factor = draw.Below(kK);
  t.cliff_sign = draw.Sign();
  t.cliff_threshold = draw.Uniform(-0.3, 0.6);
  t.cliff_width = 0.03;
  t.cliff_drop = draw.Uniform(40.0, 70.0);
  for (int i = 0; i < kK; ++i) {
    if (i == t.cliff_factor) {
      t.linear[i] = t.cliff_sign * draw.Uniform(10.0, 20.0);
    } else {
      const double q = draw.Uniform(3.0, 10.0), c = draw.Uniform(-0.6, 0.6);
      t.quadratic[i * kK + i] = -q;
      t.linear[i] = 2 * q * c;
      t.constant -= q * c * c;
    }
  }
}

}  // namespace

const char* GroundTruthFamilyName(GroundTruthFamily family) {
  switch (family) {
    case GroundTruthFamily::kSeed: return "seed";
    case GroundTruthFamily::kQuadratic: return "quadratic";
    case GroundTruthFamily::kPeaks: return "peaks";
    case GroundTruthFamily::kPlateau: return "plateau";
    case GroundTruthFamily::kRidge: return "ridge";
    case GroundTruthFamily::kCliff: return "cliff";
  }
  return "unknown";
}

StatusOr<GroundTruthFamily> ParseGroundTruthFamily(const std::string& name) {
  for (GroundTruthFamily family : kAll) {
    if (name == GroundTruthFamilyName(family)) return family;
  }
  return InvalidArgumentError("unknown ground-truth family '" + name +
                              "' (seed, quadratic, peaks, plateau, ridge, cliff)");
}

std::vector<GroundTruthFamily> AllGroundTruthFamilies() { return {kAll.begin(), kAll.end()}; }

GroundTruth MakeGroundTruth(GroundTruthFamily family, uint64_t seed) {
  GroundTruth t;
  t.family = family;
  t.seed = family == GroundTruthFamily::kSeed ? 0 : seed;
  Draw draw(family, seed);
  switch (family) {
    case GroundTruthFamily::kSeed: Seed(t); break;
    case GroundTruthFamily::kQuadratic: Quadratic(t, draw); break;
    case GroundTruthFamily::kPeaks: Peaks(t, draw); break;
    case GroundTruthFamily::kPlateau: Plateau(t, draw); break;
    case GroundTruthFamily::kRidge: Ridge(t, draw); break;
    case GroundTruthFamily::kCliff: Cliff(t, draw); break;
  }
  return t;
}

double TrueSuccessRate(const GroundTruth& t, const std::vector<double>& x) {
  assert(x.size() == kK);
  double s = t.constant;
  for (int i = 0; i < kK; ++i) {
    s += t.linear[i] * x[i];
    for (int j = 0; j < kK; ++j) s += t.quadratic[i * kK + j] * x[i] * x[j];
  }
  if (t.ridge_width != 0.0) {
    double along = 0, across = 0;
    for (int i = 0; i < kK; ++i) {
      along += t.ridge_along[i] * x[i];
      across += t.ridge_across[i] * x[i];
    }
    const double u = across - t.ridge_bend * along * along - t.ridge_offset;
    s -= t.ridge_width * u * u;
  }
  double v = t.saturating ? t.floor + (t.ceiling - t.floor) / (1.0 + std::exp(-s)) : s;
  for (const GaussianPeak& p : t.peaks) {
    double r2 = 0;
    for (int i = 0; i < kK; ++i) r2 += (x[i] - p.centre[i]) * (x[i] - p.centre[i]);
    v += p.height * std::exp(-r2 / (2.0 * p.sigma * p.sigma));
  }
  if (t.cliff_factor >= 0) {
    v -= t.cliff_drop / (1.0 + std::exp(-(t.cliff_sign * x[t.cliff_factor] - t.cliff_threshold) / t.cliff_width));
  }
  return std::clamp(v, 0.0, 100.0);
}

TrueOptimum FindTrueOptimum(const GroundTruth& truth) {
  constexpr int kGrid = 41;
  TrueOptimum best;
  best.value = -1.0;
  std::vector<double> x(kK);
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      for (int l = 0; l < kGrid; ++l) {
        x = {-1.0 + 2.0 * i / (kGrid - 1), -1.0 + 2.0 * j / (kGrid - 1), -1.0 + 2.0 * l / (kGrid - 1)};
        const double v = TrueSuccessRate(truth, x);
        if (v > best.value) best = {x, v};
      }
    }
  }
  // Coordinate refinement with a shrinking step, staying in the cube.
  for (double step = 2.0 / (kGrid - 1); step > 1e-6; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int d = 0; d < kK; ++d) {
        for (double sign : {-1.0, 1.0}) {
          x = best.coded;
          x[d] = std::clamp(x[d] + sign * step, -1.0, 1.0);
          const double v = TrueSuccessRate(truth, x);
          if (v > best.value + 1e-12) {
            best = {x, v};
            improved = true;
          }
        }
      }
    }
  }
  return best;
}

}  // namespace fieldtune
