# server/store: the Store interface (store.h) and its domain types (types.h); the SQLite implementation
# (sqlite_store.h, the one owner of the database file), its numbered migrations and the online backup. The only
# room that sees SQLite: its headers name no sqlite3 type but an opaque pointer, and SQLite is a PRIVATE
# dependency, so no other room can include <sqlite3.h> through this target.

# The domain types (types.h) alone, header-only: what the codecs and the analyze command need, without SQLite.
add_library(fieldtune_store_types INTERFACE)
target_include_directories(fieldtune_store_types INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_store_types INTERFACE fieldtune_core fieldtune_base)

file(GLOB FIELDTUNE_STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_store STATIC ${FIELDTUNE_STORE_SOURCES})
target_include_directories(fieldtune_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_store
  PUBLIC fieldtune_store_types fieldtune_core fieldtune_base Threads::Threads
  PRIVATE fieldtune_schema SQLite::SQLite3 fieldtune_warnings)
