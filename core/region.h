// The experimental region searched by the optimiser: the coded cube [-1, 1]^k or a sphere of radius alpha, intersected
// with linear factor constraints a·x <= b given in natural units. Value types and pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/factor.h"
#include "core/status.h"

namespace fieldtune {

enum class RegionShape { kCube, kSphere };

const char* RegionShapeName(RegionShape shape);  // "cube", "sphere"
StatusOr<RegionShape> ParseRegionShape(const std::string& name);

// sum_i a[i] * x[i] <= b, x in natural units (one coefficient per factor).
struct LinearConstraint {
  std::vector<double> a;
  double b = 0.0;
};

struct Region {
  RegionShape shape = RegionShape::kCube;
  double radius = 1.0;                        // sphere radius in coded units (the CCD's alpha); ignored for the cube
  std::vector<LinearConstraint> constraints;  // natural units
};

// The same constraint in coded units: sum_i a[i] * c[i] <= b.
struct CodedConstraint {
  std::vector<double> a;
  double b = 0.0;
};

// OK when the shape's size is finite and positive and every constraint has one finite coefficient per factor, not all
// zero; otherwise InvalidArgument naming the bad part. Does not check that the region is non-empty.
Status ValidateRegion(const Region& region, const std::vector<Factor>& factors);

// The sphere region through the farthest of `coded_points` from the centre (a CCD's alpha; sqrt(2) for a Box-Behnken
// design); radius 1 when there are no points.
Region SphereThrough(const std::vector<std::vector<double>>& coded_points);

// Box bounds of the region in coded units: [-1, 1] per factor for the cube, [-radius, radius] for the sphere.
void RegionBounds(const Region& region, int k, std::vector<double>* lower, std::vector<double>* upper);

// Converts the natural-unit constraints to coded units: a·(mid + h∘c) <= b  <=>  (a∘h)·c <= b - a·mid.
std::vector<CodedConstraint> CodedConstraints(const Region& region, const std::vector<Factor>& factors);

// Largest violation of the region's conditions at coded settings (0 when inside). Constraint violations are measured in
// coded units after dividing each constraint by the norm of its coded coefficients (a distance).
double RegionViolation(const Region& region, const std::vector<CodedConstraint>& coded_constraints,
                       const std::vector<double>& coded);

// True when some condition of the region (a box bound, the sphere or a linear constraint) is active at `coded`,
// within `tolerance` (coded units).
bool OnRegionBoundary(const Region& region, const std::vector<CodedConstraint>& coded_constraints,
                      const std::vector<double>& coded, double tolerance);

}  // namespace fieldtune
