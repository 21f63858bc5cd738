// The optimiser's region: cube or sphere in coded units, with linear constraints converted from natural units.
#include "core/region.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace fieldtune {
namespace {

double Norm(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

// Signed distances of the region's conditions at `coded` (<= 0 inside); calls `visit` for each.
template <typename Visit>
void ForEachCondition(const Region& region, const std::vector<CodedConstraint>& constraints,
                      const std::vector<double>& coded, Visit visit) {
  const double half = region.shape == RegionShape::kSphere ? region.radius : 1.0;
  for (double c : coded) visit(std::abs(c) - half);
  if (region.shape == RegionShape::kSphere) visit(Norm(coded) - region.radius);
  for (const CodedConstraint& con : constraints) {
    const double norm = Norm(con.a);
    if (norm == 0.0) continue;
    double lhs = 0.0;
    for (size_t i = 0; i < coded.size(); ++i) lhs += con.a[i] * coded[i];
    visit((lhs - con.b) / norm);
  }
}

}  // namespace

const char* RegionShapeName(RegionShape shape) { return shape == RegionShape::kSphere ? "sphere" : "cube"; }

StatusOr<RegionShape> ParseRegionShape(const std::string& name) {
  if (name == "cube") return RegionShape::kCube;
  if (name == "sphere") return RegionShape::kSphere;
  return InvalidArgumentError("region: unknown shape '" + name + "' (cube|sphere)");
}

Status ValidateRegion(const Region& region, const std::vector<Factor>& factors) {
  if (region.shape == RegionShape::kSphere && !(std::isfinite(region.radius) && region.radius > 0.0)) {
    return InvalidArgumentError("region: sphere radius must be finite and > 0");
  }
  for (size_t j = 0; j < region.constraints.size(); ++j) {
    const LinearConstraint& con = region.constraints[j];
    const std::string name = "region: constraint " + std::to_string(j + 1);
    if (con.a.size() != factors.size()) {
      return InvalidArgumentError(name + " needs " + std::to_string(factors.size()) + " coefficients, has " +
                                  std::to_string(con.a.size()));
    }
    if (!std::isfinite(con.b) || !std::all_of(con.a.begin(), con.a.end(), [](double a) { return std::isfinite(a); })) {
      return InvalidArgumentError(name + " has a non-finite coefficient");
    }
    if (std::all_of(con.a.begin(), con.a.end(), [](double a) { return a == 0.0; })) {
      return InvalidArgumentError(name + " has only zero coefficients");
    }
  }
  return Status::Ok();
}

void RegionBounds(const Region& region, int k, std::vector<double>* lower, std::vector<double>* upper) {
  const double half = region.shape == RegionShape::kSphere ? region.radius : 1.0;
  lower->assign(k, -half);
  upper->assign(k, half);
}

std::vector<CodedConstraint> CodedConstraints(const Region& region, const std::vector<Factor>& factors) {
  std::vector<CodedConstraint> out;
  out.reserve(region.constraints.size());
  for (const LinearConstraint& con : region.constraints) {
    CodedConstraint coded;
    coded.b = con.b;
    for (size_t i = 0; i < factors.size(); ++i) {
      coded.a.push_back(con.a[i] * factors[i].HalfRange());
      coded.b -= con.a[i] * factors[i].Mid();
    }
    out.push_back(std::move(coded));
  }
  return out;
}

double RegionViolation(const Region& region, const std::vector<CodedConstraint>& coded_constraints,
                       const std::vector<double>& coded) {
  double worst = 0.0;
  ForEachCondition(region, coded_constraints, coded, [&](double g) { worst = std::max(worst, g); });
  return worst;
}

bool OnRegionBoundary(const Region& region, const std::vector<CodedConstraint>& coded_constraints,
                      const std::vector<double>& coded, double tolerance) {
  bool on = false;
  ForEachCondition(region, coded_constraints, coded, [&](double g) { on = on || g >= -tolerance; });
  return on;
}

Region SphereThrough(const std::vector<std::vector<double>>& coded_points) {
  Region region;
  region.shape = RegionShape::kSphere;
  double radius = 0;
  for (const auto& p : coded_points) {
    double d2 = 0;
    for (double c : p) d2 += c * c;
    radius = std::max(radius, std::sqrt(d2));
  }
  region.radius = radius > 0 ? radius : 1.0;
  return region;
}

}  // namespace fieldtune
