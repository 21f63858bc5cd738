// Fixed-window failure counters per client address.
#include "server/http/auth_rate_limit.h"

namespace fieldtune {

void AuthRateLimit::SetOptions(Options options) {
  std::lock_guard<std::mutex> lock(mu_);
  options_ = options;
  entries_.clear();
}

bool AuthRateLimit::Blocked(const std::string& address, Clock::time_point now, int* retry_after_s) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (options_.max_failures <= 0) return false;
  auto it = entries_.find(address);
  if (it == entries_.end() || it->second.failures < options_.max_failures) return false;
  Clock::time_point end = it->second.window_start + options_.window;
  if (now >= end) return false;
  auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count();
  *retry_after_s = static_cast<int>((left_ms + 999) / 1000);
  if (*retry_after_s < 1) *retry_after_s = 1;
  return true;
}

void AuthRateLimit::RecordFailure(const std::string& address, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mu_);
  if (options_.max_failures <= 0) return;
  if (entries_.size() >= options_.max_tracked_addresses && entries_.find(address) == entries_.end()) {
    DropExpiredLocked(now);
    if (entries_.size() >= options_.max_tracked_addresses) entries_.clear();  // a flood of addresses: start over
  }
  Entry& e = entries_[address];
  if (e.failures == 0 || now >= e.window_start + options_.window) {
    e.failures = 0;
    e.window_start = now;
  }
  ++e.failures;
}

std::size_t AuthRateLimit::tracked_addresses() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.size();
}

void AuthRateLimit::DropExpiredLocked(Clock::time_point now) {
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (now >= it->second.window_start + options_.window) {
      it = entries_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace fieldtune
