// Box–Behnken designs (Box & Behnken 1960, Technometrics 2(4):455-475), groups as in R rsm::bbd.
#include "core/designs/box_behnken.h"

#include <string>

#include "core/designs/factorial.h"

namespace fieldtune {

std::vector<std::vector<int>> BoxBehnkenGroups(int k) {
  // rsm::bbd's reference table with its 1-based factor numbers lowered by one.
  switch (k) {
    case 3:
      return {{0, 1}, {0, 2}, {1, 2}};
    case 4:
      return {{0, 1}, {2, 3}, {0, 3}, {1, 2}, {0, 2}, {1, 3}};
    case 5:
      return {{0, 1}, {0, 2}, {2, 3}, {3, 4}, {1, 4}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {2, 4}};
    case 6:  // 6 triples covering every pair (x1x4, x2x5, x3x6 twice). An older rsm release had {1,5,6} for the
             // fifth triple, which leaves x2x6 unestimable; Box & Behnken's table and later rsm have {2,5,6}.
      return {{0, 1, 3}, {1, 2, 4}, {2, 3, 5}, {0, 3, 4}, {1, 4, 5}, {0, 2, 5}};
    case 7:  // the Fano plane: 7 triples, each pair of factors in exactly one
      return {{3, 4, 5}, {0, 5, 6}, {1, 4, 6}, {0, 1, 3}, {2, 3, 6}, {0, 2, 4}, {1, 2, 5}};
    default:
      return {};
  }
}

int BoxBehnkenGroupsPerBlock(int k, int blocks) {
  const int groups = static_cast<int>(BoxBehnkenGroups(k).size());
  if (blocks == 1) return groups;
  if ((k == 4 && blocks == 3) || (k == 5 && blocks == 2)) return groups / blocks;
  return 0;
}

StatusOr<Design> GenerateBoxBehnken(const DesignSpec& spec) {
  if (spec.k < 3 || spec.k > 7) {
    return InvalidArgumentError("k: Box-Behnken designs are tabled for 3 to 7 factors, not " + std::to_string(spec.k));
  }
  if (spec.fraction != Fraction::kFull) return InvalidArgumentError("fraction: a Box-Behnken design is not fractioned");
  const int per_block = BoxBehnkenGroupsPerBlock(spec.k, spec.blocks);
  if (per_block == 0) {
    return InvalidArgumentError("blocks: a Box-Behnken design has 1 block, or 3 for k = 4 and 2 for k = 5; not " +
                                std::to_string(spec.blocks) + " for k = " + std::to_string(spec.k));
  }
  const std::vector<std::vector<int>> groups = BoxBehnkenGroups(spec.k);
  Design design;
  design.blocks = spec.blocks;
  for (int b = 0; b < spec.blocks; ++b) {
    for (int r = 0; r < spec.replicates; ++r) {
      for (int g = b * per_block; g < (b + 1) * per_block; ++g) {
        const std::vector<int>& group = groups[g];
        for (int i = 0; i < (1 << group.size()); ++i) {
          DesignRun run;
          run.block = b + 1;
          run.coded.assign(spec.k, 0.0);
          for (size_t j = 0; j < group.size(); ++j) run.coded[group[j]] = YatesSign(i, static_cast<int>(j));
          run.point_type = PointType::kEdge;
          design.runs.push_back(std::move(run));
        }
      }
    }
    AppendCentreRuns(spec.k, spec.centre_points, b + 1, &design.runs);
  }
  return design;
}

}  // namespace fieldtune
