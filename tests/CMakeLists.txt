# tests/: unit tests (one executable per *_test.cc), API tests against the real binary, benchmarks.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/unit/<area>/<name>_test.cc becomes its own executable, labelled "unit". It links the target of the
# room it tests and nothing above it: tests/unit/core/ links fieldtune_core alone, tests/unit/server/<room>/ the
# room's target (server/<room>/CMakeLists.txt), so a core test never waits for the server to build.
set(FIELDTUNE_ROOM_TARGET_core fieldtune_core)
set(FIELDTUNE_ROOM_TARGET_base fieldtune_base)
set(FIELDTUNE_ROOM_TARGET_store fieldtune_store)
set(FIELDTUNE_ROOM_TARGET_codec fieldtune_codec)
set(FIELDTUNE_ROOM_TARGET_live fieldtune_live)
set(FIELDTUNE_ROOM_TARGET_http fieldtune_http_internal)
set(FIELDTUNE_ROOM_TARGET_cli fieldtune_cli)
file(GLOB_RECURSE FIELDTUNE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cc)
foreach(test_source ${FIELDTUNE_UNIT_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  get_filename_component(test_dir ${test_source} DIRECTORY)
  get_filename_component(test_room ${test_dir} NAME)
  if(NOT DEFINED FIELDTUNE_ROOM_TARGET_${test_room})
    message(FATAL_ERROR "${test_source}: tests/unit/<room>/ must name a room (core, or one of server/'s)")
  endif()
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE ${FIELDTUNE_ROOM_TARGET_${test_room}} fieldtune_warnings GTest::gtest_main)
  target_link_libraries(${test_name} PRIVATE Eigen3::Eigen)  # tests may build reference matrices with Eigen
  target_compile_definitions(${test_name} PRIVATE FIELDTUNE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${test_name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endforeach()

# The rooms' include rules (server/CMakeLists.txt), with a self-test that a planted violation is found.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME include_rules
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/structure/include_rules_check.py --root ${PROJECT_SOURCE_DIR})
set_tests_properties(include_rules PROPERTIES LABELS unit TIMEOUT 60)
# One definition of each type in namespace fieldtune (what g++ -flto -Wodr reports), with a planted-duplicate self-test.
add_test(NAME one_definition
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/structure/odr_check.py --root ${PROJECT_SOURCE_DIR})
set_tests_properties(one_definition PROPERTIES LABELS unit TIMEOUT 60)

add_subdirectory(cli)
add_subdirectory(api)
add_subdirectory(deploy)
add_subdirectory(reliability)
add_subdirectory(browser)
add_subdirectory(sim)
if(FIELDTUNE_BENCH)
  add_subdirectory(bench)
endif()
