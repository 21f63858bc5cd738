// GenerateDesign: checks the type-independent fields, builds the runs through the design registry, numbers the
// standard order and assigns the run order.
#include "core/design.h"

#include <cmath>

#include "core/designs/design_registry.h"
#include "core/designs/run_order.h"

namespace fieldtune {
namespace {

constexpr int kMaxReplicates = 100;
constexpr int kMaxCentrePoints = 1000;

struct AlphaKindName {
  AlphaKind kind;
  const char* name;
};
constexpr AlphaKindName kAlphaKindNames[] = {
    {AlphaKind::kRotatable, "rotatable"},   {AlphaKind::kOrthogonal, "orthogonal"},
    {AlphaKind::kSpherical, "spherical"},   {AlphaKind::kFaceCentred, "face_centred"},
    {AlphaKind::kCustom, "custom"},
};

Status CheckCount(const char* field, int value, int low, int high) {
  if (value < low || value > high) {
    return InvalidArgumentError(std::string(field) + ": must be between " + std::to_string(low) + " and " +
                                std::to_string(high) + ", not " + std::to_string(value));
  }
  return Status::Ok();
}

}  // namespace

const char* DesignTypeName(DesignType type) {
  const DesignTypeEntry* entry = FindDesignEntry(type);
  return entry == nullptr ? "unknown" : entry->name;
}

StatusOr<DesignType> ParseDesignType(const std::string& name) {
  const DesignTypeEntry* entry = FindDesignEntry(name);
  if (entry == nullptr) return InvalidArgumentError("unknown design type '" + name + "'");
  return entry->type;
}

const char* AlphaKindName(AlphaKind kind) {
  for (const auto& entry : kAlphaKindNames) {
    if (entry.kind == kind) return entry.name;
  }
  return "unknown";
}

StatusOr<AlphaKind> ParseAlphaKind(const std::string& name) {
  for (const auto& entry : kAlphaKindNames) {
    if (name == entry.name) return entry.kind;
  }
  return InvalidArgumentError("unknown alpha '" + name +
                              "' (rotatable, orthogonal, spherical, face_centred or custom)");
}

StatusOr<Fraction> ParseFraction(const std::string& name) {
  if (name == "full") return Fraction::kFull;
  if (name == "half") return Fraction::kHalf;
  return InvalidArgumentError("unknown fraction '" + name + "' (full or half)");
}

const char* PointTypeName(PointType type) {
  switch (type) {
    case PointType::kFactorial:
      return "factorial";
    case PointType::kAxial:
      return "axial";
    case PointType::kCentre:
      return "centre";
    case PointType::kEdge:
      return "edge";
    case PointType::kLatin:
      return "latin";
  }
  return "unknown";
}

StatusOr<Design> GenerateDesign(const DesignSpec& spec) {
  const DesignTypeEntry* entry = FindDesignEntry(spec.type);
  if (entry == nullptr) return InvalidArgumentError("type: unknown design type");
  FIELDTUNE_RETURN_IF_ERROR(CheckCount("centre_points", spec.centre_points, 0, kMaxCentrePoints));
  FIELDTUNE_RETURN_IF_ERROR(CheckCount("axial_centre_points", spec.axial_centre_points, 0, kMaxCentrePoints));
  FIELDTUNE_RETURN_IF_ERROR(CheckCount("replicates", spec.replicates, 1, kMaxReplicates));
  if (spec.blocks < 1) return InvalidArgumentError("blocks: must be at least 1");
  if (spec.type != DesignType::kCentralComposite) {
    if (spec.axial_centre_points != 0) {
      return InvalidArgumentError("axial_centre_points: only a central composite design has an axial block");
    }
    if (spec.inscribed) return InvalidArgumentError("inscribed: only applies to a central composite design");
  }
  if (spec.type != DesignType::kMaximinLatinHypercube && spec.points != 0) {
    return InvalidArgumentError("points: only a maximin Latin hypercube takes a number of points");
  }

  StatusOr<Design> built = entry->generate(spec);
  if (!built.ok()) return built.status();
  Design design = std::move(built).value();
  design.spec = spec;
  std::vector<int> blocks;
  blocks.reserve(design.runs.size());
  for (size_t i = 0; i < design.runs.size(); ++i) {
    design.runs[i].std_order = static_cast<int>(i) + 1;
    blocks.push_back(design.runs[i].block);
  }
  const std::vector<int> run_order = AssignRunOrder(blocks, spec.randomize, spec.seed);
  for (size_t i = 0; i < design.runs.size(); ++i) design.runs[i].run_order = run_order[i];
  return design;
}

}  // namespace fieldtune
