# server/http: cpp-httplib (the only room that sees it: PRIVATE here, and server/http/http.h is included only by
# this room's .cc files and its internal headers), the route table and handlers, authentication, the HTTP server
# with its deadlines, and the healthcheck client. Its public headers (app.h, http_server.h, auth.h,
# healthcheck_command.h) name no httplib type.
file(GLOB FIELDTUNE_HTTP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_http STATIC ${FIELDTUNE_HTTP_SOURCES})
target_include_directories(fieldtune_http PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_http
  PUBLIC fieldtune_core fieldtune_base fieldtune_store fieldtune_codec fieldtune_live Threads::Threads
  PRIVATE fieldtune_schema PkgConfig::HTTPLIB fieldtune_warnings)

# For tests and fuzz targets that drive the route handlers directly (tests/unit/server/http/, tests/fuzz/): the
# room plus httplib's headers with the defines Debian's library was built with.
add_library(fieldtune_http_internal INTERFACE)
target_link_libraries(fieldtune_http_internal INTERFACE fieldtune_http PkgConfig::HTTPLIB)
