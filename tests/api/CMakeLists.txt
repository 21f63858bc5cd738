# tests/api: HTTP integration tests (python3 stdlib) against the real `fieldtune serve` binary, and the OpenAPI check.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# fieldtune_api_test(NAME SCRIPT [TIMEOUT s] [COST s] [PYTHON interpreter] [ARGS ...]): runs SCRIPT --binary
# <fieldtune> ARGS in this folder, labelled integration. COST, about the seconds it takes in the release tree on a quiet
# machine, makes ctest start the long tests first (a fresh clone has no timing record, and a long test started last
# runs alone on one core at the end of the stage).
function(fieldtune_api_test name script)
  cmake_parse_arguments(API "" "TIMEOUT;COST;PYTHON" "ARGS" ${ARGN})
  if(NOT API_TIMEOUT)
    set(API_TIMEOUT 300)
  endif()
  if(NOT API_PYTHON)
    set(API_PYTHON ${FIELDTUNE_SYSTEM_PYTHON3})
  endif()
  add_test(NAME ${name}
           COMMAND ${API_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} --binary $<TARGET_FILE:fieldtune> ${API_ARGS}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT ${API_TIMEOUT})
  if(API_COST)
    set_tests_properties(${name} PROPERTIES COST ${API_COST})
  endif()
endfunction()

set(FIELDTUNE_TEST_DATA_ARGS --data ${PROJECT_SOURCE_DIR}/tests/data)
fieldtune_api_test(api_integration api_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# POST /studies/{id}/runs: an adopted suggestion becomes the next pending run on the sheet.
fieldtune_api_test(api_runs runs_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# A factor's resolution (step): stored, returned, refused when bad; design runs and suggestions at its multiples.
fieldtune_api_test(api_step step_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# The work queue (issue 16): concurrent claims get different runs; heartbeat, release and a 2 s lease's expiry change
# who may claim; a trial completes the claim; bad input is its own problem with nothing changed.
fieldtune_api_test(api_claims claims_test.py TIMEOUT 120 ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# fieldtune tune end to end: three machines (seed_surface_machine.py) play a 30-trial study, one SIGKILLed mid-run.
fieldtune_api_test(api_tune_e2e tune_e2e_test.py TIMEOUT 180 ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# Study constraints, engineering limits and region: /optimum and /suggestions stay inside them.
fieldtune_api_test(api_constraints constraints_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# One recommendation: /optimum and /suggestions give the same surrogate object; every interval inside 0..100 %.
fieldtune_api_test(api_recommendation recommendation_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# Proportion responses (issue 15): counts kept end to end, /model, /optimum and /suggestions with family=binomial|quasibinomial
# (the quasi-binomial the default of a declared proportion, least squares that of a value response)
# matched to R's glm (tests/data/binomial_glm_reference.csv) at 1e-6 through the API, 0 attempts refused with a 422.
fieldtune_api_test(api_binomial binomial_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# Bad input on every write endpoint (4xx problem, database unchanged), ../ paths, slow clients cut by the deadline.
# POST /designs:preview is what POST /studies stores; GET /surface equals POST /predict on the seed study.
fieldtune_api_test(api_designs_surface designs_surface_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
fieldtune_api_test(api_bad_input bad_input_test.py COST 30)
# Role matrix of every route, token secrecy (responses, database, logs), security headers, CORS, failed-auth limit.
fieldtune_api_test(api_security security_test.py)
# The dashboard's static files: precompressed gzip, immutable hashed names, ETag and 304 (static_files.cc).
fieldtune_api_test(api_static_files static_files_test.py)
# Plain API GETs and HEADs, answered past httplib, give the bytes httplib gives (server/http/plain_get.h).
fieldtune_api_test(api_plain_get plain_get_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# Online backup while writers go on, and fieldtune restore (round trip, bad inputs, a held target).
fieldtune_api_test(backup_restore backup_restore_test.py COST 6)

# Issue 13: a reused idempotency key with another body refused (nothing stored), a bodyless POST answered at once,
# conditional requests per RFC 9110, exports that import back.
fieldtune_api_test(api_keeps_word keeps_word_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# Issue 13, the rest: bad query parameters 400 naming them, idempotent :exclude/:include, every body error in one
# problem, one 400/422 rule, canonical numbers (JSON and CSV), AIP-158 paging of trials, studies and tokens.
fieldtune_api_test(api_strict strict_test.py ARGS ${FIELDTUNE_TEST_DATA_ARGS})
# The contract check every exchange above passes (tests/api/openapi_contract.py) fails on deliberately broken answers.
fieldtune_api_test(api_contract contract_test.py TIMEOUT 120 ARGS ${FIELDTUNE_TEST_DATA_ARGS})
fieldtune_api_test(openapi_check openapi_check.py TIMEOUT 120
                   ARGS --yaml ${PROJECT_SOURCE_DIR}/schema/openapi.yaml)
