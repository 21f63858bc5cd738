// `fieldtune healthcheck [--url URL]`: GETs the health endpoint, for a container HEALTHCHECK without curl.
// Not thread-safe: call once from main().
#pragma once

#include <string>
#include <vector>

namespace fieldtune {

// `args` are the arguments after "healthcheck": --url http://HOST:PORT/PATH (default
// http://127.0.0.1:8080/api/v1/health), --timeout SECONDS (1..60, default 5). Exit code 0 when the answer is 200 with
// {"status":"ok"}, 1 otherwise (the reason on stderr), 2 for a bad command line.
int HealthcheckCommand(const std::vector<std::string>& args);

}  // namespace fieldtune
