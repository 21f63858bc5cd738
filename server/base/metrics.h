// Prometheus metrics: requests by route and status, a latency histogram, trials stored, refits and refit time.
// Thread-safe (a mutex around the maps; atomics for counters).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace fieldtune {

class Metrics {
 public:
  static constexpr std::array<double, 12> kLatencyBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                            0.05,   0.1,   0.25,   0.5,   1.0,  2.5};

  void RecordRequest(const std::string& method, const std::string& route, int status, double seconds);
  void RecordRefit(double seconds);

  // The Prometheus text exposition (version 0.0.4). `trials_stored` and `commits` come from the store.
  std::string Render(std::uint64_t trials_stored, std::uint64_t commits) const;

 private:
  struct Histogram {
    std::array<std::uint64_t, kLatencyBuckets.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0;
    void Observe(double seconds);
  };
  mutable std::mutex mu_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  std::map<std::pair<std::string, std::string>, Histogram> latency_;
  Histogram refit_;
};

}  // namespace fieldtune
