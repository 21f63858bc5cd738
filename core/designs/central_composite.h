// Central composite designs: a 2-level factorial part (full or half), 2k axial points at +-alpha and centre
// points, unblocked or in orthogonal-style blocks (factorial blocks + one axial block), as R rsm::ccd builds them.
// Pure functions; thread-safe.
#pragma once

#include "core/design.h"

namespace fieldtune {

// Rotatable alpha: (total factorial points / axial replicates)^(1/4) (rsm::ccd.pick's alpha.rot with
// total factorial points = n.c * blks.c * bbr.c and axial replicates = wbr.s * bbr.s).
double RotatableAlpha(int factorial_points, int axial_replicates);

// Alpha that blocks orthogonally (rsm::ccd.pick's alpha.orth, and rsm::star with alpha = "orthogonal"):
// sqrt(n_c * (n_s + n0_s) / (2 * axial_replicates * (n_c + n0_c))), with n_c factorial points and n0_c centre
// points in each factorial block, n_s = 2k * axial_replicates axial points and n0_s centre points in the axial block.
double OrthogonalBlockingAlpha(int n_c, int n0_c, int n_s, int n0_s, int axial_replicates);

// Standard order. Unblocked (blocks = 1, Design-Expert's order): factorial points (Yates order, each set repeated
// `replicates` times), axial points (-alpha A, +alpha A, -alpha B, ...; repeated), then centre_points +
// axial_centre_points centre runs. Blocked (blocks = 1 + 2^b, rsm::ccd's order): each factorial block's points then
// its centre_points centre runs, then the axial block's points and its axial_centre_points centre runs.
StatusOr<Design> GenerateCentralComposite(const DesignSpec& spec);

}  // namespace fieldtune
