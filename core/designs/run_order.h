// Deterministic run order from a seed: splitmix64 and Fisher–Yates, independent of the standard library's
// distributions, so a stored seed gives the same run sheet on every platform. SplitMix64 is thread-compatible.
#pragma once

#include <cstdint>
#include <vector>

namespace fieldtune {

// Vigna's splitmix64 (the reference splitmix64.c): state += 0x9e3779b97f4a7c15, then two xor-shift-multiply rounds.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}

  uint64_t Next();
  // Uniform integer in [0, bound) by rejection (no modulo bias). bound must be > 0.
  uint64_t Below(uint64_t bound);

 private:
  uint64_t state_;
};

// Fisher–Yates (Durstenfeld) shuffle: for i = n-1 .. 1, swap element i with element Below(i + 1).
void Shuffle(std::vector<int>& values, SplitMix64& rng);

// Run order (1-based) for runs listed in standard order with 1-based `blocks` that are contiguous and ascending.
// Blocks keep their positions; within a block the order is the standard order, or a Fisher–Yates shuffle from one
// SplitMix64(seed) stream (blocks shuffled in turn) when `randomize` is true.
std::vector<int> AssignRunOrder(const std::vector<int>& blocks, bool randomize, uint64_t seed);

}  // namespace fieldtune
