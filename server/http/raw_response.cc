// Raw problem+json responses.
#include "server/http/raw_response.h"

namespace fieldtune {
namespace {

const char* ReasonPhrase(int status) {
  switch (status) {
    case 408: return "Request Timeout";
    case 429: return "Too Many Requests";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

}  // namespace

std::string RawProblemResponse(const Problem& problem, const std::string& extra_headers) {
  const int status = HttpStatus(problem.kind);
  std::string body = ProblemBody(problem);
  return "HTTP/1.1 " + std::to_string(status) + " " + ReasonPhrase(status) +
         "\r\nContent-Type: application/problem+json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\nContent-Security-Policy: " + kApiCsp + "\r\n" +
         extra_headers + "\r\n" + body;
}

}  // namespace fieldtune
