// The trials of one study in the order they were first written, as an append-only sequence of fixed-size chunks
// shared between model snapshots: taking a view is O(1), an append O(1) (O(n / kChunkSize) once per chunk), and a
// correction or exclusion O(kChunkSize + n / kChunkSize) (its chunk and the chunk directory are copied; views taken
// earlier keep the old ones). A view is what one snapshot was built from, immutable.
// Thread-safety: one writer thread calls Append/Set/View (the store's publisher); views may be read from any thread
// while the writer goes on (it only writes slots past every view's size, or fresh copies).
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "server/store/types.h"

namespace fieldtune {

class TrialLog {
 public:
  static constexpr std::size_t kChunkSize = 256;

 private:
  struct Chunk {
    std::array<std::shared_ptr<const Trial>, kChunkSize> slots;
  };
  using Directory = std::vector<std::shared_ptr<Chunk>>;

 public:
  class View {
   public:
    View() = default;
    std::size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    const Trial& operator[](std::size_t i) const { return *(*dir_)[i / kChunkSize]->slots[i % kChunkSize]; }
    // Calls f(const Trial&) for every trial in order.
    template <typename F>
    void ForEach(F&& f) const {
      for (std::size_t i = 0; i < size_; ++i) f((*this)[i]);
    }

   private:
    friend class TrialLog;
    std::shared_ptr<const Directory> dir_;
    std::size_t size_ = 0;
  };

  // Appends a trial; returns its index.
  std::size_t Append(Trial trial);
  // Replaces the trial at `index` (< size()) by its new state.
  void Set(std::size_t index, Trial trial);
  const Trial& operator[](std::size_t i) const { return *(*dir_)[i / kChunkSize]->slots[i % kChunkSize]; }
  std::size_t size() const { return size_; }
  View view() const;

 private:
  std::shared_ptr<Directory> dir_ = std::make_shared<Directory>();
  std::size_t size_ = 0;
};

}  // namespace fieldtune
