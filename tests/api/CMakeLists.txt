# tests/api: HTTP integration tests (python3 stdlib) against the real `fieldtune serve` binary, and the OpenAPI check.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME api_integration
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/api_test.py
                 --binary $<TARGET_FILE:fieldtune> --data ${PROJECT_SOURCE_DIR}/tests/data
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(api_integration PROPERTIES LABELS integration TIMEOUT 300)

# POST /studies/{id}/runs: an adopted suggestion becomes the next pending run on the sheet.
add_test(NAME api_runs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/runs_test.py
                 --binary $<TARGET_FILE:fieldtune> --data ${PROJECT_SOURCE_DIR}/tests/data
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(api_runs PROPERTIES LABELS integration TIMEOUT 300)

# Prefer the system interpreter for the OpenAPI check (Debian python3-yaml); any python3 works with the fallback.
find_program(FIELDTUNE_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FIELDTUNE_SYSTEM_PYTHON3)
  set(FIELDTUNE_SYSTEM_PYTHON3 ${Python3_EXECUTABLE})
endif()
add_test(NAME openapi_check
         COMMAND ${FIELDTUNE_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/openapi_check.py
                 --binary $<TARGET_FILE:fieldtune> --yaml ${PROJECT_SOURCE_DIR}/schema/openapi.yaml
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(openapi_check PROPERTIES LABELS integration TIMEOUT 120)
