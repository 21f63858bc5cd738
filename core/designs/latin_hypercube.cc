// Maximin Latin hypercube: pairwise-exchange descent on the Morris–Mitchell phi_p criterion from seeded starts.
#include "core/designs/latin_hypercube.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "core/designs/factorial.h"
#include "core/designs/run_order.h"

namespace fieldtune {
namespace {

// phi_p's exponent: Morris & Mitchell (1995) show that for large p minimising phi_p ranks designs by their smallest
// distance first and by how many pairs sit at it second (the maximin order); p = 50 is large enough for that on the
// integer level grid of a few hundred runs while d^-50 stays far inside a double's range (d >= 1 on that grid).
constexpr double kMaximinPhiP = 50.0;
// Seeded starting permutations tried; the search keeps the best descent. A fixed list, so the design is fixed.
constexpr int kStarts = 16;
// The work, in exchange terms, that caps the starts for large designs (about a second on a 2-core machine).
constexpr double kWorkBudget = 4e6;
constexpr uint64_t kStartSeed = 0x4c48442d6d61786dULL;  // "LHD-maxm": any fixed constant; only reproducibility matters

// The squared distances between runs, kept up to date through exchanges, on the doubled level grid (coordinate
// 2 level, so that the centre, level (n-1)/2, is an integer n-1 for even n too), and phi_p's terms
// (d^2 / scale)^(-p/2) from a table over every squared distance the grid can hold (4 k (n-1)^2 + 1 entries); the
// scale keeps the terms near 1 whatever n is. Rows past the design's n runs are fixed points (the centre run) that
// take part in the distances but are never exchanged.
class PhiTerms {
 public:
  PhiTerms(const std::vector<std::vector<int>>& grid, int k, int n)
      : grid_(grid), rows_(static_cast<int>(grid.size())), d2_(rows_ * rows_, 0) {
    const double scale = static_cast<double>(k) * (n - 1) * (n - 1);
    term_.resize(4 * static_cast<size_t>(k) * (n - 1) * (n - 1) + 1);
    for (size_t d2 = 1; d2 < term_.size(); ++d2) term_[d2] = std::pow(d2 / scale, -kMaximinPhiP / 2.0);
    // Two equal runs (only a run on the appended centre: Latin runs differ in every factor) count as if half the
    // smallest positive squared distance apart: worse than any distinct pair, and finite so the sums stay comparable
    // (for k = 1 and odd n a run on the centre cannot be avoided).
    term_[0] = term_[1] * std::pow(2.0, kMaximinPhiP / 2.0);
    for (int i = 0; i < rows_; ++i) {
      for (int j = i + 1; j < rows_; ++j) {
        int d2 = 0;
        for (int c = 0; c < k; ++c) d2 += Square(grid[i][c] - grid[j][c]);
        d2_[i * rows_ + j] = d2_[j * rows_ + i] = d2;
      }
    }
  }

  double Total() const {
    double total = 0;
    for (int i = 0; i < rows_; ++i) {
      for (int j = i + 1; j < rows_; ++j) total += term_[d2_[i * rows_ + j]];
    }
    return total;
  }

  // The change of the phi_p sum if runs a and b exchanged their levels of factor c (the pair a, b keeps its
  // distance), and, when `apply`, the exchange made in the distances (the caller swaps the levels themselves).
  double ExchangeDelta(int a, int b, int c, bool apply) {
    const int la = grid_[a][c], lb = grid_[b][c];
    double delta = 0;
    for (int m = 0; m < rows_; ++m) {
      if (m == a || m == b) continue;
      const int lm = grid_[m][c];
      const int a_new = d2_[a * rows_ + m] - Square(la - lm) + Square(lb - lm);
      const int b_new = d2_[b * rows_ + m] - Square(lb - lm) + Square(la - lm);
      delta += term_[a_new] - term_[d2_[a * rows_ + m]] + term_[b_new] - term_[d2_[b * rows_ + m]];
      if (apply) {
        d2_[a * rows_ + m] = d2_[m * rows_ + a] = a_new;
        d2_[b * rows_ + m] = d2_[m * rows_ + b] = b_new;
      }
    }
    return delta;
  }

