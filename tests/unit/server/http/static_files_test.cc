// The header parsing of the dashboard's static files (server/http/static_files.h): gzip in Accept-Encoding (RFC 9110
// 12.5.3: a q of 0 means "not acceptable"), If-None-Match lists (RFC 9110 13.1.2: weak comparison), content-hashed
// names, and a gzip that zlib's own inflate gives back byte for byte.
#include "server/http/static_files.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <string>

namespace fieldtune {
namespace {

TEST(StaticFilesTest, AcceptsGzipReadsTokensAndQualities) {
  EXPECT_TRUE(AcceptsGzip("gzip"));
  EXPECT_TRUE(AcceptsGzip("gzip, deflate, br, zstd"));  // Chromium's
  EXPECT_TRUE(AcceptsGzip("br;q=1.0, gzip;q=0.8"));
  EXPECT_TRUE(AcceptsGzip("*"));
  EXPECT_FALSE(AcceptsGzip(""));
  EXPECT_FALSE(AcceptsGzip("identity"));
  EXPECT_FALSE(AcceptsGzip("br"));
  EXPECT_FALSE(AcceptsGzip("gzip;q=0"));
  EXPECT_FALSE(AcceptsGzip("gzip; q=0.000"));
  EXPECT_TRUE(AcceptsGzip("gzip;q=0.001"));
  EXPECT_FALSE(AcceptsGzip("x-gzip2"));
}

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

TEST(StaticFilesTest, GzipRoundTripsThroughZlibInflate) {
  std::string text;
  for (int i = 0; i < 2000; ++i) text += "ω = " + std::to_string(i) + " rad/s\n";
  std::string packed;
  ASSERT_TRUE(GzipCompress(text, &packed));
  ASSERT_GE(packed.size(), 18u);
  EXPECT_EQ(static_cast<unsigned char>(packed[0]), 0x1f);  // RFC 1952 magic
  EXPECT_EQ(static_cast<unsigned char>(packed[1]), 0x8b);
  z_stream z{};
  ASSERT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  std::string out(text.size() + 16, '\0');
  z.next_in = reinterpret_cast<Bytef*>(packed.data());
  z.avail_in = static_cast<uInt>(packed.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  inflateEnd(&z);
  EXPECT_EQ(out, text);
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
