// Prometheus metrics: requests by route and status, a latency histogram, trials stored, refits and refit time, and
// the connection front's counters (accepted, refused, timed out, idle-closed; connections open).
// Thread-safe (a mutex around the maps; atomics for counters).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <tuple>

namespace fieldtune {

// The storage's own counters (the store's StoreStats, and the fault VFS's when a test registered it), rendered by
// RenderStorageMetrics after Metrics::Render.
struct StorageMetrics {
  std::uint64_t write_failures_full = 0, write_failures_io = 0, write_failures_other = 0;
  std::uint64_t checkpoint_failures = 0;
  bool degraded = false;
  bool fault_vfs = false;  // the test-only fault VFS is on: the injected counts below are rendered
  std::uint64_t injected_write = 0, injected_sync = 0, injected_read = 0, injected_cap = 0;
};
std::string RenderStorageMetrics(const StorageMetrics& m);

// The work queue's counters (the store's StoreStats): claims granted, leases expired, leases held now.
struct QueueMetrics {
  std::uint64_t claims = 0, lease_expiries = 0;
  std::int64_t active_leases = 0;
};
std::string RenderQueueMetrics(const QueueMetrics& m);

// What happened to a connection (server/http/connection_gate.cc, server/http/http_server.cc).
enum class ConnectionEvent {
  kAccepted,
  kRefusedPerAddress,  // its address had --max-connections-per-address open, none of them idle
  kRefusedTotal,       // --max-connections open (or no file descriptor left), none of them idle
  kHeaderTimeout,      // request line and headers not received within --header-timeout (408)
  kBodyTimeout,        // the body slower than --min-body-rate, a pause over --read-timeout, or --request-timeout (408)
  kIdleTimeout,        // no request within --keep-alive-timeout
  kIdleEvicted,        // idle, closed to make room for a new connection when a limit was reached
};

class Metrics {
 public:
  static constexpr std::array<double, 12> kLatencyBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                            0.05,   0.1,   0.25,   0.5,   1.0,  2.5};

  // (Allocates only the first time a method, route and status are seen.)
  void RecordRequest(std::string_view method, std::string_view route, int status, double seconds);
  void RecordRefit(double seconds);
  void RecordConnection(ConnectionEvent event);
  // A request answered on the plain path (server/http/plain_get.h), past httplib's own parsing and writing.
  void RecordPlainRequest() { plain_requests_.fetch_add(1, std::memory_order_relaxed); }
  void SetOpenConnections(std::int64_t open) { open_connections_ = open; }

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
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t, std::less<>> requests_;
  std::map<std::tuple<std::string, std::string>, Histogram, std::less<>> latency_;
  Histogram refit_;
  static constexpr std::size_t kConnectionEvents = static_cast<std::size_t>(ConnectionEvent::kIdleEvicted) + 1;
  std::array<std::atomic<std::uint64_t>, kConnectionEvents> connections_{};
  std::atomic<std::int64_t> open_connections_{0};
  std::atomic<std::uint64_t> plain_requests_{0};
};

}  // namespace fieldtune