 private:
  static int Square(int v) { return v * v; }
  const std::vector<std::vector<int>>& grid_;
  int rows_;
  std::vector<int> d2_;       // rows x rows squared distances
  std::vector<double> term_;  // phi_p term by squared distance
};

}  // namespace

double LatinLevelCoded(int level, int n) { return n == 1 ? 0.0 : -1.0 + 2.0 * level / (n - 1); }

std::vector<std::vector<int>> MaximinLatinHypercubeLevels(int k, int n, LatinCentre centre) {
  assert(k >= 1 && n >= 2);
  // Fewer starts for large designs, so that a request for one stays well under a second; a fixed rule of k and n,
  // so the design is still fixed. One start's descent costs about k n^3 exchange terms per sweep.
  const double sweep_cost = static_cast<double>(k) * n * n * n;
  const int starts = static_cast<int>(std::clamp(kWorkBudget / sweep_cost, 1.0, static_cast<double>(kStarts)));
  SplitMix64 rng(kStartSeed);
  std::vector<std::vector<int>> best;
  double best_total = INFINITY;
  for (int start = 0; start < starts; ++start) {
    std::vector<std::vector<int>> grid(n, std::vector<int>(k));  // doubled levels: 2 level
    for (int i = 0; i < n; ++i) grid[i][0] = 2 * i;
    for (int c = 1; c < k; ++c) {
      std::vector<int> levels(n);
      std::iota(levels.begin(), levels.end(), 0);
      Shuffle(levels, rng);
      for (int i = 0; i < n; ++i) grid[i][c] = 2 * levels[i];
    }
    if (centre == LatinCentre::kAvoid) grid.push_back(std::vector<int>(k, n - 1));  // the centre run, fixed
    PhiTerms phi(grid, k, n);
    double total = phi.Total();
    // Descent: every improving exchange of two runs' levels in one factor, until a full sweep finds none. The margin
    // relative to the sum keeps rounding from making the descent cycle; the sum is recomputed after each exchange
    // (a running sum of terms spanning 30 orders of magnitude loses them all and can turn negative).
    for (bool improved = k > 1; improved;) {
      improved = false;
      for (int c = 1; c < k; ++c) {
        for (int i = 0; i < n; ++i) {
          for (int j = i + 1; j < n; ++j) {
            const double delta = phi.ExchangeDelta(i, j, c, false);
            if (delta < -1e-12 * total) {
              phi.ExchangeDelta(i, j, c, true);
              std::swap(grid[i][c], grid[j][c]);
              total = phi.Total();
              improved = true;
            }
          }
        }
      }
    }
    if (best.empty() || total < best_total) {
      best_total = total;
      best.assign(n, std::vector<int>(k));
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < k; ++c) best[i][c] = grid[i][c] / 2;
      }
    }
  }
  return best;
}

StatusOr<Design> GenerateMaximinLatinHypercube(const DesignSpec& spec) {
  if (spec.k < 1 || spec.k > kMaxLatinFactors) {
    return InvalidArgumentError("k: a maximin Latin hypercube has 1 to " + std::to_string(kMaxLatinFactors) +
                                " factors, not " + std::to_string(spec.k));
  }
  if (spec.points < 2 || spec.points > kMaxLatinPoints) {
    return InvalidArgumentError("points: a maximin Latin hypercube has 2 to " + std::to_string(kMaxLatinPoints) +
                                " runs, not " + std::to_string(spec.points));
  }
  if (spec.blocks != 1) return InvalidArgumentError("blocks: a maximin Latin hypercube has 1 block");
  if (spec.fraction != Fraction::kFull) {
    return InvalidArgumentError("fraction: a maximin Latin hypercube is not fractioned");
  }
  const LatinCentre centre = spec.centre_points > 0 ? LatinCentre::kAvoid : LatinCentre::kNone;
  const std::vector<std::vector<int>> levels = MaximinLatinHypercubeLevels(spec.k, spec.points, centre);
  Design design;
  design.blocks = 1;
  for (int r = 0; r < spec.replicates; ++r) {
    for (const std::vector<int>& row : levels) {
      DesignRun run;
      run.block = 1;
      for (int level : row) run.coded.push_back(LatinLevelCoded(level, spec.points));
      run.point_type = PointType::kLatin;
      design.runs.push_back(std::move(run));
    }
  }
  AppendCentreRuns(spec.k, spec.centre_points, 1, &design.runs);
  return design;
}

}  // namespace fieldtune
