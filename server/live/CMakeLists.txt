# server/live: what the running server keeps in memory between requests — the model cache (one immutable analysis
# snapshot per study and response, refitted as trials commit) and the study state Suggest and the optimum read.
file(GLOB FIELDTUNE_LIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_live STATIC ${FIELDTUNE_LIVE_SOURCES})
target_include_directories(fieldtune_live PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_live
  PUBLIC fieldtune_core fieldtune_base fieldtune_store fieldtune_codec Threads::Threads
  PRIVATE fieldtune_warnings)
