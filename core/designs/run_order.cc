// Seeded run order: splitmix64 and Fisher–Yates.
#include "core/designs/run_order.h"

#include <cassert>
#include <cstddef>
#include <utility>

namespace fieldtune {

uint64_t SplitMix64::Next() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t SplitMix64::Below(uint64_t bound) {
  assert(bound > 0);
  // Values below `threshold` would make the low residues more likely; 2^64 mod bound of them are rejected.
  const uint64_t threshold = (0 - bound) % bound;
  for (;;) {
    const uint64_t r = Next();
    if (r >= threshold) return r % bound;
  }
}

void Shuffle(std::vector<int>& values, SplitMix64& rng) {
  for (std::size_t i = values.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.Below(i));
    std::swap(values[i - 1], values[j]);
  }
}

std::vector<int> AssignRunOrder(const std::vector<int>& blocks, bool randomize, uint64_t seed) {
  const std::size_t n = blocks.size();
  std::vector<int> run_order(n);
  SplitMix64 rng(seed);
  std::size_t begin = 0;
  while (begin < n) {
    std::size_t end = begin;
    while (end < n && blocks[end] == blocks[begin]) ++end;
    assert(end == n || blocks[end] > blocks[begin]);
    // slot[p] = the run (std index) placed p-th within the block.
    std::vector<int> slot;
    for (std::size_t i = begin; i < end; ++i) slot.push_back(static_cast<int>(i));
    if (randomize) Shuffle(slot, rng);
    for (std::size_t p = 0; p < slot.size(); ++p) run_order[slot[p]] = static_cast<int>(begin + p + 1);
    begin = end;
  }
  return run_order;
}

}  // namespace fieldtune
