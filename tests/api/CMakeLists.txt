# tests/api: HTTP integration tests (python3 stdlib) against the real `fieldtune serve` binary, and the OpenAPI check.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME api_integration
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/api_test.py
                 --binary $<TARGET_FILE:fieldtune> --data ${PROJECT_SOURCE_DIR}/tests/data
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(api_integration PROPERTIES LABELS integration TIMEOUT 300)
