# server/cli: the commands of the fieldtune executable. `analyze` (fieldtune_analyze: CSV in, analysis out) links
# core and the codecs only — no store, no HTTP; `serve`, `restore` and `healthcheck` assemble the rooms below.
add_library(fieldtune_analyze STATIC analyze_command.cc analyze_args.cc analyze_optimum.cc analyze_dataset.cc
            analyze_text_report.cc)
target_include_directories(fieldtune_analyze PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_analyze PUBLIC fieldtune_core fieldtune_codec PRIVATE fieldtune_warnings)

add_library(fieldtune_cli STATIC serve_command.cc serve_demo.cc restore_command.cc)
target_include_directories(fieldtune_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_cli
  PUBLIC fieldtune_analyze fieldtune_http fieldtune_live fieldtune_codec fieldtune_store fieldtune_base
  PRIVATE fieldtune_warnings)

add_executable(fieldtune main.cc)
target_link_libraries(fieldtune PRIVATE fieldtune_cli fieldtune_warnings)
# The binary stays at <build>/server/fieldtune, where the Makefile, README, Dockerfile and tests look for it.
set_target_properties(fieldtune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/server)
