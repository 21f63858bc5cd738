# tests/: unit tests (one executable per room), API tests against the real binary, benchmarks.
find_package(GTest REQUIRED)
include(GoogleTest)

# The tests/unit/<room>/*_test.cc of one room make one executable, unit_<room>_tests, labelled "unit" (in the release
# tree each test case is still its own ctest test, run in its own process). It links the target of the room it tests
# and nothing above it:
# tests/unit/core/ links fieldtune_core alone, tests/unit/server/<room>/ the room's target
# (server/<room>/CMakeLists.txt), so a core test never waits for the server to build. One executable per room rather
# than per file: seven links per build tree instead of fifty.
set(FIELDTUNE_ROOM_TARGET_core fieldtune_core)
set(FIELDTUNE_ROOM_TARGET_base fieldtune_base)
set(FIELDTUNE_ROOM_TARGET_store fieldtune_store)
set(FIELDTUNE_ROOM_TARGET_codec fieldtune_codec)
set(FIELDTUNE_ROOM_TARGET_live fieldtune_live)
set(FIELDTUNE_ROOM_TARGET_http fieldtune_http_internal)
set(FIELDTUNE_ROOM_TARGET_cli fieldtune_cli)
file(GLOB_RECURSE FIELDTUNE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cc)
set(FIELDTUNE_UNIT_ROOMS "")
foreach(test_source ${FIELDTUNE_UNIT_TESTS})
  get_filename_component(test_dir ${test_source} DIRECTORY)
  get_filename_component(test_room ${test_dir} NAME)
  if(NOT DEFINED FIELDTUNE_ROOM_TARGET_${test_room})
    message(FATAL_ERROR "${test_source}: tests/unit/<room>/ must name a room (core, or one of server/'s)")
  endif()
  list(APPEND FIELDTUNE_UNIT_SOURCES_${test_room} ${test_source})
  list(APPEND FIELDTUNE_UNIT_ROOMS ${test_room})
endforeach()
list(REMOVE_DUPLICATES FIELDTUNE_UNIT_ROOMS)
foreach(test_room ${FIELDTUNE_UNIT_ROOMS})
  set(test_name unit_${test_room}_tests)
  add_executable(${test_name} ${FIELDTUNE_UNIT_SOURCES_${test_room}})
  target_link_libraries(${test_name} PRIVATE ${FIELDTUNE_ROOM_TARGET_${test_room}} fieldtune_warnings GTest::gtest_main)
  target_link_libraries(${test_name} PRIVATE Eigen3::Eigen)  # tests may build reference matrices with Eigen
  target_compile_definitions(${test_name} PRIVATE FIELDTUNE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(test_room STREQUAL "store")
    # Store tests damage rows behind the store's back and call its SQLite helpers: they see SQLite too.
    target_link_libraries(${test_name} PRIVATE SQLite::SQLite3)
  endif()
  if(FIELDTUNE_SANITIZE OR FIELDTUNE_TSAN)
    # In the sanitizer trees a process costs a sanitizer start and exit (shadow memory, the leak check): one process
    # per room runs its cases in a twentieth of the time that one per case took under load (measured 16 s against
    # 216 s for the seven rooms under ASan). gtest's output still names every case that fails.
    add_test(NAME ${test_name} COMMAND ${test_name})
    set_tests_properties(${test_name} PROPERTIES LABELS unit)
  else()
    gtest_discover_tests(${test_name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
  endif()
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
# clang's thread-safety analysis on the store and the model cache (clean), with planted violations that must be found.
add_test(NAME thread_safety
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/structure/thread_safety_check.py --root ${PROJECT_SOURCE_DIR})
set_tests_properties(thread_safety PROPERTIES LABELS unit TIMEOUT 300 COST 12)  # started early (tests/api COST)

# The Python tests that start the real binary (tests/api, reliability, deploy) run on the system interpreter, whose
# Debian packages (python3-yaml, python3-jsonschema: scripts/install-deps.sh test) check every exchange against
# schema/openapi.yaml (tests/api/openapi_contract.py).
find_program(FIELDTUNE_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FIELDTUNE_SYSTEM_PYTHON3)
  set(FIELDTUNE_SYSTEM_PYTHON3 ${Python3_EXECUTABLE})
endif()

add_subdirectory(cli)
add_subdirectory(api)
add_subdirectory(deploy)
add_subdirectory(reliability)
add_subdirectory(browser)
add_subdirectory(contract)
add_subdirectory(sim)
if(FIELDTUNE_BENCH)
  add_subdirectory(bench)
endif()
