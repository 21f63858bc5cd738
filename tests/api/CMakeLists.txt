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

# Bad input on every write endpoint (4xx problem, database unchanged), ../ paths, slow clients cut by the deadline.
add_test(NAME api_bad_input
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py --binary $<TARGET_FILE:fieldtune>
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(api_bad_input PROPERTIES LABELS integration TIMEOUT 300)

# Role matrix of every route, token secrecy (responses, database, logs), security headers, CORS, failed-auth limit.
add_test(NAME api_security
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/security_test.py --binary $<TARGET_FILE:fieldtune>
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(api_security PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME api_constraints
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/constraints_test.py
                 --binary $<TARGET_FILE:fieldtune> --data ${PROJECT_SOURCE_DIR}/tests/data
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(api_constraints PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME backup_restore
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/backup_restore_test.py --binary $<TARGET_FILE:fieldtune>
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(backup_restore PROPERTIES LABELS integration TIMEOUT 300)
