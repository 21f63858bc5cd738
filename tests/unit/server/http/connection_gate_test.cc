// Tests for server/http/connection_gate's request framing: when a connection's request has arrived (its head, and a
// Content-Length body the front buffers) and what is left for the next one. Exact byte counts of the requests below.
#include "server/http/connection_gate.h"

#include <gtest/gtest.h>

#include <string>

namespace fieldtune {
namespace {

const GateClock::time_point kT0 = GateClock::time_point() + std::chrono::seconds(100);
const GateClock::time_point kT1 = kT0 + std::chrono::milliseconds(250);

GateConnection With(const std::string& received) {
  GateConnection c;
  c.received = received;
  StartNextRequest(&c, kT0);
  return c;
}

TEST(ConnectionGateTest, HeadArrivesOverSeveralReads) {
  GateOptions o;
  GateConnection c = With("GET /api/v1/health HTTP/1.1\r\nHost: x\r\n");
  EXPECT_FALSE(RequestArrived(&c, o, kT0));
  EXPECT_FALSE(c.head_complete);
  c.received += "\r\n";
  EXPECT_TRUE(RequestArrived(&c, o, kT1));
  EXPECT_TRUE(c.head_complete);
  EXPECT_EQ(c.head_bytes, c.received.size());  // 29 + 9 + 2
  EXPECT_EQ(c.head_bytes, 40u);
  EXPECT_EQ(c.body_wanted, 0u);
  EXPECT_EQ(c.head_started, kT0);  // the header deadline counts from the first byte
  EXPECT_EQ(c.head_done, kT1);     // the body's rate from the end of the head
}

TEST(ConnectionGateTest, SmallBodyIsWaitedFor) {
  GateOptions o;
  // Header names are case-insensitive; spaces after the colon are skipped.
  GateConnection c = With("POST /x HTTP/1.1\r\ncontent-LENGTH:   5\r\n\r\nabc");
  EXPECT_FALSE(RequestArrived(&c, o, kT0));
  EXPECT_TRUE(c.head_complete);
  EXPECT_EQ(c.head_bytes, 41u);
  EXPECT_EQ(c.body_wanted, 5u);
  c.received += "de";
  EXPECT_TRUE(RequestArrived(&c, o, kT1));
  EXPECT_EQ(c.head_done, kT0);  // recorded once, when the head was first seen whole
}

// RFC 9112 section 6.3: no Content-Length and no Transfer-Encoding is a body of length zero, which the head then
// says explicitly (httplib would wait for a body until the read timeout); GET and HEAD heads stay as they came.
TEST(ConnectionGateTest, BodylessRequestIsFramedAsEmpty) {
  GateOptions o;
  GateConnection c = With("POST /api/v1/admin/backup HTTP/1.1\r\nHost: x\r\n\r\nGET / HTTP/1.1\r\n");
  EXPECT_TRUE(RequestArrived(&c, o, kT0));
  const std::string framed = "POST /api/v1/admin/backup HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n";
  EXPECT_EQ(c.received.substr(0, c.head_bytes), framed);
  EXPECT_EQ(c.body_wanted, 0u);
  EXPECT_EQ(c.received.substr(c.head_bytes), "GET / HTTP/1.1\r\n");  // the pipelined request is untouched
  GateConnection bare = With("DELETE /x HTTP/1.1\r\n\r\n");  // no header at all
  EXPECT_TRUE(RequestArrived(&bare, o, kT0));
  EXPECT_EQ(bare.received, "DELETE /x HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(bare.head_bytes, bare.received.size());
  for (const std::string& head : {std::string("GET /x HTTP/1.1\r\nHost: x\r\n\r\n"),
                                  std::string("HEAD /x HTTP/1.1\r\n\r\n"),
                                  std::string("POST /x HTTP/1.1\r\ncontent-length: 0\r\n\r\n"),
                                  std::string("POST /x HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n")}) {
    GateConnection same = With(head);
    EXPECT_TRUE(RequestArrived(&same, o, kT0)) << head;
    EXPECT_EQ(same.received, head);
    EXPECT_EQ(same.head_bytes, head.size()) << head;
  }
}

TEST(ConnectionGateTest, BodiesTheWorkerReads) {
  GateOptions o;
  const std::string large = "POST /x HTTP/1.1\r\nContent-Length: " + std::to_string(o.max_buffered_body_bytes + 1) +
                            "\r\n\r\n";
  for (const std::string& head :
       {large, std::string("POST /x HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n"),
        std::string("POST /x HTTP/1.1\r\nContent-Length: 10\r\nExpect: 100-continue\r\n\r\n"),
        std::string("POST /x HTTP/1.1\r\nContent-Length: ten\r\n\r\n")}) {
    GateConnection c = With(head);
    EXPECT_TRUE(RequestArrived(&c, o, kT0)) << head;
    EXPECT_EQ(c.body_wanted, 0u) << head;
    EXPECT_EQ(c.head_bytes, head.size()) << head;
  }
  // The largest body the front buffers.
  const std::string fits =
      "POST /x HTTP/1.1\r\nContent-Length: " + std::to_string(o.max_buffered_body_bytes) + "\r\n\r\n";
  GateConnection c = With(fits);
  EXPECT_FALSE(RequestArrived(&c, o, kT0));
  EXPECT_EQ(c.body_wanted, o.max_buffered_body_bytes);
}

TEST(ConnectionGateTest, OverlongHeadIsHandedOver) {
  GateOptions o;
  GateConnection c = With("GET /" + std::string(o.max_head_bytes - 6, 'a'));
  EXPECT_EQ(c.received.size(), o.max_head_bytes - 1);
  EXPECT_FALSE(RequestArrived(&c, o, kT0));
  c.received += "a";
  EXPECT_TRUE(RequestArrived(&c, o, kT0));  // httplib answers it (414/400) within the header deadline
  EXPECT_FALSE(c.head_complete);
}

TEST(ConnectionGateTest, NextRequestSkipsEmptyLinesAndStartsAfresh) {
  GateOptions o;
  GateConnection c = With("GET /a HTTP/1.1\r\n\r\n");
  ASSERT_TRUE(RequestArrived(&c, o, kT0));
  c.received = "\r\n\r\nGET /b HTTP/1.1\r\n";  // left after the first request: empty lines, then a pipelined start
  StartNextRequest(&c, kT1);
  EXPECT_EQ(c.received, "GET /b HTTP/1.1\r\n");
  EXPECT_FALSE(c.head_complete);
  EXPECT_EQ(c.head_bytes, 0u);
  EXPECT_EQ(c.head_started, kT1);
  EXPECT_FALSE(RequestArrived(&c, o, kT1));
  c.received = "\r\n";
  StartNextRequest(&c, kT1);
  EXPECT_TRUE(c.received.empty());
}

TEST(ConnectionGateTest, TimeoutProblemStatesTheLimits) {
  GateOptions o;
  o.header_timeout_ms = 10000;
  o.min_body_rate = 500;
  o.read_timeout_ms = 5000;
  o.request_timeout_ms = 60000;
  Problem p = RequestTimeoutProblem(o);
  EXPECT_EQ(HttpStatus(p.kind), 408);
  EXPECT_EQ(p.detail,
            "the request was not received in time (line and headers within 10 s, the body at 500 bytes/s or more after "
            "its first 5 s, the whole request within 60 s, no pause over the read timeout)");
}

}  // namespace
}  // namespace fieldtune
