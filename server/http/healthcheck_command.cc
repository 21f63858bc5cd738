// fieldtune healthcheck.
#include "server/http/healthcheck_command.h"

#include <cstdint>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "server/base/decimal_text.h"
#include "server/http/http.h"

namespace fieldtune {

int HealthcheckCommand(const std::vector<std::string>& args) {
  std::string url = "http://127.0.0.1:8080/api/v1/health";
  std::int64_t timeout_s = 5;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if ((a == "--url" || a == "--timeout") && i + 1 < args.size()) {
      const std::string& v = args[++i];
      if (a == "--url") {
        url = v;
      } else if (!ParseDecimalDigits(v, 2, &timeout_s) || timeout_s < 1 || timeout_s > 60) {
        std::fprintf(stderr, "fieldtune healthcheck: --timeout must be 1..60 seconds\n");
        return 2;
      }
    } else {
      std::fprintf(stderr, "usage: fieldtune healthcheck [--url http://HOST:PORT/api/v1/health] [--timeout S]\n");
      return 2;
    }
  }
  constexpr std::string_view kScheme = "http://";
  std::size_t path_at = url.find('/', kScheme.size());
  if (url.compare(0, kScheme.size(), kScheme) != 0 || path_at == kScheme.size()) {
    std::fprintf(stderr, "fieldtune healthcheck: --url must be http://HOST[:PORT]/PATH\n");
    return 2;
  }
  std::string origin = url.substr(0, path_at);
  std::string path = path_at == std::string::npos ? "/" : url.substr(path_at);
  httplib::Client client(origin);
  client.set_connection_timeout(static_cast<time_t>(timeout_s), 0);
  client.set_read_timeout(static_cast<time_t>(timeout_s), 0);
  httplib::Result res = client.Get(path.c_str());
  if (!res) {
    std::fprintf(stderr, "fieldtune healthcheck: %s: %s\n", url.c_str(), httplib::to_string(res.error()).c_str());
    return 1;
  }
  nlohmann::json body = nlohmann::json::parse(res->body, nullptr, false);
  bool ok = res->status == 200 && body.is_object() && body.contains("status") && body["status"] == "ok";
  if (!ok) {
    std::fprintf(stderr, "fieldtune healthcheck: %s answered %d\n", url.c_str(), res->status);
    return 1;
  }
  std::printf("ok\n");
  return 0;
}

}  // namespace fieldtune
