# server/: CLI, JSON codec, store, HTTP routes; the fieldtune executable.
file(GLOB FIELDTUNE_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER FIELDTUNE_SERVER_SOURCES EXCLUDE REGEX ".*/main\\.cc$")
add_library(fieldtune_server STATIC ${FIELDTUNE_SERVER_SOURCES})
target_include_directories(fieldtune_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_server
  PUBLIC fieldtune_core fieldtune_schema nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads PkgConfig::HTTPLIB
  PRIVATE fieldtune_warnings)

add_executable(fieldtune main.cc)
target_link_libraries(fieldtune PRIVATE fieldtune_server fieldtune_warnings)
