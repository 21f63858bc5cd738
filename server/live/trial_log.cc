// TrialLog: copy-on-write chunks behind a copy-on-write directory.
#include "server/live/trial_log.h"

#include <utility>

namespace fieldtune {

std::size_t TrialLog::Append(Trial trial) {
  const std::size_t index = size_;
  if (index % kChunkSize == 0) {
    // A new chunk: a new directory, so the one earlier views hold never changes.
    auto dir = std::make_shared<Directory>(*dir_);
    dir->push_back(std::make_shared<Chunk>());
    dir_ = std::move(dir);
  }
  // The slot is past every view's size: no view reads it.
  dir_->back()->slots[index % kChunkSize] = std::make_shared<const Trial>(std::move(trial));
  ++size_;
  return index;
}

void TrialLog::Set(std::size_t index, Trial trial) {
  auto chunk = std::make_shared<Chunk>(*(*dir_)[index / kChunkSize]);
  chunk->slots[index % kChunkSize] = std::make_shared<const Trial>(std::move(trial));
  auto dir = std::make_shared<Directory>(*dir_);
  (*dir)[index / kChunkSize] = std::move(chunk);
  dir_ = std::move(dir);
}

TrialLog::View TrialLog::view() const {
  View v;
  v.dir_ = dir_;
  v.size_ = size_;
  return v;
}

}  // namespace fieldtune
