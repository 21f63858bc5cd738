# tests/reliability: crash safety (SIGKILL during concurrent submissions), readers + writers together, the memory
# kept after large answers on many threads, idle, slow and many connections (connections_test, issue 17), and
# storage faults (the fault VFS: random write/fsync faults, a full disk); python3 stdlib against the real
# `fieldtune serve` binary. Label reliability: the sanitize and tsan presets run them too, except the timing- and
# RSS-sensitive connections and memory tests.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(test_name crash_safety concurrency memory connections storage_faults)
  add_test(NAME reliability_${test_name}
           COMMAND ${FIELDTUNE_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/${test_name}_test.py
                   --binary $<TARGET_FILE:fieldtune>
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(reliability_${test_name} PROPERTIES LABELS reliability TIMEOUT 300)
endforeach()
# About their seconds in the release tree on a quiet machine: ctest starts the long tests first (tests/api's COST).
set_tests_properties(reliability_crash_safety PROPERTIES COST 21)
set_tests_properties(reliability_concurrency PROPERTIES COST 22)
# The connections test asserts latency budgets (p99 of /health and GET /model < 50 ms, 200 samples each) and cut
# times within 1.5 s of a deadline: it measures the server, so it takes both of ctest -j2's slots and runs alone
# (the nearest-rank p99 of 200 samples is the third slowest: three slow samples during a neighbour's burst, a
# browser test starting Chromium say, miss the budget).
set_tests_properties(reliability_connections PROPERTIES COST 21 PROCESSORS 2)
set_tests_properties(reliability_memory PROPERTIES COST 10)
