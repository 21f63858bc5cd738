// Store::Options::Validate: one test per field and kind of bad value (the message names the field, its value and its
// range), the boundary values accepted, and Open() refusing what Validate refuses — before it touches the disk.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "server/store/fault_vfs.h"
#include "server/store/store.h"
#include "tests/unit/server/temp_store_fixture.h"

namespace fieldtune {
namespace {

// The refusal of `options`, which must name `field`.
void ExpectRefused(const Store::Options& options, const std::string& field, const std::string& value) {
  Status s = options.Validate();
  ASSERT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(value), std::string::npos) << s.message();
}

TEST(StoreOptionsTest, DefaultsAreValid) { EXPECT_TRUE(Store::Options{}.Validate().ok()); }

TEST(StoreOptionsTest, BusyTimeoutNegativeIsRefused) {
  Store::Options o;
  o.busy_timeout_ms = -1;
  ExpectRefused(o, "busy_timeout_ms", "-1");
}

TEST(StoreOptionsTest, BusyTimeoutAboveAnHourIsRefused) {
  Store::Options o;
  o.busy_timeout_ms = 3600001;
  ExpectRefused(o, "busy_timeout_ms", "3600001");
}

TEST(StoreOptionsTest, MaxBatchZeroIsRefused) {  // it made the writer spin while every caller hung
  Store::Options o;
  o.max_batch = 0;
  ExpectRefused(o, "max_batch", "0");
}

TEST(StoreOptionsTest, MaxBatchNegativeIsRefused) {
  Store::Options o;
  o.max_batch = -5;
  ExpectRefused(o, "max_batch", "-5");
}

TEST(StoreOptionsTest, ReadConnectionsZeroIsRefused) {  // it made every reader wait for ever
  Store::Options o;
  o.read_connections = 0;
  ExpectRefused(o, "read_connections", "0");
}

TEST(StoreOptionsTest, ReadConnectionsTooManyIsRefused) {
  Store::Options o;
  o.read_connections = 257;
  ExpectRefused(o, "read_connections", "257");
}

TEST(StoreOptionsTest, UnknownVfsIsRefused) {
  Store::Options o;
  o.vfs = "no-such-vfs";
  ExpectRefused(o, "vfs", "no-such-vfs");
}

TEST(StoreOptionsTest, BoundaryValuesAreValid) {
  Store::Options low;
  low.busy_timeout_ms = 0;
  low.max_batch = 1;
  low.read_connections = 1;
  EXPECT_TRUE(low.Validate().ok()) << low.Validate().ToString();
  Store::Options high;
  high.busy_timeout_ms = 3600000;
  high.max_batch = 65536;
  high.read_connections = 256;
  EXPECT_TRUE(high.Validate().ok()) << high.Validate().ToString();
}

TEST(StoreOptionsTest, RegisteredFaultVfsIsValid) {
  ASSERT_TRUE(RegisterFaultVfs("/nonexistent/fieldtune-fault-control").ok());
  Store::Options o;
  o.vfs = kFaultVfsName;
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().ToString();
}

class StoreOpenOptionsTest : public testing::TempStoreTest {};

TEST_F(StoreOpenOptionsTest, OpenRefusesInvalidOptionsAndCreatesNothing) {
  Store::Options o;
  o.read_connections = 0;
  StatusOr<std::unique_ptr<Store>> s = Store::Open(path_, o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("read_connections"), std::string::npos) << s.status().message();
  EXPECT_FALSE(std::filesystem::exists(path_));
}

}  // namespace
}  // namespace fieldtune
