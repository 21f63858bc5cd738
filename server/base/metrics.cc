// Prometheus text rendering.
#include "server/base/metrics.h"

#include <cstdio>

namespace fieldtune {
namespace {

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

void Metrics::Histogram::Observe(double seconds) {
  for (std::size_t i = 0; i < kLatencyBuckets.size(); ++i) {
    if (seconds <= kLatencyBuckets[i]) ++buckets[i];
  }
  ++count;
  sum += seconds;
}

void Metrics::RecordRequest(std::string_view method, std::string_view route, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  auto count = requests_.find(std::make_tuple(method, route, status));
  if (count == requests_.end()) {
    count = requests_.emplace(std::make_tuple(std::string(method), std::string(route), status), 0).first;
  }
  ++count->second;
  auto histogram = latency_.find(std::make_tuple(method, route));
  if (histogram == latency_.end()) {
    histogram = latency_.emplace(std::make_tuple(std::string(method), std::string(route)), Histogram{}).first;
  }
  histogram->second.Observe(seconds);
}

void Metrics::RecordRefit(double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  refit_.Observe(seconds);
}

void Metrics::RecordConnection(ConnectionEvent event) {
  connections_[static_cast<std::size_t>(event)].fetch_add(1, std::memory_order_relaxed);
}

std::string Metrics::Render(std::uint64_t trials_stored, std::uint64_t commits) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::string out;
  out += "# HELP fieldtune_http_requests_total HTTP requests by method, route and status.\n";
  out += "# TYPE fieldtune_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    out += "fieldtune_http_requests_total{method=\"" + std::get<0>(key) + "\",route=\"" + std::get<1>(key) +
           "\",status=\"" + std::to_string(std::get<2>(key)) + "\"} " + std::to_string(n) + "\n";
  }
  auto histogram = [&](const std::string& name, const std::string& labels, const Histogram& h) {
    std::string sep = labels.empty() ? "" : ",";
    for (std::size_t i = 0; i < kLatencyBuckets.size(); ++i) {
      out += name + "_bucket{" + labels + sep + "le=\"" + Num(kLatencyBuckets[i]) + "\"} " +
             std::to_string(h.buckets[i]) + "\n";
    }
    out += name + "_bucket{" + labels + sep + "le=\"+Inf\"} " + std::to_string(h.count) + "\n";
    std::string braces = labels.empty() ? "" : "{" + labels + "}";
    out += name + "_sum" + braces + " " + Num(h.sum) + "\n";
    out += name + "_count" + braces + " " + std::to_string(h.count) + "\n";
  };
  out += "# HELP fieldtune_http_request_duration_seconds Time from routing to the response, by method and route.\n";
  out += "# TYPE fieldtune_http_request_duration_seconds histogram\n";
  for (const auto& [key, h] : latency_) {
    histogram("fieldtune_http_request_duration_seconds",
              "method=\"" + std::get<0>(key) + "\",route=\"" + std::get<1>(key) + "\"", h);
  }
  out += "# HELP fieldtune_trials_stored_total Trials committed since the server started.\n";
  out += "# TYPE fieldtune_trials_stored_total counter\n";
  out += "fieldtune_trials_stored_total " + std::to_string(trials_stored) + "\n";
  out += "# HELP fieldtune_commits_total Write transactions committed (group commits) since the server started.\n";
  out += "# TYPE fieldtune_commits_total counter\n";
  out += "fieldtune_commits_total " + std::to_string(commits) + "\n";
  out += "# HELP fieldtune_refits_total Model refits.\n# TYPE fieldtune_refits_total counter\n";
  out += "fieldtune_refits_total " + std::to_string(refit_.count) + "\n";
  out += "# HELP fieldtune_refit_duration_seconds Time per refit (all responses of one study).\n";
  out += "# TYPE fieldtune_refit_duration_seconds histogram\n";
  histogram("fieldtune_refit_duration_seconds", "", refit_);
  auto connections = [&](ConnectionEvent e) {
    return std::to_string(connections_[static_cast<std::size_t>(e)].load(std::memory_order_relaxed));
  };
  out += "# HELP fieldtune_connections_accepted_total TCP connections accepted.\n";
  out += "# TYPE fieldtune_connections_accepted_total counter\n";
  out += "fieldtune_connections_accepted_total " + connections(ConnectionEvent::kAccepted) + "\n";
  out += "# HELP fieldtune_connections_refused_total Connections closed at once (503) because a limit was reached "
         "with no idle connection to close instead.\n";
  out += "# TYPE fieldtune_connections_refused_total counter\n";
  out += "fieldtune_connections_refused_total{limit=\"per_address\"} " +
         connections(ConnectionEvent::kRefusedPerAddress) + "\n";
  out += "fieldtune_connections_refused_total{limit=\"total\"} " + connections(ConnectionEvent::kRefusedTotal) + "\n";
  out += "# HELP fieldtune_connections_timed_out_total Connections cut (408) because a request did not arrive in "
         "time.\n";
  out += "# TYPE fieldtune_connections_timed_out_total counter\n";
  out += "fieldtune_connections_timed_out_total{phase=\"header\"} " + connections(ConnectionEvent::kHeaderTimeout) +
         "\n";
  out += "fieldtune_connections_timed_out_total{phase=\"body\"} " + connections(ConnectionEvent::kBodyTimeout) + "\n";
  out += "# HELP fieldtune_connections_idle_closed_total Idle connections closed by the server.\n";
  out += "# TYPE fieldtune_connections_idle_closed_total counter\n";
  out += "fieldtune_connections_idle_closed_total{reason=\"timeout\"} " + connections(ConnectionEvent::kIdleTimeout) +
         "\n";
  out += "fieldtune_connections_idle_closed_total{reason=\"evicted\"} " + connections(ConnectionEvent::kIdleEvicted) +
         "\n";
  out += "# HELP fieldtune_http_plain_requests_total Requests (API GETs and HEADs without escapes, ranges or a body) "
         "answered past httplib's own request parsing and response writing.\n";
  out += "# TYPE fieldtune_http_plain_requests_total counter\n";
  out += "fieldtune_http_plain_requests_total " + std::to_string(plain_requests_.load(std::memory_order_relaxed)) +
         "\n";
  out += "# HELP fieldtune_connections_open Connections open now (idle, receiving, or being served).\n";
  out += "# TYPE fieldtune_connections_open gauge\n";
  out += "fieldtune_connections_open " + std::to_string(open_connections_.load(std::memory_order_relaxed)) + "\n";
  return out;
}

std::string RenderQueueMetrics(const QueueMetrics& m) {
  std::string out;
  out += "# HELP fieldtune_run_claims_total Runs claimed from the work queue (a client asking again for its own claim "
         "is not counted).\n";
  out += "# TYPE fieldtune_run_claims_total counter\n";
  out += "fieldtune_run_claims_total " + std::to_string(m.claims) + "\n";
  out += "# HELP fieldtune_run_lease_expiries_total Claims whose lease expired: the run went back to the pool.\n";
  out += "# TYPE fieldtune_run_lease_expiries_total counter\n";
  out += "fieldtune_run_lease_expiries_total " + std::to_string(m.lease_expiries) + "\n";
  out += "# HELP fieldtune_run_leases_active Runs held under an unexpired lease.\n";
  out += "# TYPE fieldtune_run_leases_active gauge\n";
  out += "fieldtune_run_leases_active " + std::to_string(m.active_leases) + "\n";
  return out;
}

std::string RenderStorageMetrics(const StorageMetrics& m) {
  std::string out;
  out += "# HELP fieldtune_store_write_failures_total Writes that failed for the storage's sake, by kind (full: disk "
         "or database full; io: I/O error or busy; other).\n";
  out += "# TYPE fieldtune_store_write_failures_total counter\n";
  out += "fieldtune_store_write_failures_total{kind=\"full\"} " + std::to_string(m.write_failures_full) + "\n";
  out += "fieldtune_store_write_failures_total{kind=\"io\"} " + std::to_string(m.write_failures_io) + "\n";
  out += "fieldtune_store_write_failures_total{kind=\"other\"} " + std::to_string(m.write_failures_other) + "\n";
  out += "# HELP fieldtune_store_checkpoint_failures_total WAL checkpoints that failed (nothing is lost).\n";
  out += "# TYPE fieldtune_store_checkpoint_failures_total counter\n";
  out += "fieldtune_store_checkpoint_failures_total " + std::to_string(m.checkpoint_failures) + "\n";
  out += "# HELP fieldtune_store_degraded 1 while the latest write failed for the storage's sake (reads are served).\n";
  out += "# TYPE fieldtune_store_degraded gauge\n";
  out += std::string("fieldtune_store_degraded ") + (m.degraded ? "1" : "0") + "\n";
  if (m.fault_vfs) {
    out += "# HELP fieldtune_fault_vfs_injected_total Faults injected by the test-only fault VFS, by operation.\n";
    out += "# TYPE fieldtune_fault_vfs_injected_total counter\n";
    out += "fieldtune_fault_vfs_injected_total{op=\"write\"} " + std::to_string(m.injected_write) + "\n";
    out += "fieldtune_fault_vfs_injected_total{op=\"sync\"} " + std::to_string(m.injected_sync) + "\n";
    out += "fieldtune_fault_vfs_injected_total{op=\"read\"} " + std::to_string(m.injected_read) + "\n";
    out += "fieldtune_fault_vfs_injected_total{op=\"cap\"} " + std::to_string(m.injected_cap) + "\n";
  }
  return out;
}

}  // namespace fieldtune
