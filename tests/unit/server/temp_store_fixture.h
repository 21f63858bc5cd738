// A GoogleTest fixture for store tests against a real SQLite file: a fresh temporary folder per test (named after
// the test suite and the process), removed afterwards, and OpenStore() on its t.db. Not thread-relevant (test code).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/store/store.h"

namespace fieldtune::testing {

class TempStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string suite = ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name();
    dir_ = std::filesystem::temp_directory_path() / ("fieldtune_" + suite + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "t.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<Store> OpenStore() {
    StatusOr<std::unique_ptr<Store>> s = Store::Open(path_, Store::Options{});
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(s).value() : nullptr;
  }

  std::filesystem::path dir_;
  std::string path_;
};

}  // namespace fieldtune::testing
