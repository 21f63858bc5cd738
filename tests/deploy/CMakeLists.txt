# tests/deploy: docker/Dockerfile and docker/compose.yaml checked against the Makefile, scripts/install-deps.sh and
# the built binary (no Docker engine needed). Label deploy: not part of the sanitizer run (its binary loads libasan).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME dockerfile_check
         COMMAND ${FIELDTUNE_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/dockerfile_check.py
                 --binary $<TARGET_FILE:fieldtune> --root ${PROJECT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(dockerfile_check PROPERTIES LABELS deploy TIMEOUT 120)
