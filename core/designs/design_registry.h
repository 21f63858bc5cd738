// The design registry: one entry per design type (name and generator). Immutable after static initialisation; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/design.h"

namespace fieldtune {

// Builds the runs of a spec already checked by GenerateDesign (type-independent fields valid): runs in standard
// order with block and point type, plus the Design's blocks/alpha/defining relation. std_order and run_order are
// filled in afterwards by GenerateDesign.
using DesignGenerator = StatusOr<Design> (*)(const DesignSpec& spec);

struct DesignTypeEntry {
  DesignType type;
  const char* name;  // canonical name used in JSON and on the command line
  DesignGenerator generate;
};

// Every design type, one line each, in DesignType order.
const std::vector<DesignTypeEntry>& DesignRegistry();

// The entry for `type`, or nullptr when the type is not registered.
const DesignTypeEntry* FindDesignEntry(DesignType type);

// The entry whose name is `name`, or nullptr.
const DesignTypeEntry* FindDesignEntry(const std::string& name);

}  // namespace fieldtune
