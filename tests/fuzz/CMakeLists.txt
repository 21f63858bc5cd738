# tests/fuzz: libFuzzer targets (clang, configured with -DFIELDTUNE_FUZZ=ON: the "fuzz" preset). The project's
# libraries carry -fsanitize=fuzzer-no-link,address,undefined (fieldtune_sanitizers); each target links libFuzzer's
# main. Run with tests/fuzz/run.sh (`make fuzz`; a short smoke run in `make test`).
foreach(fuzz_target json_request_fuzz csv_import_fuzz)
  add_executable(${fuzz_target} ${fuzz_target}.cc)
  target_link_libraries(${fuzz_target} PRIVATE fieldtune_cli fieldtune_http_internal fieldtune_warnings)
  target_compile_options(${fuzz_target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${fuzz_target} PRIVATE -fsanitize=fuzzer)
endforeach()
