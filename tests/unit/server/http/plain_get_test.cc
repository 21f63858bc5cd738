// The plain path's parser and writer (server/http/plain_get.h) against httplib 0.11.4's own rules, read from its
// source (parse_request_line, read_headers, parse_header, parse_query_text, write_response_core): what it takes, what
// it leaves to httplib, and the head it writes. The byte-for-byte comparison with httplib's answers on the real
// server is tests/api/plain_get_test.py.
#include "server/http/plain_get.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

std::string Head(const std::string& request_line, const std::string& fields = "Host: x\r\n") {
  return request_line + "\r\n" + fields + "\r\n";
}

bool Plain(const std::string& head) {
  httplib::Request req;
  return ParsePlainGet(head, &req);
}

TEST(PlainGetTest, ReadsMethodPathQueryAndHeaders) {
  httplib::Request req;
  ASSERT_TRUE(ParsePlainGet(Head("GET /api/v1/studies/1/model?response=success&include= HTTP/1.1",
                                 "Host: 127.0.0.1:8080\r\nAuthorization:   Bearer abc \t\r\nAccept: */*\r\n"),
                            &req));
  EXPECT_EQ(req.method, "GET");
  EXPECT_EQ(req.version, "HTTP/1.1");
  EXPECT_EQ(req.target, "/api/v1/studies/1/model?response=success&include=");
  EXPECT_EQ(req.path, "/api/v1/studies/1/model");
  EXPECT_EQ(req.get_param_value("response"), "success");
  EXPECT_TRUE(req.has_param("include"));
  EXPECT_EQ(req.get_param_value("include"), "");
  // parse_header: blanks after the colon and at the end of the value are dropped; names match without case.
  EXPECT_EQ(req.get_header_value("authorization"), "Bearer abc");
  EXPECT_EQ(req.get_header_value("Host"), "127.0.0.1:8080");
  EXPECT_EQ(req.headers.size(), 3u);
}

TEST(PlainGetTest, QueryAsParseQueryTextReadsIt) {
  httplib::Request req;
  ASSERT_TRUE(ParsePlainGet(Head("HEAD /api/v1/studies?limit=2&&limit=2&flag&limit=3& HTTP/1.1"), &req));
  EXPECT_EQ(req.method, "HEAD");
  // An exact repeat is kept once, empty pairs are skipped, a bare key has an empty value.
  EXPECT_EQ(req.get_param_value_count("limit"), 2u);
  EXPECT_EQ(req.get_param_value("limit", 0), "2");
  EXPECT_EQ(req.get_param_value("limit", 1), "3");
  EXPECT_TRUE(req.has_param("flag"));
  httplib::Request bare;
  ASSERT_TRUE(ParsePlainGet(Head("GET /api/v1/health? HTTP/1.1"), &bare));
  EXPECT_TRUE(bare.params.empty());
  EXPECT_EQ(bare.path, "/api/v1/health");
}

