// Groups runs by identical coded settings (exact equality, as replicates are recognised for pure error), in O(n) by
// an open-addressing hash of the settings' bits. Value types and pure functions; thread-safe.
#pragma once

#include <vector>

namespace fieldtune {

struct SettingGroups {
  std::vector<int> group_of;  // per run, the index of its setting
  std::vector<int> first_run;  // per setting, the first run that has it (settings in first-seen order)
  int size() const { return static_cast<int>(first_run.size()); }
};

// `settings[i]` are run i's coded settings (all of the same length).
SettingGroups GroupSettings(const std::vector<const std::vector<double>*>& settings);

}  // namespace fieldtune
