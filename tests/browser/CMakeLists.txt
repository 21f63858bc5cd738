# tests/browser: the dashboard's JavaScript unit tests (label unit) and its browser tests against the real
# `fieldtune serve` (label browser), both with node's built-in test runner. npm packages: scripts/install-web.sh.
find_program(NODE_EXECUTABLE node REQUIRED)

add_test(NAME web_unit COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/unit/)
set_tests_properties(web_unit PROPERTIES LABELS unit TIMEOUT 120)
