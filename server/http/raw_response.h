// An HTTP/1.1 error response written straight to a socket, outside httplib (the connection front's 408 and 503, and
// the worker's 408 when a request was cut before httplib wrote anything). Pure functions; thread-safe.
#pragma once

#include <string>

#include "server/codec/problem.h"

namespace fieldtune {

// API responses are data, never pages: nothing may load from them and nobody may frame them.
inline constexpr const char* kApiCsp = "default-src 'none'; frame-ancestors 'none'";

// The whole response: status line, problem+json headers (nosniff, the API's CSP, Connection: close, and
// `extra_headers`, each ending in \r\n), the problem body.
std::string RawProblemResponse(const Problem& problem, const std::string& extra_headers = "");

}  // namespace fieldtune
