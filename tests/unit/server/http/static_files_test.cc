// The header parsing of the dashboard's static files (server/http/static_files.h): If-None-Match lists (RFC 9110
// 13.1.2: weak comparison), content-hashed names, MIME types. (Accept-Encoding and gzip: server/codec/gzip.h's tests.)
#include "server/http/static_files.h"

#include <gtest/gtest.h>

#include <string>

namespace fieldtune {
namespace {

TEST(StaticFilesTest, ETagMatchesAnyListedTagWeakOrStrong) {
  EXPECT_TRUE(ETagMatches("\"a-1\"", "\"a-1\""));
  EXPECT_TRUE(ETagMatches("\"x\", W/\"a-1\"", "\"a-1\""));
  EXPECT_TRUE(ETagMatches("*", "\"a-1\""));
  EXPECT_FALSE(ETagMatches("", "\"a-1\""));
  EXPECT_FALSE(ETagMatches("\"a-10\"", "\"a-1\""));
}

TEST(StaticFilesTest, ContentHashedNames) {
  EXPECT_TRUE(IsContentHashedName("/vendor/plotly-2f645d1bade8.min.js"));
  EXPECT_TRUE(IsContentHashedName("app-0123abcd.css"));
  EXPECT_FALSE(IsContentHashedName("/js/app.js"));
  EXPECT_FALSE(IsContentHashedName("/js/run-sheet.js"));
  EXPECT_FALSE(IsContentHashedName("/vendor/lib-0123abc.js"));  // 7 hex digits: too short to be a hash
  EXPECT_FALSE(IsContentHashedName("/0123abcd-x/app.js"));        // the folder, not the file's name
}

TEST(StaticFilesTest, ContentTypes) {
  EXPECT_EQ(StaticContentType("/x/plotly-2f645d1bade8.min.js"), "application/x-javascript");
  EXPECT_EQ(StaticContentType("/manifest.webmanifest"), "application/manifest+json");
  EXPECT_EQ(StaticContentType("/icon.svg"), "image/svg+xml");
  EXPECT_EQ(StaticContentType("/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(StaticContentType("/dir.v2/README"), "application/octet-stream");
}

}  // namespace
}  // namespace fieldtune
