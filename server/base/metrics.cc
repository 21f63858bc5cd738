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

void Metrics::RecordRequest(const std::string& method, const std::string& route, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{method, route, status}];
  latency_[{method, route}].Observe(seconds);
}

void Metrics::RecordRefit(double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  refit_.Observe(seconds);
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
    histogram("fieldtune_http_request_duration_seconds", "method=\"" + key.first + "\",route=\"" + key.second + "\"",
              h);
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
  return out;
}

}  // namespace fieldtune
