# tests/: unit tests (one executable per *_test.cc), API tests against the real binary, benchmarks.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/unit/<area>/<name>_test.cc becomes its own executable, labelled "unit".
file(GLOB_RECURSE FIELDTUNE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cc)
foreach(test_source ${FIELDTUNE_UNIT_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE fieldtune_server fieldtune_warnings GTest::gtest_main)
  target_link_libraries(${test_name} PRIVATE Eigen3::Eigen)  # tests may build reference matrices with Eigen
  target_compile_definitions(${test_name} PRIVATE FIELDTUNE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${test_name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endforeach()

add_subdirectory(cli)
add_subdirectory(api)
add_subdirectory(deploy)
add_subdirectory(reliability)
add_subdirectory(browser)
add_subdirectory(sim)
if(FIELDTUNE_BENCH)
  add_subdirectory(bench)
endif()
