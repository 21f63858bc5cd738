# tests/browser: the dashboard's JavaScript unit tests (label unit) and its browser tests against the real
# `fieldtune serve` (label browser), both with node's built-in test runner. npm packages: scripts/install-web.sh.
# COST (about the seconds a test takes on a quiet machine) makes ctest start the long ones first (tests/api's COST).
find_program(NODE_EXECUTABLE node REQUIRED)

add_test(NAME web_unit COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/unit/)
set_tests_properties(web_unit PROPERTIES LABELS unit TIMEOUT 120)

# The dashboard in Debian's Chromium against the real server (starts `fieldtune serve --web web/` itself).
add_test(NAME browser_dashboard COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.test.mjs)
set_tests_properties(browser_dashboard PROPERTIES
  LABELS browser
  COST 54
  TIMEOUT 600
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts;FIELDTUNE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")

# Empty states (zero trials, one, all excluded, a model that cannot be fitted) and a server problem in 中文.
add_test(NAME browser_empty_states COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/empty_states.test.mjs)
set_tests_properties(browser_empty_states PROPERTIES
  LABELS browser
  COST 15
  TIMEOUT 600
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts")

# The second pass (issue 12): every page at phone and desktop size in both languages without sideways scroll and
# with zero critical/serious axe-core violations, run-sheet tap targets, save/undo, refused and unusual values, a
# field token's view, the server-down banner (`fieldtune serve --demo`, the seed study).
add_test(NAME browser_phone COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/phone.test.mjs)
set_tests_properties(browser_phone PROPERTIES
  LABELS browser
  COST 62
  TIMEOUT 300
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts;FIELDTUNE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")
