// Design registry: adding a design type is one line here (and one generator file in core/designs/).
#include "core/designs/design_registry.h"

#include "core/designs/box_behnken.h"
#include "core/designs/central_composite.h"
#include "core/designs/factorial.h"
#include "core/designs/latin_hypercube.h"

namespace fieldtune {

const std::vector<DesignTypeEntry>& DesignRegistry() {
  static const std::vector<DesignTypeEntry> kRegistry = {
      {DesignType::kBoxBehnken, "box_behnken", &GenerateBoxBehnken},
      {DesignType::kCentralComposite, "central_composite", &GenerateCentralComposite},
      {DesignType::kFactorial2Level, "factorial_2level", &GenerateFactorial2Level},
      {DesignType::kFactorial3Level, "factorial_3level", &GenerateFactorial3Level},
      {DesignType::kMaximinLatinHypercube, "maximin_latin_hypercube", &GenerateMaximinLatinHypercube},
  };
  return kRegistry;
}

const DesignTypeEntry* FindDesignEntry(DesignType type) {
  for (const DesignTypeEntry& entry : DesignRegistry()) {
    if (entry.type == type) return &entry;
  }
  return nullptr;
}

const DesignTypeEntry* FindDesignEntry(const std::string& name) {
  for (const DesignTypeEntry& entry : DesignRegistry()) {
    if (name == entry.name) return &entry;
  }
  return nullptr;
}

}  // namespace fieldtune
