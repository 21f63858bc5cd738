# server/base: the small vocabulary every room shares — the version, SHA-256, decimal text, the metrics counters.
# Standard library only.
file(GLOB FIELDTUNE_BASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_base STATIC ${FIELDTUNE_BASE_SOURCES})
target_include_directories(fieldtune_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_base PUBLIC fieldtune_core PRIVATE fieldtune_warnings)
