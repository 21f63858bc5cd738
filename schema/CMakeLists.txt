# schema/: numbered SQL migrations and the OpenAPI document, embedded into the binary at build time.
# embed.cmake turns every NNN_*.sql (in number order) and openapi.yaml into raw string literals in embedded.cc.
file(GLOB FIELDTUNE_MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9][0-9]_*.sql)
list(SORT FIELDTUNE_MIGRATIONS)
set(FIELDTUNE_EMBEDDED_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded.cc)
# A ';' list would split the -D argument of the command below; embed.cmake splits on '|' again.
list(JOIN FIELDTUNE_MIGRATIONS "|" FIELDTUNE_MIGRATIONS_ARG)
add_custom_command(
  OUTPUT ${FIELDTUNE_EMBEDDED_CC}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${FIELDTUNE_EMBEDDED_CC} "-DMIGRATIONS=${FIELDTUNE_MIGRATIONS_ARG}"
          -DOPENAPI=${CMAKE_CURRENT_SOURCE_DIR}/openapi.yaml -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${FIELDTUNE_MIGRATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/openapi.yaml ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding schema migrations and openapi.yaml"
  VERBATIM)
add_library(fieldtune_schema STATIC ${FIELDTUNE_EMBEDDED_CC})
target_include_directories(fieldtune_schema PUBLIC ${PROJECT_SOURCE_DIR})
