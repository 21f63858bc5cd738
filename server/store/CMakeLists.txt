# server/store: the SQLite store (the one owner of the database file), its numbered migrations and the online
# backup. The only room that sees SQLite: its headers name no sqlite3 type but an opaque pointer, and SQLite is a
# PRIVATE dependency, so no other room can include <sqlite3.h> through this target.
file(GLOB FIELDTUNE_STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_store STATIC ${FIELDTUNE_STORE_SOURCES})
target_include_directories(fieldtune_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_store
  PUBLIC fieldtune_core fieldtune_base Threads::Threads
  PRIVATE fieldtune_schema SQLite::SQLite3 fieldtune_warnings)
