# tests/cli: tests that run the real fieldtune executable (label integration).
add_executable(analyze_cli_test analyze_cli_test.cc)
target_link_libraries(analyze_cli_test PRIVATE nlohmann_json::nlohmann_json fieldtune_warnings GTest::gtest_main)
target_compile_definitions(analyze_cli_test PRIVATE
  FIELDTUNE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  FIELDTUNE_BINARY="$<TARGET_FILE:fieldtune>")
add_dependencies(analyze_cli_test fieldtune)
gtest_discover_tests(analyze_cli_test PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
