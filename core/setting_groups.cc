// Hash grouping of identical settings: splitmix-style mixing of the doubles' bits, linear probing, load <= 1/2.
#include "core/setting_groups.h"

#include <cstdint>
#include <cstring>

namespace fieldtune {
namespace {

uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

uint64_t Hash(const std::vector<double>& x) {
  uint64_t h = 0x9E3779B97F4A7C15ULL;
  for (double v : x) {
    if (v == 0.0) v = 0.0;  // -0 and +0 are the same setting
    uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    h = Mix(h ^ bits);
  }
  return h;
}

}  // namespace

SettingGroups GroupSettings(const std::vector<const std::vector<double>*>& settings) {
  SettingGroups g;
  const size_t n = settings.size();
  g.group_of.resize(n);
  size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  std::vector<int> slots(capacity, -1);  // setting index
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double>& x = *settings[i];
    size_t slot = Hash(x) & (capacity - 1);
    while (true) {
      const int s = slots[slot];
      if (s < 0) {
        slots[slot] = g.size();
        g.group_of[i] = g.size();
        g.first_run.push_back(static_cast<int>(i));
        break;
      }
      if (*settings[g.first_run[s]] == x) {
        g.group_of[i] = s;
        break;
      }
      slot = (slot + 1) & (capacity - 1);
    }
  }
  return g;
}

}  // namespace fieldtune
