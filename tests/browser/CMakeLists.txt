# tests/browser: the dashboard's JavaScript unit tests (label unit) and its browser tests against the real
# `fieldtune serve` (label browser), both with node's built-in test runner. npm packages: scripts/install-web.sh.
# COST (about the seconds a test takes on a quiet machine) makes ctest start the long ones first (tests/api's COST);
# RESOURCE_LOCK chromium keeps two browsers from running at once on two cores (a clean-clone run with both started
# first timed out waiting for the offline save).
find_program(NODE_EXECUTABLE node REQUIRED)

add_test(NAME web_unit COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/unit/)
set_tests_properties(web_unit PROPERTIES LABELS unit TIMEOUT 120)

# The dashboard in Debian's Chromium against the real server (starts `fieldtune serve --web web/` itself).
add_test(NAME browser_dashboard COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.test.mjs)
set_tests_properties(browser_dashboard PROPERTIES
  LABELS browser
  RESOURCE_LOCK chromium
  COST 54
  TIMEOUT 600
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts;FIELDTUNE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")

# Empty states (zero trials, one, all excluded, a model that cannot be fitted) and a server problem in 中文.
add_test(NAME browser_empty_states COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/empty_states.test.mjs)
set_tests_properties(browser_empty_states PROPERTIES
  LABELS browser
  RESOURCE_LOCK chromium
  COST 15
  TIMEOUT 600
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts")

# The second pass (issue 12): every page at phone and desktop size in both languages without sideways scroll and
# with zero critical/serious axe-core violations, run-sheet tap targets, save/undo, refused and unusual values, a
# field token's view, the server-down banner (`fieldtune serve --demo`, the seed study).
# About 200 s on a quiet machine (the axe survey of 20 page views is most of it); the cap is the other browser tests'
# 600 s, as at a load of 18 on two cores the survey alone took 263 s and the whole file passed 300 s.
add_test(NAME browser_phone COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/phone.test.mjs)
set_tests_properties(browser_phone PROPERTIES
  LABELS browser
  RESOURCE_LOCK chromium
  COST 62
  TIMEOUT 600
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts;FIELDTUNE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")

# Proportion responses (issue 15): the Analysis page shows the quasi-binomial analysis of deviance beside the ANOVA (LR
# chi-squared as R's glm), with the sentence on which to read, in both languages at both sizes, axe zero
# critical/serious.
add_test(NAME browser_binomial COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/binomial.test.mjs)
set_tests_properties(browser_binomial PROPERTIES
  LABELS browser
  RESOURCE_LOCK chromium
  TIMEOUT 300
  ENVIRONMENT "FIELDTUNE_BINARY=$<TARGET_FILE:fieldtune>;FIELDTUNE_WEB=${PROJECT_SOURCE_DIR}/web;FIELDTUNE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts;FIELDTUNE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")
