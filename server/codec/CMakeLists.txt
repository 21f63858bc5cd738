# server/codec: JSON and CSV — decoding and validating request bodies and CSV rows, encoding studies, trials,
# analyses and optima, RFC 9457 problems. Pure functions on the store's domain types and core's results; no I/O.
file(GLOB FIELDTUNE_CODEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_codec STATIC ${FIELDTUNE_CODEC_SOURCES})
target_include_directories(fieldtune_codec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_codec
  PUBLIC fieldtune_core fieldtune_base fieldtune_store_types nlohmann_json::nlohmann_json
  PRIVATE fieldtune_warnings)
