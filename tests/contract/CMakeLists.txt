# tests/contract: schema/openapi.yaml linted by Redocly CLI (pinned in package.json, npm ci by scripts/install-web.sh)
# with its recommended rules; zero errors. Label lint: the document is a source file, so the release preset alone
# runs it. (Every API test's exchange is checked against the document by tests/api/openapi_contract.py.)
find_program(NODE_EXECUTABLE node REQUIRED)
add_test(NAME openapi_lint
         COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/@redocly/cli/bin/cli.js lint
                 --format=stylish ${PROJECT_SOURCE_DIR}/schema/openapi.yaml
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
# No telemetry and no update check: the linter needs no network.
set_tests_properties(openapi_lint PROPERTIES LABELS lint TIMEOUT 120
                     ENVIRONMENT "REDOCLY_TELEMETRY=off;REDOCLY_SUPPRESS_UPDATE_NOTICE=true;NO_UPDATE_NOTIFIER=1")
