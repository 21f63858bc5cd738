// The failed-authentication limit: blocked exactly after max_failures failures in a window, Retry-After the
// seconds left (rounded up), a new window after the old one ends, addresses counted apart, and the memory bound.
#include "server/http/auth_rate_limit.h"

#include <chrono>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr int kLimit = 3;
constexpr seconds kWindow{10};

AuthRateLimit Limit(std::size_t max_tracked = 65536) {
  return AuthRateLimit(AuthRateLimit::Options{kLimit, kWindow, max_tracked});
}

TEST(AuthRateLimitTest, BlocksAfterTheLimitWithTheSecondsLeft) {
  AuthRateLimit limit = Limit();
  const auto t0 = AuthRateLimit::Clock::time_point{} + seconds(1000);
  int retry = 0;
  for (int i = 0; i < kLimit; ++i) {
    EXPECT_FALSE(limit.Blocked("10.0.0.1", t0 + seconds(i), &retry)) << "after " << i << " failures";
    limit.RecordFailure("10.0.0.1", t0 + seconds(i));
  }
  // The window started at t0: at t0 + 2.5 s, 7.5 s are left, so Retry-After is 8.
  ASSERT_TRUE(limit.Blocked("10.0.0.1", t0 + milliseconds(2500), &retry));
  std::printf("  retry after: expected 8 actual %d\n", retry);
  EXPECT_EQ(retry, 8);
  ASSERT_TRUE(limit.Blocked("10.0.0.1", t0 + milliseconds(9999), &retry));
  EXPECT_EQ(retry, 1);  // never 0
  EXPECT_FALSE(limit.Blocked("10.0.0.1", t0 + kWindow, &retry));  // the window is over
  EXPECT_FALSE(limit.Blocked("10.0.0.2", t0 + seconds(3), &retry));  // another address
}

TEST(AuthRateLimitTest, AFailureAfterTheWindowStartsANewOne) {
  AuthRateLimit limit = Limit();
  const auto t0 = AuthRateLimit::Clock::time_point{} + seconds(1000);
  int retry = 0;
  for (int i = 0; i < kLimit; ++i) limit.RecordFailure("a", t0);
  limit.RecordFailure("a", t0 + kWindow + seconds(1));  // one failure in the new window
  EXPECT_FALSE(limit.Blocked("a", t0 + kWindow + seconds(2), &retry));
  limit.RecordFailure("a", t0 + kWindow + seconds(2));
  limit.RecordFailure("a", t0 + kWindow + seconds(3));
  ASSERT_TRUE(limit.Blocked("a", t0 + kWindow + seconds(3), &retry));
  EXPECT_EQ(retry, 8);  // the new window began at t0 + 11 s and ends at t0 + 21 s
}

TEST(AuthRateLimitTest, ZeroTurnsItOff) {
  AuthRateLimit limit(AuthRateLimit::Options{0, kWindow, 16});
  const auto t0 = AuthRateLimit::Clock::time_point{} + seconds(1000);
  int retry = 0;
  for (int i = 0; i < 100; ++i) limit.RecordFailure("a", t0);
  EXPECT_FALSE(limit.Blocked("a", t0, &retry));
  EXPECT_EQ(limit.tracked_addresses(), 0u);
}

TEST(AuthRateLimitTest, TracksAtMostMaxAddresses) {
  constexpr std::size_t kMaxTracked = 8;
  AuthRateLimit limit = Limit(kMaxTracked);
  const auto t0 = AuthRateLimit::Clock::time_point{} + seconds(1000);
  for (std::size_t i = 0; i < 5 * kMaxTracked; ++i) {
    limit.RecordFailure("10.0.0." + std::to_string(i), t0 + seconds(static_cast<int>(i)));
    EXPECT_LE(limit.tracked_addresses(), kMaxTracked);
  }
  // Expired entries go first: after the window only the addresses of the last 10 s are kept.
  limit.RecordFailure("late", t0 + seconds(1000));
  EXPECT_EQ(limit.tracked_addresses(), 1u);
}

}  // namespace
}  // namespace fieldtune
