# core/: pure computation (designs, fitting, ANOVA, canonical analysis, optimisation).
# No I/O, HTTP, SQL, JSON, clock or logging. Eigen, NLopt and Boost stay inside .cc files.
file(GLOB_RECURSE FIELDTUNE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(fieldtune_core STATIC ${FIELDTUNE_CORE_SOURCES})
target_include_directories(fieldtune_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldtune_core
  PUBLIC fieldtune_sanitizers
  PRIVATE fieldtune_warnings Eigen3::Eigen NLopt::nlopt Boost::headers)
