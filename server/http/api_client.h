// A small client of the fieldtune HTTP API for commands that talk to a server (fieldtune tune): JSON requests with a
// bearer token under /api/v1, answered as status + body. It names no httplib type (the only room that sees
// cpp-httplib is server/http). Thread-compatible: one ApiClient per thread (it keeps one keep-alive connection).
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace fieldtune {

struct ApiReply {
  int status = 0;
  std::string body;
  nlohmann::json json;  // the body parsed (null when it is not JSON)
};

class ApiClient {
 public:
  // `base_url` is http://HOST[:PORT] with an optional path prefix (default /api/v1 when none is given);
  // `token` the bearer secret (empty: none). InvalidArgument from Create for a URL it cannot use.
  static StatusOr<std::unique_ptr<ApiClient>> Create(const std::string& base_url, const std::string& token,
                                                     int timeout_s);
  ~ApiClient();
  ApiClient(const ApiClient&) = delete;
  ApiClient& operator=(const ApiClient&) = delete;

  // One request; `path` after the prefix ("/studies/1/runs:claim"). Unavailable when no answer arrived (connection
  // refused or lost, timeout): the request may or may not have been applied — retry only what is idempotent.
  StatusOr<ApiReply> Post(const std::string& path, const nlohmann::json& body);
  StatusOr<ApiReply> Get(const std::string& path);

  const std::string& url() const { return url_; }

 private:
  struct Impl;
  ApiClient() = default;
  std::unique_ptr<Impl> impl_;
  std::string url_, prefix_;
};

}  // namespace fieldtune
