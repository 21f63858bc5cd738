# tests/sim/: the field simulator (strategies against ground-truth response functions).
add_executable(field_sim field_sim.cc)
target_link_libraries(field_sim PRIVATE fieldtune_core fieldtune_warnings)

# A short run that asserts the issue's criteria (label sim); the full 100-seed table is `cmake --build ... --target sim`.
add_test(NAME field_sim_criteria COMMAND field_sim --seeds 30 --check)
set_tests_properties(field_sim_criteria PROPERTIES LABELS "sim;integration" TIMEOUT 300)
add_custom_target(sim COMMAND field_sim --seeds 100 DEPENDS field_sim USES_TERMINAL
  COMMENT "Field simulator: 100 seeds per ground truth and strategy")
# Issue 15: the least-squares quadratic's maximum against the quasi-binomial surface's on the same 25 trials (regret and
# 95 % CI coverage of the true rate), 100 seeds. A report, not a ctest: its criteria do not all hold (see the commit).
add_custom_target(sim_binomial COMMAND field_sim --binomial --seeds 100 DEPENDS field_sim USES_TERMINAL
  COMMENT "Field simulator: OLS vs binomial surface, 100 seeds per ground truth")
