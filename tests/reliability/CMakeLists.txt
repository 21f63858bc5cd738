# tests/reliability: crash safety (SIGKILL during concurrent submissions) and readers + writers together, python3
# stdlib against the real `fieldtune serve` binary. Label reliability (not integration: the sanitizer run skips them).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(test_name crash_safety concurrency)
  add_test(NAME reliability_${test_name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${test_name}_test.py
                   --binary $<TARGET_FILE:fieldtune>
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(reliability_${test_name} PROPERTIES LABELS reliability TIMEOUT 300)
endforeach()
