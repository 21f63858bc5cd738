# tests/bench: Google Benchmark programs (built, run by 'make bench').
find_package(benchmark REQUIRED)
add_executable(optimize_bench optimize_bench.cc)
target_link_libraries(optimize_bench PRIVATE fieldtune_core fieldtune_warnings Eigen3::Eigen benchmark::benchmark_main)
add_executable(analysis_bench analysis_bench.cc)
target_link_libraries(analysis_bench PRIVATE fieldtune_core fieldtune_warnings benchmark::benchmark_main)
# baseline_suggest_v1.cc: the frozen pre-surrogate Suggest, the same-run baseline of suggest_bench (benchmarks only).
add_executable(suggest_bench suggest_bench.cc baseline_suggest_v1.cc)
target_link_libraries(suggest_bench PRIVATE fieldtune_core fieldtune_warnings Eigen3::Eigen benchmark::benchmark_main)
