// A limit on failed bearer authentications per client address: after `max_failures` failures within `window`,
// further failures from that address are answered 429 with Retry-After (instead of 401) until the window ends.
// Successful authentications neither count nor are limited, so one phone with a stale token does not lock out a
// field crew behind the same NAT address. Thread-safe.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <unordered_map>

namespace fieldtune {

class AuthRateLimit {
 public:
  using Clock = std::chrono::steady_clock;

  struct Options {
    int max_failures = 20;                   // failures allowed per window; 0 turns the limit off
    std::chrono::seconds window{60};         // counted from the first failure of the window
    std::size_t max_tracked_addresses = 65536;  // memory bound: expired entries are dropped beyond it
  };

  AuthRateLimit() = default;
  explicit AuthRateLimit(Options options) : options_(options) {}

  void SetOptions(Options options);

  // Whether `address` is blocked at `now`; when it is, `*retry_after_s` (>= 1) says for how long.
  bool Blocked(const std::string& address, Clock::time_point now, int* retry_after_s) const;

  // Counts one failed authentication from `address` at `now`.
  void RecordFailure(const std::string& address, Clock::time_point now);

  std::size_t tracked_addresses() const;

 private:
  struct Entry {
    int failures = 0;
    Clock::time_point window_start;
  };
  void DropExpiredLocked(Clock::time_point now);

  mutable std::mutex mu_;
  Options options_;
  std::unordered_map<std::string, Entry> entries_;
};

}  // namespace fieldtune
