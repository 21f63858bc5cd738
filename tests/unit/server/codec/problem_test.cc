// The one Status -> problem -> HTTP status mapping (server/codec/problem.cc) for the store's failure kinds: 409 only
// for a real duplicate, a refused value and a missing reference their own problems, a full disk 507 and an I/O error
// 503 (both with Retry-After), and internal messages kept out of the body.
#include "server/codec/problem.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

struct Case {
  Status status;
  ProblemKind kind;
  int http;
  const char* slug;
  int retry_after;
};

TEST(ProblemFromStatusTest, StoreFailureKindsHaveTheirOwnProblems) {
  const Case cases[] = {
      {AlreadyExistsError("UNIQUE constraint failed: tokens.hash"), ProblemKind::kConflict, 409, "conflict", 0},
      {InvalidArgumentError("CHECK constraint failed: role"), ProblemKind::kInvalidValue, 422, "invalid-value", 0},
      {NotFoundError("FOREIGN KEY constraint failed"), ProblemKind::kNotFound, 404, "not-found", 0},
      {ResourceExhaustedError("storage full: database or disk is full"), ProblemKind::kInsufficientStorage, 507,
       "insufficient-storage", kStorageRetryAfterSeconds},
      {UnavailableError("storage unavailable: disk I/O error"), ProblemKind::kStorageUnavailable, 503,
       "storage-unavailable", kStorageRetryAfterSeconds},
      {UnavailableError("the server is shutting down"), ProblemKind::kUnavailable, 503, "unavailable", 0},
      {InternalError("corrupt row: trials row 3, column settings: not a JSON array"), ProblemKind::kInternal, 500,
       "internal", 0},
  };
  for (const Case& c : cases) {
    Problem p = ProblemFromStatus(c.status);
    EXPECT_EQ(p.kind, c.kind) << c.status.ToString();
    EXPECT_EQ(HttpStatus(p.kind), c.http) << c.status.ToString();
    EXPECT_STREQ(ProblemSlug(p.kind), c.slug) << c.status.ToString();
    EXPECT_EQ(RetryAfterSeconds(p.kind), c.retry_after) << c.status.ToString();
  }
  EXPECT_EQ(ProblemFromStatus(InternalError("corrupt row: trials row 3")).detail.find("trials"), std::string::npos)
      << "internal details stay out of the response";
}

}  // namespace
}  // namespace fieldtune