TEST(PlainGetTest, LeavesToHttplibWhatItDecodesOrDecides) {
  EXPECT_TRUE(Plain(Head("GET /api/v1 HTTP/1.1")));
  // Not the API, not GET or HEAD, not HTTP/1.1, a malformed request line.
  EXPECT_FALSE(Plain(Head("GET /index.html HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1x HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("POST /api/v1/studies HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health HTTP/1.0")));
  EXPECT_FALSE(Plain(Head("GET  /api/v1/health HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health")));
  // What httplib decodes or cuts: '%', '+', a fragment; a second '?' (its 400); "=v" and "a=b=c" (read its own way).
  EXPECT_FALSE(Plain(Head("GET /api/v1/studies/%31 HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/studies?q=a+b HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health#top HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health?a=1?b=2 HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health?=1 HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health?a=b=c HTTP/1.1")));
  // A ".." segment (the pre-routing handler's problem answer).
  EXPECT_FALSE(Plain(Head("GET /api/v1/../secret HTTP/1.1")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/studies/.. HTTP/1.1")));
  // Routes whose answer httplib encodes itself.
  for (const char* path : {"/api/v1/metrics", "/api/v1/openapi.yaml", "/api/v1/studies/1/events",
                           "/api/v1/studies/1/export.csv"}) {
    EXPECT_FALSE(Plain(Head(std::string("GET ") + path + " HTTP/1.1"))) << path;
  }
  // Fields httplib acts on, a value it would percent-decode, an empty value it would skip, a name that is no token,
  // a line without a colon, a bare LF, bytes after the blank line.
  EXPECT_TRUE(Plain(Head("GET /api/v1/health HTTP/1.1", "Connection: Keep-Alive\r\n")));  // HTTP/1.1's default
  for (const char* field : {"Connection: close", "connection: upgrade", "range: bytes=0-1", "Expect: 100-continue", "Content-Length: 0",
                            "Transfer-Encoding: chunked", "X-A: 50%", "X-A:", "X-A:   ", "X A: b", "X-A b"}) {
    EXPECT_FALSE(Plain(Head("GET /api/v1/health HTTP/1.1", std::string(field) + "\r\n"))) << field;
  }
  EXPECT_FALSE(Plain(Head("GET /api/v1/health HTTP/1.1", "Host: x\nX-A: b\r\n")));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health HTTP/1.1") + "GET"));
  EXPECT_FALSE(Plain(Head("GET /api/v1/health HTTP/1.1", "X-A: caf\xc3\xa9\r\n")));
}

TEST(PlainGetTest, ResponseHeadIsStatusLineThenHeadersInMapOrder) {
  httplib::Response res;
  res.status = 304;
  res.set_header("Vary", "Accept-Encoding");
  res.set_header("ETag", "\"m1\"");
  res.set_header("content-length", "0");
  // httplib::Headers orders names without case: content-length, ETag, Vary.
  EXPECT_EQ(ResponseHead(res),
            "HTTP/1.1 304 Not Modified\r\ncontent-length: 0\r\nETag: \"m1\"\r\nVary: Accept-Encoding\r\n\r\n");
  EXPECT_STREQ(StatusReason(200), "OK");
  EXPECT_STREQ(StatusReason(422), "Unprocessable Entity");
  EXPECT_STREQ(StatusReason(299), "Internal Server Error");  // httplib's default
}

TEST(PlainGetTest, AnswerCompletesHeadersAsWriteResponseCore) {
  PlainGetHandlers handlers;
  handlers.keep_alive_timeout_s = 30;
  handlers.keep_alive_max_count = 100;
  handlers.dispatch = [](const httplib::Request&, httplib::Response& out) {
    out.set_content("{}", "application/json");
  };
  httplib::Request req;
  req.method = "HEAD";
  httplib::Response res;
  AnswerPlainGet(handlers, req, res, false);
  EXPECT_EQ(res.status, 200);
  EXPECT_EQ(res.get_header_value("Content-Length"), "2");
  EXPECT_EQ(res.get_header_value("Keep-Alive"), "timeout=30, max=100");
  EXPECT_EQ(res.get_header_value("Accept-Ranges"), "bytes");
  EXPECT_FALSE(res.has_header("Connection"));
  // An empty answer on a closing connection: Content-Length 0, Connection: close, no default Content-Type; a
  // status of 400 or more goes through the error handler, and an exception through the exception handler.
  handlers.dispatch = [](const httplib::Request&, httplib::Response&) { throw std::runtime_error("boom"); };
  handlers.on_exception = [](const httplib::Request&, httplib::Response& out, std::exception_ptr) {
    out.status = 500;
  };
  int errors = 0;
  handlers.on_error = [&errors](const httplib::Request&, httplib::Response&) {
    ++errors;
    return httplib::Server::HandlerResponse::Unhandled;
  };
  req.method = "GET";
  httplib::Response failed;
  AnswerPlainGet(handlers, req, failed, true);
  EXPECT_EQ(failed.status, 500);
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(failed.get_header_value("Connection"), "close");
  EXPECT_EQ(failed.get_header_value("Content-Length"), "0");
  EXPECT_FALSE(failed.has_header("Content-Type"));
}

}  // namespace
}  // namespace fieldtune
